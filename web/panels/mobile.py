"""Panel Mobile (chapter 10): a unicycle or a car-like robot on the ground plane, driven with sliders or by a
controller (path following, tracking through a point P and H(X)⁻¹, posture stabilisation, pure pursuit) along
a reference (line, circle, figure-eight, waypoints typed or clicked on the ground).

Everything is computed by ``server.models.mobile`` (one RK4 step per frame when driving, ``simulate_spec`` for a
controller run). The drawing lives under ``session.layer("mobile")`` ("/mobile/..."), on its own grid at z = 0;
it is shown while the panel is in use (any action here shows it and hides the arm; a change of q or of the
robot by another panel hides it again), and the "show" checkbox toggles it by hand. States, inputs, wheel speeds
and errors are plotted with uPlot. Units: SI; angles typed in degrees where the label says so.
"""
from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import viser

from server.models.core.errors import ModelInputError
from server.models.core.spatial import homogeneous, rot_x, rot_z
from server.models.mobile import (
    Car,
    Circle,
    Unicycle,
    Vehicle,
    check_state,
    controllability,
    make_vehicle,
    simulate,
    simulate_spec,
    steerable_wheel_commands,
)
from web.display import matrix_html, note_html
from web.i18n import t
from web.inputs import numbers
from web.inputs import points as parse_points
from web.scene import pose, segments

if TYPE_CHECKING:
    from web.session import LabSession

MODELS = ("unicycle", "car")
CONTROLLERS = ("path_following", "tracking", "posture", "pure_pursuit")
REFERENCES = ("line", "circle", "figure_eight", "waypoints")
FRAME_PERIOD = 1 / 25                  # s between two animation / driving frames
MAX_DRIVE_FRAMES = 25 * 600            # a driving session stops after 10 minutes
PLAYBACK_S = 8.0                       # a controller run is replayed in at most this many seconds
TRACE_POINTS = 500                     # points of the traced path sent to the browser
PLOT_POINTS = 1500                     # samples per plotted curve
HISTORY = 25 * 120                     # samples kept while driving (2 minutes)
PLOT_HEIGHT = 200
Z = 0.002                              # lines just above the ground grid (m)
COLORS = ("#1c7ed6", "#e03131", "#2f9e44", "#f08c00")
BODY_COLOR, WHEEL_COLOR, TRACE_COLOR = (40, 110, 200), (40, 40, 45), (230, 90, 20)
REFERENCE_COLOR, RMIN_COLOR, GOAL_COLOR = (40, 170, 80), (150, 150, 160), (200, 40, 160)


@dataclass
class MobileView:
    """What the panel shows for one session (``session.mobile_view``; the UI tests read it)."""

    vehicle: Vehicle
    X: np.ndarray
    sim: object | None = None
    frame: int = 0
    playing: bool = False
    gen: int = 0
    history: list = field(default_factory=list)
    waypoints: list = field(default_factory=list)
    click_callback: object | None = None
    framed: bool = False
    drawing: dict = field(default_factory=lambda: {"robot": None})
    hidden: dict = field(default_factory=dict)           # other layers' visibility, set aside while shown


def _yaw(theta: float) -> tuple[float, float, float, float]:
    """viser's wxyz of the rotation by θ (rad) about z (``web.scene.pose`` of rot_z(θ))."""
    return tuple(float(c) for c in pose(homogeneous(rot_z(theta)))[0])


def _decimate(n: int, limit: int) -> np.ndarray:
    return np.unique(np.linspace(0, n - 1, min(n, limit)).round().astype(int))


