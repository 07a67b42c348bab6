"""The Mobile panel's 3D scene under "/mobile": the vehicle, the reference, the traced path, the steerable-wheel
robot, and the showing and hiding of the mobile layer (the arm's layers set aside while it is shown)."""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import viser

from server.models.core.spatial import homogeneous, rot_x, rot_z
from server.models.mobile import Car, Circle, Unicycle, Vehicle, WheelCommands
from web.scene import pose, segments

if TYPE_CHECKING:
    from web.session import LabSession

TRACE_POINTS = 500                     # points of the traced path sent to the browser
Z = 0.002                              # lines just above the ground grid (m)
BODY_COLOR, WHEEL_COLOR, TRACE_COLOR = (40, 110, 200), (40, 40, 45), (230, 90, 20)
REFERENCE_COLOR, RMIN_COLOR, GOAL_COLOR = (40, 170, 80), (150, 150, 160), (200, 40, 160)


def _yaw(theta: float) -> tuple[float, float, float, float]:
    """viser's wxyz of the rotation by θ (rad) about z (``web.scene.pose`` of rot_z(θ))."""
    w, x, y, z = (float(c) for c in pose(homogeneous(rot_z(theta)))[0])
    return w, x, y, z


def decimate(n: int, limit: int) -> np.ndarray:
    """At most ``limit`` indices spread over range(n), first and last kept."""
    return np.unique(np.linspace(0, n - 1, min(n, limit)).round().astype(int))


def _axle() -> tuple[float, float, float, float]:
    """The wxyz turning a cylinder's z axis onto the wheel axle y."""
    w, x, y, z = (float(c) for c in pose(homogeneous(rot_x(math.pi / 2)))[0])
    return w, x, y, z


class VehicleDrawing:
    """Body and wheels of the vehicle under "/mobile/robot", posed at X on the ground plane."""

    def __init__(self, scene: viser.SceneApi, vehicle: Vehicle) -> None:
        self.scene, self.vehicle = scene, vehicle
        self.root = scene.add_frame("/mobile/robot", show_axes=False)
        self.fronts: list[viser.FrameHandle] = []
        length = self._unicycle(vehicle) if isinstance(vehicle, Unicycle) else self._car(vehicle)
        arrow = np.array([[[0.0, 0.0, Z * 2], [length, 0.0, Z * 2]]], dtype=np.float32)
        scene.add_line_segments("/mobile/robot/heading", arrow, (250, 200, 40), thickness=0.02 * length)
        self.size = length

    def _unicycle(self, vehicle: Unicycle) -> float:
        scene, r, l = self.scene, vehicle.r, vehicle.l
        scene.add_box("/mobile/robot/body", color=BODY_COLOR, dimensions=(2.2 * l, 1.6 * l, 1.2 * r),
                      position=(0.35 * l, 0.0, 1.4 * r))
        for side, y in (("right", -l), ("left", l)):
            scene.add_cylinder(f"/mobile/robot/wheel_{side}", radius=r, height=0.35 * r, color=WHEEL_COLOR,
                               wxyz=_axle(), position=(0.0, y, r))
        scene.add_icosphere("/mobile/robot/caster", radius=0.4 * r, color=WHEEL_COLOR,
                            position=(1.2 * l, 0.0, 0.4 * r))
        return 1.6 * l

    def _car(self, vehicle: Car) -> float:
        scene, L = self.scene, vehicle.L
        w = vehicle.l if vehicle.l is not None else 0.35 * L
        r = vehicle.r if vehicle.r is not None else 0.15 * L
        scene.add_box("/mobile/robot/body", color=BODY_COLOR, dimensions=(1.3 * L, 1.6 * w, 0.5 * r),
                      position=(0.5 * L, 0.0, 1.4 * r), opacity=0.8)
        for side, y in (("right", -w), ("left", w)):
            scene.add_cylinder(f"/mobile/robot/rear_{side}", radius=r, height=0.5 * r, color=WHEEL_COLOR,
                               wxyz=_axle(), position=(0.0, y, r))
        self.fronts = [scene.add_frame(f"/mobile/robot/front_{s}", show_axes=False, position=(L, y, 0.0))
                       for s, y in (("right", -w), ("left", w))]
        for s in ("right", "left"):
            scene.add_cylinder(f"/mobile/robot/front_{s}/wheel", radius=r, height=0.5 * r,
                               color=WHEEL_COLOR, wxyz=_axle(), position=(0.0, 0.0, r))
        R = vehicle.r_min           # the two tightest circles of the rear-axle midpoint, tangent at C
        for s, y in (("right", -R), ("left", R)):
            scene.add_line_segments(f"/mobile/robot/rmin_{s}", segments(Circle((0.0, y), R).sample(96), Z)[::2],
                                    RMIN_COLOR, thickness=0.01 * L)
        return 1.3 * L

    def update(self, X: np.ndarray) -> None:
        """Pose the vehicle at X = (x, y, θ[, φ]) (m, rad)."""
        self.root.position = (float(X[0]), float(X[1]), 0.0)
        self.root.wxyz = _yaw(float(X[2]))
        if isinstance(self.vehicle, Car):
            for front in self.fronts:
                front.wxyz = _yaw(float(X[3]))


