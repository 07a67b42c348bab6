"""Drawing a robot and frames in a viser scene, for every panel of the lab.

Geometry comes from ``server.models.arm.geometric.forward`` (never recomputed here). Frames are drawn
with viser's axes (x red, y green, z blue) and labelled R_0 … R_{n+1}; revolute joints are
cylinders along z_i, prismatic joints boxes along z_i; the links follow the DHM construction,
O_{i-1} → along x_{i-1} by a_{i-1} → along z_i by r_i → O_i. Sizes scale with the robot
(:func:`characteristic_length`), so a 0.3 m planar arm and a 1 m industrial arm both read well.
URDF robots also show their link meshes (``robot.visuals``).
"""
from __future__ import annotations

import functools
from typing import TYPE_CHECKING

import numpy as np
import viser

from server.models.arm import geometric
from server.models.core.spatial import matrix_to_quaternion

if TYPE_CHECKING:
    from server.models.robot import Robot

LINK_COLOR = (120, 130, 145)
REVOLUTE_COLOR = (235, 140, 40)
PRISMATIC_COLOR = (230, 200, 40)
BASE_COLOR = (150, 150, 160)
SUBSCRIPTS = str.maketrans("0123456789+-", "₀₁₂₃₄₅₆₇₈₉₊₋")


def frame_name(i: int) -> str:
    """The course's name of frame i, with a subscript: R₀, R₁, …"""
    return "R" + str(i).translate(SUBSCRIPTS)


def frame_labels(robot: Robot) -> list[str | None]:
    """The label of each frame R_0 … R_{n+1}: frames whose origins coincide at every q share one label
    ("R₀, R₁, R₂", on the first of them; None on the others), so that labels never overlap. O_i stays at
    O_{i-1} for every q_i when a_{i-1} = 0, r_i = 0 and joint i is revolute; O_{n+1} stays at O_n when the
    tool transform has no translation."""
    n = robot.dof
    same = [robot.joints[i].sigma == 0 and abs(robot.joints[i].a) < 1e-12 and abs(robot.joints[i].r) < 1e-12
            for i in range(n)]                       # same[i]: R_{i+1} at the origin of R_i
    same.append(bool(np.abs(robot.tool[:3, 3]).max() < 1e-12))
    labels: list[str | None] = [frame_name(0)]
    first = 0                                        # the frame that carries the current group's label
    for i in range(1, n + 2):
        if same[i - 1]:
            labels[first] = f"{labels[first]}, {frame_name(i)}"
            labels.append(None)
        else:
            first = i
            labels.append(frame_name(i))
    return labels