class VehicleDrawing:
    """Body and wheels of the vehicle under "/mobile/robot", posed at X on the ground plane."""

    def __init__(self, scene: viser.SceneApi, vehicle: Vehicle) -> None:
        self.scene, self.vehicle = scene, vehicle
        self.root = scene.add_frame("/mobile/robot", show_axes=False)
        axle = tuple(pose(homogeneous(rot_x(math.pi / 2)))[0])              # cylinder z axis → wheel axle y
        if isinstance(vehicle, Unicycle):
            r, l = vehicle.r, vehicle.l
            scene.add_box("/mobile/robot/body", color=BODY_COLOR, dimensions=(2.2 * l, 1.6 * l, 1.2 * r),
                          position=(0.35 * l, 0.0, 1.4 * r))
            for side, y in (("right", -l), ("left", l)):
                scene.add_cylinder(f"/mobile/robot/wheel_{side}", radius=r, height=0.35 * r, color=WHEEL_COLOR,
                                   wxyz=axle, position=(0.0, y, r))
            scene.add_icosphere("/mobile/robot/caster", radius=0.4 * r, color=WHEEL_COLOR,
                                position=(1.2 * l, 0.0, 0.4 * r))
            length = 1.6 * l
        else:
            L = vehicle.L
            w = vehicle.l if vehicle.l is not None else 0.35 * L
            r = vehicle.r if vehicle.r is not None else 0.15 * L
            scene.add_box("/mobile/robot/body", color=BODY_COLOR, dimensions=(1.3 * L, 1.6 * w, 0.5 * r),
                          position=(0.5 * L, 0.0, 1.4 * r), opacity=0.8)
            for side, y in (("right", -w), ("left", w)):
                scene.add_cylinder(f"/mobile/robot/rear_{side}", radius=r, height=0.5 * r, color=WHEEL_COLOR,
                                   wxyz=axle, position=(0.0, y, r))
            self.fronts = [scene.add_frame(f"/mobile/robot/front_{s}", show_axes=False, position=(L, y, 0.0))
                           for s, y in (("right", -w), ("left", w))]
            for s in ("right", "left"):
                scene.add_cylinder(f"/mobile/robot/front_{s}/wheel", radius=r, height=0.5 * r,
                                   color=WHEEL_COLOR, wxyz=axle, position=(0.0, 0.0, r))
            R = vehicle.r_min           # the two tightest circles of the rear-axle midpoint, tangent at C
            for s, y in (("right", -R), ("left", R)):
                scene.add_line_segments(f"/mobile/robot/rmin_{s}", segments(Circle((0.0, y), R).sample(96), Z)[::2],
                                        RMIN_COLOR, thickness=0.01 * L)
            length = 1.3 * L
        arrow = np.array([[[0.0, 0.0, Z * 2], [length, 0.0, Z * 2]]], dtype=np.float32)
        scene.add_line_segments("/mobile/robot/heading", arrow, (250, 200, 40), thickness=0.02 * length)
        self.size = length

    def update(self, X) -> None:
        self.root.position = (float(X[0]), float(X[1]), 0.0)
        self.root.wxyz = _yaw(float(X[2]))
        if isinstance(self.vehicle, Car):
            for front in self.fronts:
                front.wxyz = _yaw(float(X[3]))


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Mobile panel into ``tab``."""
    gui, scene = session.client.gui, session.client.scene
    previous = getattr(session, "mobile_view", None)
    if previous is not None:                    # a rebuild (language switch): stop the old panel's work
        previous.gen += 1
        previous.playing = False
        if previous.click_callback is not None:
            scene.remove_click_callback(previous.click_callback)
        for key, visible in previous.hidden.items():
            session.layer(key).visible = visible
        if previous.drawing["robot"] is not None:
            previous.drawing["robot"].root.remove()
        if previous.drawing.get("steerable") is not None:
            previous.drawing["steerable"].remove()
    model_labels = {t(session, f"mobile.{m}"): m for m in MODELS}
    law_labels = {t(session, f"mobile.{c}"): c for c in CONTROLLERS}
    ref_labels = {t(session, f"mobile.{r}"): r for r in REFERENCES}
    mode_labels = {t(session, "mobile.drive"): "drive", t(session, "mobile.control"): "control",
                   t(session, "mobile.steerable"): "steerable"}
    slider_labels = {t(session, "mobile.v_omega"): "v_omega", t(session, "mobile.wheel_speeds"): "wheels"}

    with tab:
        model = gui.add_dropdown(t(session, "mobile.model"), tuple(model_labels), order=1)
        with gui.add_folder(t(session, "mobile.params"), order=2):
            r_in = gui.add_number(t(session, "mobile.r"), 0.05, min=1e-3, step=0.005)
            l_in = gui.add_number(t(session, "mobile.l"), 0.2, min=1e-3, step=0.01)
            L_in = gui.add_number(t(session, "mobile.L"), 0.5, min=1e-2, step=0.05, visible=False)
            phimax_in = gui.add_number(t(session, "mobile.phi_max"), 30.0, min=1.0, max=89.0, step=1.0, visible=False)
            phidot_in = gui.add_number(t(session, "mobile.phi_dot_max"), 0.0, min=0.0, step=5.0, visible=False)
            x0_in = gui.add_text(t(session, "mobile.x0"), "0, -1, 0")
        mode = gui.add_dropdown(t(session, "mobile.mode"), tuple(mode_labels),
                                initial_value=t(session, "mobile.control"), order=3)
        with gui.add_folder(t(session, "mobile.drive"), order=4) as drive_folder:
            sliders = gui.add_dropdown(t(session, "mobile.sliders"), tuple(slider_labels))
            v_sl = gui.add_slider(t(session, "mobile.v"), min=-1.0, max=1.0, step=0.01, initial_value=0.3)
            w_sl = gui.add_slider(t(session, "mobile.omega"), min=-2.0, max=2.0, step=0.01, initial_value=0.0)
            wr_sl = gui.add_slider(t(session, "mobile.omega_right"), min=-20.0, max=20.0, step=0.1,
                                   initial_value=6.0, visible=False)
            wl_sl = gui.add_slider(t(session, "mobile.omega_left"), min=-20.0, max=20.0, step=0.1,
                                   initial_value=6.0, visible=False)
            phidot_sl = gui.add_slider(t(session, "mobile.phi_dot"), min=-60.0, max=60.0, step=1.0,
                                       initial_value=0.0, visible=False)
            start = gui.add_button(t(session, "mobile.start_drive"))
        with gui.add_folder(t(session, "mobile.control"), order=5) as control_folder:
            law = gui.add_dropdown(t(session, "mobile.controller"), tuple(law_labels))
            reference = gui.add_dropdown(t(session, "mobile.reference"), tuple(ref_labels),
                                         initial_value=t(session, "mobile.circle"))
            line_in = gui.add_text(t(session, "mobile.line_params"), "0, 0, 0", visible=False)
            circle_in = gui.add_text(t(session, "mobile.circle_params"), "0, 0, 1.5")
            eight_in = gui.add_text(t(session, "mobile.eight_params"), "0, 0, 5", visible=False)
            points_in = gui.add_text(t(session, "mobile.points"), "0, 0; 2, 0; 2, 2; 0, 2", visible=False)
            click = gui.add_checkbox(t(session, "mobile.click"), False, visible=False)
            clear = gui.add_button(t(session, "mobile.clear"), visible=False)
            goal_in = gui.add_text(t(session, "mobile.goal"), "1, 1, 90", visible=False)
            speed_in = gui.add_number(t(session, "mobile.speed"), 0.5, step=0.05)
            point_in = gui.add_text(t(session, "mobile.point"), "0.2, 0", visible=False)
            lookahead_in = gui.add_number(t(session, "mobile.lookahead"), 0.5, min=0.01, step=0.05, visible=False)
            duration_in = gui.add_number(t(session, "mobile.duration"), 30.0, min=0.1, step=1.0)
            dt_in = gui.add_number(t(session, "mobile.dt"), 0.01, min=1e-4, step=0.005)
            run = gui.add_button(t(session, "mobile.run"))
        with gui.add_folder(t(session, "mobile.steerable"), order=5.5, visible=False) as steer_folder:
            steer_wheels = gui.add_text(t(session, "mobile.steer_wheels"), "0.3, 0; -0.15, 0.26; -0.15, -0.26")
            steer_theta = gui.add_slider(t(session, "mobile.steer_theta"), min=0.0, max=359.0, step=1.0,
                                         initial_value=30.0)
            steer_v = gui.add_slider(t(session, "mobile.steer_v"), min=0.0, max=1.0, step=0.01, initial_value=0.5)
            steer_w = gui.add_slider(t(session, "mobile.steer_omega"), min=-1.0, max=1.0, step=0.01,
                                     initial_value=0.3)
            steer_table = gui.add_html("")
        stop_btn = gui.add_button(t(session, "mobile.stop"), order=6)
        reset = gui.add_button(t(session, "mobile.reset"), order=7)
        show = gui.add_checkbox(t(session, "mobile.show"), False, order=8)
        status = gui.add_html("", order=9)
        lie = gui.add_html("", order=10)
        plots: list = []

    layer = session.layer("mobile")
    layer.visible = False
    scene.add_grid("/mobile/ground", width=20.0, height=20.0, cell_size=0.5, section_size=2.5,
                   position=(0.0, 0.0, 0.0))
    view = MobileView(vehicle=Unicycle(0.05, 0.2), X=np.array([0.0, -1.0, 0.0]))
    session.mobile_view = view
    drawing, hidden = view.drawing, view.hidden

    # --- showing and hiding -------------------------------------------------------------------------------

    def display(on: bool) -> None:
        """Show the mobile scene and set the arm's layers aside (their visibility restored when hidden)."""
        from web.panels import PANELS

        if on and not layer.visible:
            others = ["robot"] + [key for key, _ in PANELS if key != "mobile"]
            hidden.clear()
            hidden.update({key: session.layer(key).visible for key in others})
            for key in others:
                session.layer(key).visible = False
        elif not on and layer.visible:
            for key, visible in hidden.items():
                session.layer(key).visible = visible
            hidden.clear()
        layer.visible = on
        if show.value != on:
            show.value = on

    def frame_camera(points: np.ndarray) -> None:
        if view.framed or len(points) == 0:
            return
        view.framed = True
        lo, hi = points.min(axis=0), points.max(axis=0)
        centre, span = (lo + hi) / 2, max(float(np.max(hi - lo)), 2.0)
        try:
            session.client.camera.position = (float(centre[0]), float(centre[1]) - 1.1 * span, 0.9 * span)
            session.client.camera.look_at = (float(centre[0]), float(centre[1]), 0.0)
        except AssertionError:          # the browser has not reported its camera yet
            view.framed = False

    # --- the vehicle and its drawing ----------------------------------------------------------------------

    def kind() -> str:
        return model_labels.get(model.value, "unicycle")

    def vehicle_from_widgets() -> Vehicle:
        if kind() == "unicycle":
            return make_vehicle("unicycle", {"r": float(r_in.value), "l": float(l_in.value)})
        params = {"L": float(L_in.value), "phi_max": math.radians(float(phimax_in.value))}
        if float(phidot_in.value) > 0:
            params["phi_dot_max"] = math.radians(float(phidot_in.value))
        return make_vehicle("car", params)

    def x0_from_widgets(vehicle: Vehicle) -> np.ndarray:
        values = numbers(x0_in.value, (3, 4) if isinstance(vehicle, Car) else 3, "x0")
        X = np.array([*values[:2], *(math.radians(a) for a in values[2:])])
        if isinstance(vehicle, Car) and len(X) == 3:
            X = np.append(X, 0.0)
        return X

    def redraw_vehicle() -> None:
        if drawing["robot"] is not None:
            drawing["robot"].root.remove()
        drawing["robot"] = VehicleDrawing(scene, view.vehicle)
        drawing["robot"].update(view.X)
        drawing["robot"].root.visible = mode_labels.get(mode.value) != "steerable"

    def show_controllability() -> None:
        """The input fields, the brackets that grow the Lie algebra, its rank, Brockett (same function as REST)."""
        c = controllability(kind())
        state = ", ".join(c.state)
        lines = [f"Ẋ = Σ g_i(X)·u_i, X = ({state}), U = ({', '.join(c.inputs)})"]
        lines += [f"{f.name} = ({', '.join(f.text)})" for f in c.fields]
        lines += [f"{b.name} = ({', '.join(b.text)})" + ("" if b.adds_dimension else "  (dependent)")
                  for b in c.brackets]
        lines.append(f"dim Lie = {c.rank} = n = {c.dimension}: " + ("controllable" if c.controllable else
                                                                     "not controllable"))
        lines.append(f"Brockett's condition {'holds' if c.brockett_satisfied else 'fails'}: {c.brockett_consequence}")
        lie.content = "".join(note_html(line, testid="mobile-lie" if k == 0 else None)
                              for k, line in enumerate(lines))

    def refused(exc: ModelInputError) -> None:
        status.content = note_html(f"{t(session, 'mobile.refused')} — {exc.field}: {exc.reason}", level="error",
                                   testid="mobile-status")

    def apply_vehicle() -> bool:
        """Take the vehicle and x0 from the widgets; False (reason shown) if refused."""
        try:
            vehicle = vehicle_from_widgets()
            X = check_state(vehicle, x0_from_widgets(vehicle), "x0")
        except ModelInputError as exc:
            refused(exc)
            return False
        view.vehicle, view.X = vehicle, X
        redraw_vehicle()
        return True

    # --- plots --------------------------------------------------------------------------------------------

    def clear_plots() -> None:
        for handle in plots:
            handle.remove()
        plots.clear()

    def add_plot(title: str, t_s: np.ndarray, columns: dict[str, np.ndarray], unit: str, order: float) -> None:
        keep = _decimate(len(t_s), PLOT_POINTS)
        series = [{"label": "t (s)"}] + [{"label": name, "stroke": COLORS[j % len(COLORS)], "width": 2}
                                         for j, name in enumerate(columns)]
        data = (np.asarray(t_s, dtype=float)[keep], *(np.asarray(c, dtype=float)[keep] for c in columns.values()))
        with tab:
            plots.append(gui.add_uplot(data, tuple(series), title=title, scales={"x": {"time": False}},
                                       axes=({"label": "t (s)"}, {"label": unit}), legend={"show": True},
                                       height=PLOT_HEIGHT, order=order))

    def plot(t_s: np.ndarray, states: np.ndarray, inputs: np.ndarray, wheels: np.ndarray | None,
             errors: dict[str, np.ndarray]) -> None:
        clear_plots()
        vehicle = view.vehicle
        names = {"x": "x (m)", "y": "y (m)", "theta": "θ (rad)", "phi": "φ (rad)"}
        add_plot(t(session, "mobile.states"), t_s,
                 {names[n]: states[:, i] for i, n in enumerate(vehicle.state_names)}, "m | rad", 20)
        unames = {"v": "v (m/s)", "omega": "ω (rad/s)", "phi_dot": "φ̇ (rad/s)"}
        add_plot(t(session, "mobile.inputs"), t_s,
                 {unames[n]: inputs[:, i] for i, n in enumerate(vehicle.input_names)}, "m/s | rad/s", 21)
        if wheels is not None:
            add_plot(t(session, "mobile.wheels"), t_s, {"ω_right": wheels[:, 0], "ω_left": wheels[:, 1]},
                     "rad/s", 22)
        if errors:
            add_plot(t(session, "mobile.errors"), t_s, errors, "m | rad", 23)

    # --- scene: reference, trace, animation ---------------------------------------------------------------

    def draw_reference(points: np.ndarray | None, goal: list[float] | None) -> None:
        for handle in drawing.pop("reference", []) + [drawing.pop("ref_point", None)]:
            if handle is not None:
                handle.remove()
        handles = []
        size = drawing["robot"].size
        if points is not None and len(points) > 1:
            handles.append(scene.add_line_segments("/mobile/reference", segments(points, Z), REFERENCE_COLOR,
                                                   thickness=0.012 * size))
        if goal is not None:
            handles.append(scene.add_frame("/mobile/goal", axes_length=size, axes_radius=0.04 * size,
                                           position=(float(goal[0]), float(goal[1]), Z), wxyz=_yaw(float(goal[2]))))
        drawing["reference"] = handles

    def draw_trace(points: np.ndarray) -> None:
        if len(points) > 1:
            keep = _decimate(len(points), TRACE_POINTS)
            scene.add_line_segments("/mobile/trace", segments(points[keep], Z), TRACE_COLOR,
                                    thickness=0.015 * drawing["robot"].size)

    def show_frame(k: int) -> None:
        sim = view.sim
        view.frame = k
        view.X = sim.states[k]
        drawing["robot"].update(view.X)
        draw_trace(sim.states[: k + 1, :2])
        if sim.reference_points is not None:
            drawing["ref_point"] = scene.add_icosphere(
                "/mobile/ref_point", radius=0.08 * drawing["robot"].size, color=GOAL_COLOR,
                position=(float(sim.reference_points[k, 0]), float(sim.reference_points[k, 1]), Z))

    def stop() -> None:
        view.playing = False
        view.gen += 1
        start.label = t(session, "mobile.start_drive")

    def play(gen: int) -> None:
        sim = view.sim
        duration = float(sim.t[-1])
        speed = max(1.0, duration / PLAYBACK_S)
        t0 = time.monotonic()
        for _ in range(int(PLAYBACK_S / FRAME_PERIOD) + 2):        # bounded: one pass over the run
            if not view.playing or view.gen != gen:
                return
            now = min((time.monotonic() - t0) * speed, duration)
            try:
                with session.lock:
                    show_frame(min(int(np.searchsorted(sim.t, now)), len(sim.t) - 1))
            except Exception:          # the browser tab went away
                return
            if now >= duration:
                break
            time.sleep(FRAME_PERIOD)
        view.playing = False

    def controller_spec() -> dict:
        spec: dict = {"kind": law_labels.get(law.value, "path_following")}
        ref = ref_labels.get(reference.value, "circle")
        if spec["kind"] == "posture":
            g = numbers(goal_in.value, 3, "goal")
            spec["goal"] = [float(g[0]), float(g[1]), math.radians(g[2])]
            return spec
        spec["speed"] = float(speed_in.value)
        if ref == "line":
            x, y, psi = numbers(line_in.value, 3, "reference").tolist()
            spec["reference"] = {"kind": "line", "point": [x, y], "heading": math.radians(psi)}
        elif ref == "circle":
            x, y, radius = numbers(circle_in.value, 3, "reference").tolist()
            spec["reference"] = {"kind": "circle", "center": [x, y], "radius": radius}
        elif ref == "figure_eight":
            x, y, size = numbers(eight_in.value, 3, "reference").tolist()
            spec["reference"] = {"kind": "figure_eight", "center": [x, y], "size": size}
        else:
            spec["reference"] = {"kind": "waypoints", "points": parse_points(points_in.value, 2, "waypoints").tolist()}
        if spec["kind"] == "tracking":
            spec["point"] = numbers(point_in.value, 2, "point").tolist()
        if spec["kind"] == "pure_pursuit":
            spec["lookahead"] = float(lookahead_in.value)
        return spec

    def run_controller() -> None:
        stop()
        with session.lock:
            display(True)
            if not apply_vehicle():
                return
            try:
                spec = controller_spec()
                sim = simulate_spec(view.vehicle, view.X, float(dt_in.value), float(duration_in.value),
                                    controller=spec)
            except ModelInputError as exc:
                refused(exc)
                return
            view.sim = sim
            goal = sim.reference_path[0].tolist() + [0.0] if len(sim.reference_path) == 1 else None
            if goal is not None:
                goal[2] = spec["goal"][2]
            draw_reference(None if goal is not None else sim.reference_path, goal)
            plot(sim.t, sim.states, sim.inputs, sim.wheel_speeds, sim.errors)
            final = ", ".join(f"{n} = {abs(v[-1]):.3g} (≤ {sim.tolerance.get(n, float('nan')):.3g})"
                              if n in sim.tolerance else f"{n} = {abs(v[-1]):.3g}" for n, v in sim.errors.items())
            key = "mobile.converged" if sim.converged else "mobile.not_converged"
            text = note_html(t(session, key, t=f"{sim.t[-1]:.3g}", errors=final),
                             level="info" if sim.converged else "warning", testid="mobile-status")
            if isinstance(view.vehicle, Car):
                text += note_html(t(session, "mobile.r_min", r=f"{view.vehicle.r_min:.3g}"))
                if sim.steering_saturated:
                    text += note_html(t(session, "mobile.saturated", n=sim.steering_saturated), level="warning")
            if law_labels.get(law.value) == "posture":
                text += note_html(t(session, "mobile.brockett"))
            status.content = text
            frame_camera(np.vstack([sim.states[:, :2], sim.reference_path]))
            show_frame(0)
            view.playing = True
            threading.Thread(target=play, args=(view.gen,), daemon=True).start()

    # --- driving with the sliders -------------------------------------------------------------------------

    def drive_input() -> list[float]:
        if isinstance(view.vehicle, Car):
            return [float(v_sl.value), math.radians(float(phidot_sl.value))]
        if slider_labels.get(sliders.value) == "wheels":
            return list(view.vehicle.body_speeds(float(wr_sl.value), float(wl_sl.value)))
        return [float(v_sl.value), float(w_sl.value)]

    def drive(gen: int) -> None:
        last_plot = 0.0
        for _ in range(MAX_DRIVE_FRAMES):                          # bounded
            if not view.playing or view.gen != gen:
                return
            try:
                with session.lock:
                    sim = simulate(view.vehicle, view.X, FRAME_PERIOD, FRAME_PERIOD, inputs=[drive_input()])
                    view.X = sim.states[-1]
                    t_now = (view.history[-1][0] + FRAME_PERIOD) if view.history else 0.0
                    view.history.append((t_now, view.X.copy(), sim.inputs[0].copy(),
                                         None if sim.wheel_speeds is None else sim.wheel_speeds[0].copy()))
                    del view.history[:-HISTORY]
                    drawing["robot"].update(view.X)
                    draw_trace(np.array([h[1][:2] for h in view.history]))
                    if time.monotonic() - last_plot > 0.5:
                        last_plot = time.monotonic()
                        plot_history()
                        status.content = note_html(t(session, "mobile.driving",
                                                     x=", ".join(f"{v:.3g}" for v in view.X)),
                                                   testid="mobile-status")
            except ModelInputError as exc:
                refused(exc)
                view.playing = False
                return
            except Exception:          # the browser tab went away
                return
            time.sleep(FRAME_PERIOD)
        view.playing = False

    def plot_history() -> None:
        if len(view.history) < 2:
            return
        t_s = np.array([h[0] for h in view.history])
        wheels = None if view.history[0][3] is None else np.array([h[3] for h in view.history])
        plot(t_s, np.array([h[1] for h in view.history]), np.array([h[2] for h in view.history]), wheels, {})

    @start.on_click
    def _start(_: viser.GuiEvent) -> None:
        if view.playing:
            stop()
            return
        stop()
        with session.lock:
            display(True)
            if view.sim is not None or drawing["robot"] is None or not view.history:
                if not apply_vehicle():
                    return
                view.sim = None
                view.history.clear()
                draw_reference(None, None)
            view.playing = True
            start.label = t(session, "mobile.stop")
        threading.Thread(target=drive, args=(view.gen,), daemon=True).start()

    # --- the steerable-wheel robot (the course's last example) -------------------------------------------

    def draw_steerable() -> None:
        """Wheel speeds and angles (v_i, θ_i) for (θ, v, ω), drawn at the origin and tabulated."""
        try:
            rho = parse_points(steer_wheels.value, 2, "wheels")
            cmd = steerable_wheel_commands(rho, math.radians(float(steer_theta.value)), float(steer_v.value),
                                           float(steer_w.value))
        except ModelInputError as exc:
            steer_table.content = note_html(f"{exc.field}: {exc.reason}", level="error")
            return
        if drawing.get("steerable") is not None:
            drawing["steerable"].remove()
        root = drawing["steerable"] = scene.add_frame("/mobile/steerable", show_axes=False)
        reach = max(float(np.abs(rho).max()), 0.1)
        scene.add_cylinder("/mobile/steerable/body", radius=1.25 * reach, height=0.05 * reach, color=BODY_COLOR,
                           opacity=0.5, position=(0.0, 0.0, 0.2 * reach))
        arrows = []
        for i, (p, a, V_i) in enumerate(zip(rho, cmd.angles, cmd.velocities)):
            scene.add_box(f"/mobile/steerable/wheel{i}", color=WHEEL_COLOR, dimensions=(0.3 * reach, 0.08 * reach,
                                                                                     0.2 * reach),
                          position=(float(p[0]), float(p[1]), 0.1 * reach), wxyz=_yaw(float(a)))
            tip = p + reach * np.asarray(V_i)[:2]
            arrows.append([[p[0], p[1], 0.3 * reach], [tip[0], tip[1], 0.3 * reach]])
        scene.add_line_segments("/mobile/steerable/velocities", np.array(arrows, dtype=np.float32), TRACE_COLOR,
                                thickness=0.03 * reach)
        if cmd.icr is not None and np.linalg.norm(cmd.icr) < 20 * reach:
            scene.add_icosphere("/mobile/steerable/icr", radius=0.06 * reach, color=GOAL_COLOR,
                                position=(float(cmd.icr[0]), float(cmd.icr[1]), Z))
        table = np.column_stack([rho, cmd.speeds, np.degrees(cmd.angles), cmd.slip])
        steer_table.content = matrix_html(table, t(session, "mobile.steer_table"), digits=[3, 3, 4, 2, 1],
                                          headers=["a_i (m)", "b_i (m)", "v_i (m/s)", "θ_i (deg)", "slip"],
                                          testid="mobile-steerable") + (
            note_html("ICR: " + ", ".join(f"{c:.3g}" for c in cmd.icr) + " m" if cmd.icr is not None
                      else "ICR at infinity (a translation)"))
        root.visible = True

    for widget in (steer_wheels, steer_theta, steer_v, steer_w):
        widget.on_update(lambda _: draw_steerable())

    # --- widgets ------------------------------------------------------------------------------------------

    def update_visibility() -> None:
        car = kind() == "car"
        r_in.visible = l_in.visible = not car
        L_in.visible = phimax_in.visible = phidot_in.visible = car
        x0_in.label = t(session, "mobile.x0_car" if car else "mobile.x0")
        chosen = mode_labels.get(mode.value)
        driving = chosen == "drive"
        drive_folder.visible, control_folder.visible = driving, chosen == "control"
        steer_folder.visible = chosen == "steerable"
        if drawing["robot"] is not None:
            drawing["robot"].root.visible = chosen != "steerable"
        if chosen == "steerable":
            stop()
            with session.lock:
                display(True)
                draw_steerable()
        elif drawing.get("steerable") is not None:
            drawing.pop("steerable").remove()
        wheels = slider_labels.get(sliders.value) == "wheels" and not car
        sliders.visible = not car
        w_sl.visible = not car and not wheels
        v_sl.visible = not wheels
        wr_sl.visible = wl_sl.visible = wheels
        phidot_sl.visible = car
        ctrl = law_labels.get(law.value, "path_following")
        ref = ref_labels.get(reference.value, "circle")
        posture = ctrl == "posture"
        reference.visible = speed_in.visible = not posture
        goal_in.visible = posture
        line_in.visible = ref == "line" and not posture
        circle_in.visible = ref == "circle" and not posture
        eight_in.visible = ref == "figure_eight" and not posture
        points_in.visible = click.visible = clear.visible = ref == "waypoints" and not posture
        point_in.visible = ctrl == "tracking"
        lookahead_in.visible = ctrl == "pure_pursuit"

    def on_model(_: viser.GuiEvent) -> None:
        stop()
        commas = x0_in.value.count(",")
        if kind() == "car" and commas == 2:
            x0_in.value = x0_in.value + ", 0"
        elif kind() == "unicycle" and commas == 3:
            x0_in.value = x0_in.value.rsplit(",", 1)[0]
        update_visibility()
        show_controllability()
        with session.lock:
            display(True)
            apply_vehicle()

    model.on_update(on_model)
    for widget in (mode, sliders, law, reference):
        widget.on_update(lambda _: update_visibility())
    for widget in (r_in, l_in, L_in, phimax_in, phidot_in):
        widget.on_update(lambda _: (stop(), apply_vehicle()))
    run.on_click(lambda _: run_controller())
    stop_btn.on_click(lambda _: stop())

    @reset.on_click
    def _reset(_: viser.GuiEvent) -> None:
        stop()
        with session.lock:
            view.history.clear()
            apply_vehicle()
            scene.add_line_segments("/mobile/trace", np.zeros((0, 2, 3), dtype=np.float32), TRACE_COLOR)

    @show.on_update
    def _show(_: viser.GuiEvent) -> None:
        display(show.value)

    def on_ground_click(event) -> None:
        """A click on the scene: the ray meets the ground z = 0 at the new waypoint."""
        o, d = np.asarray(event.ray_origin, dtype=float), np.asarray(event.ray_direction, dtype=float)
        if abs(d[2]) < 1e-9 or -o[2] / d[2] <= 0:
            return
        p = o - o[2] / d[2] * d
        with session.lock:
            text = points_in.value.strip()
            points_in.value = (text + "; " if text else "") + f"{p[0]:.2f}, {p[1]:.2f}"
            draw_reference(parse_points(points_in.value, 2, "waypoints"), None)

    @click.on_update
    def _click(_: viser.GuiEvent) -> None:
        if click.value and view.click_callback is None:
            display(True)
            view.click_callback = scene.on_click()(on_ground_click)
        elif not click.value and view.click_callback is not None:
            scene.remove_click_callback(view.click_callback)
            view.click_callback = None

    @clear.on_click
    def _clear(_: viser.GuiEvent) -> None:
        points_in.value = ""
        draw_reference(None, None)

    def other_panel(_: LabSession) -> None:
        """Another panel changed the arm: it is in use, so the mobile robot steps aside."""
        if layer.visible:
            stop()
            display(False)

    session.on_q_change(other_panel)
    session.on_robot_change(other_panel)
    update_visibility()
    show_controllability()
    apply_vehicle()
    status.content = ""