class MobileScene:
    """Everything the panel draws under "/mobile", and the layer's showing and hiding."""

    def __init__(self, session: LabSession) -> None:
        self.session, self.scene = session, session.client.scene
        self.layer = session.layer("mobile")
        self.robot: VehicleDrawing | None = None
        self.reference: list[viser.SceneNodeHandle] = []
        self.ref_point: viser.IcosphereHandle | None = None
        self.steerable: viser.FrameHandle | None = None
        self.hidden: dict[str, bool] = {}           # other layers' visibility, set aside while shown
        self.framed = False

    def display(self, on: bool) -> None:
        """Show the mobile scene and set the arm's layers aside (their visibility restored when hidden)."""
        layer, hidden = self.layer, self.hidden
        if on and not layer.visible:
            others = [key for key in self.session.layer_keys() if key != "mobile"]
            hidden.clear()
            hidden.update({key: self.session.layer(key).visible for key in others})
            for key in others:
                self.session.layer(key).visible = False
        elif not on and layer.visible:
            self.restore()
        layer.visible = on

    def restore(self) -> None:
        """Give the other layers back the visibility they had when the mobile scene was shown."""
        for key, visible in self.hidden.items():
            self.session.layer(key).visible = visible
        self.hidden.clear()

    def frame_camera(self, points: np.ndarray) -> None:
        """Look at ``points`` (k, 2) from above and behind, the whole path in view and clear of the control panel
        on the right (the view's centre is moved right, so the path sits in the left part of the canvas)."""
        if len(points) == 0:
            return
        lo, hi = points.min(axis=0), points.max(axis=0)
        centre, span = (lo + hi) / 2, max(float(np.max(hi - lo)), 2.0)
        look_at = (float(centre[0]) + 0.3 * span, float(centre[1]), 0.0)
        try:
            with self.session.client.atomic():
                self.session.client.camera.position = (look_at[0], look_at[1] - 1.3 * span, 1.3 * span)
                self.session.client.camera.look_at = look_at
                self.session.client.camera.up_direction = (0.0, 0.0, 1.0)
            self.framed = True
        except (AssertionError, ValueError):          # the browser has not reported its camera yet
            self.framed = False

    def draw_vehicle(self, vehicle: Vehicle, X: np.ndarray, visible: bool) -> VehicleDrawing:
        """Replace the vehicle's drawing, posed at X."""
        if self.robot is not None:
            self.robot.root.remove()
        self.robot = VehicleDrawing(self.scene, vehicle)
        self.robot.update(X)
        self.robot.root.visible = visible
        return self.robot

    @property
    def size(self) -> float:
        """The vehicle's length (m), the scale of the other glyphs."""
        return self.robot.size if self.robot is not None else 1.0

    def draw_reference(self, points: np.ndarray | None, goal: list[float] | None) -> None:
        """The reference path (k, 2) and/or the goal posture (x, y, θ), replacing the previous ones."""
        for handle in [*self.reference, self.ref_point]:
            if handle is not None:
                handle.remove()
        self.reference, self.ref_point = [], None
        size = self.size
        if points is not None and len(points) > 1:
            self.reference.append(self.scene.add_line_segments("/mobile/reference", segments(points, Z),
                                                               REFERENCE_COLOR, thickness=0.012 * size))
        if goal is not None:
            self.reference.append(self.scene.add_frame("/mobile/goal", axes_length=size, axes_radius=0.04 * size,
                                                       position=(float(goal[0]), float(goal[1]), Z),
                                                       wxyz=_yaw(float(goal[2]))))

    def draw_trace(self, points: np.ndarray) -> None:
        """The path travelled, (k, 2) points (at most TRACE_POINTS sent)."""
        if len(points) > 1:
            keep = decimate(len(points), TRACE_POINTS)
            self.scene.add_line_segments("/mobile/trace", segments(points[keep], Z), TRACE_COLOR,
                                         thickness=0.015 * self.size)

    def clear_trace(self) -> None:
        self.scene.add_line_segments("/mobile/trace", np.zeros((0, 2, 3), dtype=np.float32), TRACE_COLOR)

    def draw_ref_point(self, point: np.ndarray) -> None:
        """The moving reference point of a tracking run."""
        self.ref_point = self.scene.add_icosphere("/mobile/ref_point", radius=0.08 * self.size, color=GOAL_COLOR,
                                                  position=(float(point[0]), float(point[1]), Z))

    def draw_steerable(self, rho: np.ndarray, cmd: WheelCommands) -> None:
        """The steerable-wheel robot at the origin: wheels at ρ_i turned to θ_i, their velocities, the ICR."""
        self.remove_steerable()
        scene = self.scene
        root = self.steerable = scene.add_frame("/mobile/steerable", show_axes=False)
        reach = max(float(np.abs(rho).max()), 0.1)
        scene.add_cylinder("/mobile/steerable/body", radius=1.25 * reach, height=0.05 * reach, color=BODY_COLOR,
                           opacity=0.5, position=(0.0, 0.0, 0.2 * reach))
        arrows = []
        for i, (p, a, V_i) in enumerate(zip(rho, cmd.angles, cmd.velocities)):
            scene.add_box(f"/mobile/steerable/wheel{i}", color=WHEEL_COLOR,
                          dimensions=(0.3 * reach, 0.08 * reach, 0.2 * reach),
                          position=(float(p[0]), float(p[1]), 0.1 * reach), wxyz=_yaw(float(a)))
            tip = p + reach * np.asarray(V_i)[:2]
            arrows.append([[p[0], p[1], 0.3 * reach], [tip[0], tip[1], 0.3 * reach]])
        scene.add_line_segments("/mobile/steerable/velocities", np.array(arrows, dtype=np.float32), TRACE_COLOR,
                                thickness=0.03 * reach)
        if cmd.icr is not None and np.linalg.norm(cmd.icr) < 20 * reach:
            scene.add_icosphere("/mobile/steerable/icr", radius=0.06 * reach, color=GOAL_COLOR,
                                position=(float(cmd.icr[0]), float(cmd.icr[1]), Z))
        root.visible = True

    def remove_steerable(self) -> None:
        if self.steerable is not None:
            self.steerable.remove()
            self.steerable = None

    def remove(self) -> None:
        """Remove what a previous build drew that the new one redraws (the vehicle, the steerable robot)."""
        if self.robot is not None:
            self.robot.root.remove()
        self.remove_steerable()