def pose(T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """viser's (wxyz, position) of a homogeneous transform T (4,4)."""
    return matrix_to_quaternion(T[:3, :3]).value, np.asarray(T[:3, 3], dtype=float)


def segments(points: np.ndarray, z: float = 0.0) -> np.ndarray:
    """The consecutive segments of a polyline, (k-1, 2, 3) float32 for viser's ``add_line_segments``; points
    (k, 3), or (k, 2) on the plane at height z. Fewer than two points give no segment, (0, 2, 3)."""
    P = np.asarray(points, dtype=float)
    if P.ndim == 2 and P.shape[1] == 2:
        P = np.column_stack([P, np.full(len(P), z)])
    if len(P) < 2:
        return np.zeros((0, 2, 3), dtype=np.float32)
    return np.stack([P[:-1], P[1:]], axis=1).astype(np.float32)


def characteristic_length(robot: Robot) -> float:
    """A length (m) of the order of the robot's reach: Σ|a_{i-1}| + |r_i| (+ half the prismatic strokes) + tool."""
    length = float(np.linalg.norm(robot.tool[:3, 3]))
    for joint, lower, upper in zip(robot.joints, robot.q_lower, robot.q_upper):
        length += abs(joint.a) + abs(joint.r)
        if joint.is_prismatic:
            length += 0.5 * max(abs(lower), abs(upper))
    for visual in robot.visuals:
        length = max(length, float(np.linalg.norm(visual.origin[:3, 3])))
    return max(length, 0.1)


def add_frame_glyph(
    scene: viser.SceneApi,
    name: str,
    T: np.ndarray,
    size: float,
    label: str | None = None,
    label_scale: float = 1.0,
) -> viser.FrameHandle:
    """Draw frame T (4,4) as axes of length ``size`` (m) at ``name``, with an optional label."""
    wxyz, position = pose(T)
    handle = scene.add_frame(
        name, axes_length=size, axes_radius=size * 0.06, wxyz=wxyz, position=position
    )
    if label is not None:
        scene.add_label(
            f"{name}/label",
            label,
            position=(size * 0.15, size * 0.15, size * 0.15),
            font_screen_scale=label_scale,
            anchor="bottom-left",
        )
    return handle


@functools.lru_cache(maxsize=64)
def _load_mesh(path: str) -> tuple[np.ndarray, np.ndarray] | None:
    """(vertices (V,3), faces (F,3)) of a mesh file, in the file's units; None if unreadable."""
    import trimesh

    try:
        loaded = trimesh.load(path, force="mesh")
    except Exception:  # a broken or unsupported mesh file must not break the drawing
        return None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        return None
    return np.asarray(loaded.vertices, dtype=np.float32), np.asarray(loaded.faces, dtype=np.uint32)


class RobotDrawing:
    """A robot drawn under scene name ``prefix``; :meth:`update` moves it to a new q."""

    def __init__(
        self,
        scene: viser.SceneApi,
        prefix: str,
        robot: Robot,
        q: np.ndarray,
        *,
        show_frames: bool = True,
        show_labels: bool = True,
        label_scale: float = 1.0,
        opacity: float | None = None,
    ) -> None:
        self.scene = scene
        self.prefix = prefix.rstrip("/")
        self.robot = robot
        self.size = characteristic_length(robot)
        self.show_frames = show_frames
        self.show_labels = show_labels
        self.label_scale = label_scale
        self.opacity = opacity
        self._joints: list[viser.SceneNodeHandle] = []
        self._frames: list[viser.FrameHandle] = []
        self._meshes: list[tuple[int, np.ndarray, viser.SceneNodeHandle]] = []
        self._links: viser.LineSegmentsHandle | None = None
        self._base: viser.SceneNodeHandle | None = None
        try:
            self._build(q)
        except Exception:  # leave no stray node in the scene: the caller keeps the previous drawing
            self.remove()
            raise

    @property
    def axes_length(self) -> float:
        """Length (m) of the drawn frame axes."""
        return 0.12 * self.size

    def _build(self, q: np.ndarray) -> None:
        model = geometric.forward(self.robot, q)
        s = self.size
        base_wxyz, base_position = pose(self.robot.base)
        self._base = self.scene.add_cylinder(
            f"{self.prefix}/base", radius=0.06 * s, height=0.04 * s, color=BASE_COLOR,
            opacity=self.opacity, wxyz=base_wxyz, position=base_position - 0.02 * s * self.robot.base[:3, 2],
        )
        for i, joint in enumerate(self.robot.joints, start=1):
            wxyz, position = pose(model.frames[i - 1])
            name = f"{self.prefix}/joint{i}"
            glyph: viser.SceneNodeHandle
            if joint.is_prismatic:
                glyph = self.scene.add_box(
                    name, color=PRISMATIC_COLOR, dimensions=(0.05 * s, 0.05 * s, 0.16 * s),
                    opacity=self.opacity, wxyz=wxyz, position=position,
                )
            else:
                glyph = self.scene.add_cylinder(
                    name, radius=0.028 * s, height=0.11 * s, color=REVOLUTE_COLOR,
                    opacity=self.opacity, wxyz=wxyz, position=position,
                )
            self._joints.append(glyph)
        if self.show_frames:
            frames = [self.robot.base, *model.frames, model.T]
            labels = frame_labels(self.robot)
            for i, T in enumerate(frames):
                label = labels[i] if self.show_labels else None
                self._frames.append(
                    add_frame_glyph(self.scene, f"{self.prefix}/R{i}", T, self.axes_length, label, self.label_scale)
                )
        for k, visual in enumerate(self.robot.visuals):
            mesh = _load_mesh(str(visual.mesh))
            if mesh is None:
                continue
            vertices, faces = mesh
            red, green, blue = (180, 180, 190) if visual.rgba is None else (int(255 * c) for c in visual.rgba[:3])
            wxyz, position = pose(self._body_pose(model, visual.body) @ visual.origin)
            handle = self.scene.add_mesh_simple(
                f"{self.prefix}/mesh{k}", vertices * np.asarray(visual.scale, dtype=np.float32), faces,
                color=(red, green, blue), opacity=0.85 if self.opacity is None else self.opacity,
                wxyz=wxyz, position=position,
            )
            self._meshes.append((visual.body, np.asarray(visual.origin), handle))
        self._links = self.scene.add_line_segments(
            f"{self.prefix}/links", self._link_points(model), LINK_COLOR, thickness=0.018 * s
        )

    def _body_pose(self, model: geometric.ForwardModel, body: int) -> np.ndarray:
        """world → body frame: R_0 (the base) for body 0, R_i for body i."""
        return self.robot.base if body == 0 else model.frames[body - 1]

    def _link_points(self, model: geometric.ForwardModel) -> np.ndarray:
        """Segments O_{i-1} → O'_i → O_i (O'_i: foot of the common normal on z_i), then O_n → O_{n+1}."""
        segments = []
        previous = self.robot.base
        for joint, T_i in zip(self.robot.joints, model.frames):
            foot = previous @ geometric.dhm_transform(joint.a, joint.alpha, 0.0, 0.0)
            segments.append((previous[:3, 3], foot[:3, 3]))
            segments.append((foot[:3, 3], T_i[:3, 3]))
            previous = T_i
        segments.append((previous[:3, 3], model.T[:3, 3]))
        return np.asarray(segments, dtype=np.float32)

    def update(self, q: np.ndarray) -> geometric.ForwardModel:
        """Move every node to configuration q (n,); return the forward model used."""
        model = geometric.forward(self.robot, q)
        for glyph, T in zip(self._joints, model.frames):
            glyph.wxyz, glyph.position = pose(T)
        if self._frames:
            for handle, T in zip(self._frames, [self.robot.base, *model.frames, model.T]):
                handle.wxyz, handle.position = pose(T)
        for body, origin, mesh in self._meshes:
            mesh.wxyz, mesh.position = pose(self._body_pose(model, body) @ origin)
        if self._links is not None:
            self._links.points = self._link_points(model)
        return model

    def remove(self) -> None:
        """Remove every node of this drawing."""
        for handle in [self._base, *self._joints, *self._frames, *(m[2] for m in self._meshes)]:
            if handle is not None:
                handle.remove()
        if self._links is not None:
            self._links.remove()
        self._joints, self._frames, self._meshes, self._links = [], [], [], None
        root = self.scene.get_handle_by_name(self.prefix)   # the frame viser made to hold the nodes
        if root is not None:
            root.remove()


def frame_camera(client: viser.ClientHandle, robot: Robot, q: np.ndarray) -> None:
    """Point the client's camera at the robot at q, from a distance that shows all of it."""
    model = geometric.forward(robot, q)
    points = np.vstack([robot.base[:3, 3], model.frames[:, :3, 3], model.T[:3, 3]])
    center = 0.5 * (points.min(axis=0) + points.max(axis=0))
    radius = max(float(np.max(np.linalg.norm(points - center, axis=1))), 0.45 * characteristic_length(robot))
    direction = np.array([1.0, -1.2, 0.8])
    direction /= np.linalg.norm(direction)
    camera = client.camera
    try:
        with client.atomic():
            camera.position = center + 2.6 * radius * direction  # moves look_at along: set it after
            camera.look_at = center
            camera.up_direction = (0.0, 0.0, 1.0)
    except ValueError:  # the client has not reported its camera yet (degenerate state)
        pass
