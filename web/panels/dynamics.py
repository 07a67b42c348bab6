"""Panel Dynamics (chapter 9): τ = A(q) q̈ + C(q, q̇) q̇ + g(q) + friction, and simulation.

Per joint: the q_i slider (° or m, shared with the other panels) beside the q̇_i, q̈_i inputs (SI: rad/s,
rad/s² or m/s, m/s²). Shown: τ split into inertial A q̈, centrifugal/Coriolis C q̇, gravity g and friction
parts (bar chart), A(q), C(q, q̇), g(q); the gravity direction g₀ (drawn in 3D). Simulate integrates the
model from (q, q̇) under a controller (``server.models.arm.dynamics.simulate``, RK4, 1 ms) and replays q(t) in
real time; q(t) and the energy E = K + V are plotted. Every number comes from ``server.models.arm.dynamics``.
"""
from __future__ import annotations

import threading
import time
from typing import TYPE_CHECKING

import numpy as np
import viser

from server.models.arm import dynamics
from server.models.core.errors import ModelInputError
from web.display import from_display, matrix_html, note_html, to_display
from web.i18n import t
from web.panels.geometric import slider_label

if TYPE_CHECKING:
    from web.session import LabSession

#: |g₀| (m/s²): the magnitude of the model's default gravity.
G0 = float(np.linalg.norm(dynamics.DEFAULT_GRAVITY))
#: Gravity directions offered (world axes), m/s².
GRAVITY_DIRECTIONS: dict[str, tuple[float, float, float]] = {
    "−z": (0.0, 0.0, -G0), "−y": (0.0, -G0, 0.0), "−x": (-G0, 0.0, 0.0),
    "+x": (G0, 0.0, 0.0), "+y": (0.0, G0, 0.0), "+z": (0.0, 0.0, G0), "0": (0.0, 0.0, 0.0),
}
CONTROLLERS = ("zero", "gravity", "pd", "computed_torque", "constant")
SIM_STEP = 1e-3          # s, integration step of the lab's simulations
REPLAY_FPS = 25.0        # frames per second of the replay
PART_COLORS = ("#1c7ed6", "#f76707", "#2f9e44", "#ae3ec9")   # inertial, Coriolis, gravity, friction
JOINT_COLORS = ("#1c7ed6", "#f76707", "#2f9e44", "#e03131", "#ae3ec9", "#0c8599", "#5c940d", "#862e9c")
_BAR_WIDTH = 0.18
_ORDER_STATE, _ORDER_OPTIONS, _ORDER_NOTE, _ORDER_BARS, _ORDER_TERMS, _ORDER_SIM, _ORDER_PLOTS = range(1, 8)


def rate_label(i: int, prismatic: bool) -> str:
    """Label of the q̇_i, q̈_i inputs of joint i (1-based), with their SI units."""
    return f"q̇{i}, q̈{i} ({'m/s, m/s²' if prismatic else 'rad/s, rad/s²'})"


def bar_data(parts: np.ndarray) -> tuple[np.ndarray, ...]:
    """uPlot data drawing the (k, n) parts of τ as grouped bars: joint j at x = j (1-based), part p as a
    filled rectangle around x = j + offset_p, each series 0 outside its own rectangles."""
    k, n = parts.shape
    offsets = (np.arange(k) - (k - 1) / 2.0) * (_BAR_WIDTH + 0.02)
    xs, ys = [], []
    for j in range(n):
        for p in range(k):
            left, right = j + 1 + offsets[p] - _BAR_WIDTH / 2, j + 1 + offsets[p] + _BAR_WIDTH / 2
            xs.extend([left, left, right, right])
            y = np.zeros((k, 4))
            y[p, 1:3] = parts[p, j]
            ys.append(y)
    return (np.array(xs), *np.concatenate(ys, axis=1))


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Dynamics panel into ``tab``."""
    gui = session.client.gui
    state: dict = {"sliders": [], "rates": [], "folder": None, "bars": None, "plots": [], "goal": None,
                   "stop": threading.Event()}

    with tab:
        gravity = gui.add_dropdown(t(session, "dynamics.gravity"), tuple(GRAVITY_DIRECTIONS), initial_value="−z",
                                   order=_ORDER_OPTIONS)
        friction = gui.add_checkbox(t(session, "dynamics.friction"), True, order=_ORDER_OPTIONS)
        show_3d = gui.add_checkbox(t(session, "dynamics.show"), False, order=_ORDER_OPTIONS)
        note = gui.add_html("", order=_ORDER_NOTE)
        terms_html = gui.add_html("", order=_ORDER_TERMS)
        sim_folder = gui.add_folder(t(session, "dynamics.simulation"), order=_ORDER_SIM)
        with sim_folder:
            controller = gui.add_dropdown(t(session, "dynamics.controller"), CONTROLLERS, initial_value="zero")
            gui.add_html(note_html(t(session, "dynamics.controllers")))
            duration = gui.add_number(t(session, "dynamics.duration"), 3.0, min=0.1, max=20.0, step=0.1)
            goal_button = gui.add_button(t(session, "dynamics.set_goal"))
            goal_html = gui.add_html("")
            simulate_button = gui.add_button(t(session, "dynamics.simulate"))
            stop_button = gui.add_button(t(session, "dynamics.stop"))
            sim_status = gui.add_html("")

    def gravity_vector() -> np.ndarray:
        return np.array(GRAVITY_DIRECTIONS[gravity.value])

    def rates() -> tuple[np.ndarray, np.ndarray]:
        values = np.array([r.value for r in state["rates"]], dtype=float).reshape(-1, 2)
        return values[:, 0], values[:, 1]

    # --- widgets that depend on the robot ---------------------------------------------------------

    def build_state_inputs(s: LabSession) -> None:
        if state["folder"] is not None:
            state["folder"].remove()
        with tab:
            folder = gui.add_folder(t(s, "dynamics.state"), order=_ORDER_STATE)
        sliders, rate_inputs = [], []
        with folder:
            for i, (joint, lower, upper, value) in enumerate(
                    zip(s.robot.joints, s.robot.q_lower, s.robot.q_upper, s.q), start=1):
                prismatic = joint.is_prismatic
                low, high = to_display(lower, not prismatic), to_display(upper, not prismatic)
                slider = gui.add_slider(slider_label(i, prismatic), min=low, max=high,
                                        step=(high - low) / 720 if prismatic else 0.5,
                                        initial_value=float(np.clip(to_display(value, not prismatic), low, high)))
                slider.on_update(lambda _, index=i - 1, p=prismatic: on_slider(index, p))
                rate = gui.add_vector2(rate_label(i, prismatic), (0.0, 0.0), step=0.01)
                rate.on_update(lambda _: refresh(session))
                sliders.append(slider)
                rate_inputs.append(rate)
        state["folder"], state["sliders"], state["rates"] = folder, sliders, rate_inputs

    def build_plots(s: LabSession) -> None:
        for handle in [state["bars"], *state["plots"]]:
            if handle is not None:
                handle.remove()
        n = s.robot.dof
        names = [t(s, f"dynamics.part.{p}") for p in ("inertial", "coriolis", "gravity", "friction")]
        with tab:
            state["bars"] = gui.add_uplot(
                bar_data(np.zeros((4, n))),
                ({"label": "x"}, *({"label": name, "stroke": color, "fill": color + "99", "fillTo": 0.0,
                                    "width": 1.0, "points": {"show": False}}
                                   for name, color in zip(names, PART_COLORS))),
                title=t(s, "dynamics.bars"), scales={"x": {"time": False, "range": (0.5, n + 0.5)}},
                axes=({"splits": tuple(float(j) for j in range(1, n + 1)),
                       "values": tuple(f"q{j}" for j in range(1, n + 1))}, {"label": "N·m | N"}),
                aspect=1.6, order=_ORDER_BARS)
            empty = (np.array([0.0, 1.0]),)
            q_plot = gui.add_uplot(
                empty + tuple(np.zeros(2) for _ in range(n)),
                ({"label": "t (s)"}, *({"label": f"q{j + 1}", "stroke": JOINT_COLORS[j % len(JOINT_COLORS)],
                                        "width": 1.5} for j in range(n))),
                title=t(s, "dynamics.q_plot"), scales={"x": {"time": False}}, aspect=1.6, order=_ORDER_PLOTS,
                visible=False)
            e_plot = gui.add_uplot(
                empty + (np.zeros(2),) * 3,
                ({"label": "t (s)"}, {"label": "E = K + V", "stroke": "#e03131", "width": 2.0},
                 {"label": "K", "stroke": "#1c7ed6", "width": 1.0}, {"label": "V", "stroke": "#2f9e44", "width": 1.0}),
                title=t(s, "dynamics.energy_plot"), scales={"x": {"time": False}}, aspect=1.6,
                order=_ORDER_PLOTS, visible=False)
        state["plots"] = [q_plot, e_plot]

    # --- display of the dynamic model at the current state --------------------------------------------

    def refresh(s: LabSession) -> None:
        with s.lock:
            if len(state["rates"]) != s.robot.dof:
                return
            qd, qdd = rates()
            try:
                terms = dynamics.dynamic_terms(s.robot, s.q, qd, qdd, gravity_vector(), friction.value)
            except ModelInputError as exc:
                note.content = note_html(exc.reason, level="error", testid="dynamics-error")
                terms_html.content = ""
                state["bars"].visible = False
                simulate_button.disabled = True
                return
            note.content = ""
            state["bars"].visible = True
            simulate_button.disabled = False
            parts = np.vstack([terms.inertial, terms.coriolis, terms.g, terms.friction])
            state["bars"].data = bar_data(parts)
            digits = 4 if s.robot.dof <= 4 else 3
            terms_html.content = "".join([
                matrix_html(terms.tau, t(s, "dynamics.tau"), testid="dynamics-tau", digits=digits),
                matrix_html(parts, t(s, "dynamics.parts"), testid="dynamics-parts", digits=digits),
                matrix_html(terms.A, "A(q)", testid="dynamics-A", digits=digits),
                matrix_html(terms.C, "C(q, q̇)", testid="dynamics-C", digits=digits),
                matrix_html(terms.g, "g(q)", testid="dynamics-g", digits=digits),
            ])

    def draw_gravity(s: LabSession) -> None:
        size = s.drawing.size if s.drawing is not None else 1.0
        g0 = gravity_vector()
        s.layer("dynamics").visible = show_3d.value
        norm = float(np.linalg.norm(g0))
        centre = s.robot.base[:3, 3] + np.array([-0.6, -0.6, 0.4]) * size    # beside the base, clear of the arm
        half = 0.2 * size * (g0 / norm if norm > 0 else np.zeros(3))
        start, end = centre - half, centre + half
        s.client.scene.add_arrows("/dynamics/gravity", np.array([[start, end]]), (200, 40, 40),
                                          shaft_radius=0.01 * size, head_radius=0.025 * size,
                                          head_length=0.06 * size, visible=norm > 0)
        s.client.scene.add_label("/dynamics/gravity_label", "g₀", position=tuple(end), visible=norm > 0)

    def show_goal(s: LabSession) -> None:
        goal_html.content = matrix_html(state["goal"], t(s, "dynamics.goal"), testid="dynamics-goal")

    # --- simulation ------------------------------------------------------------------------------------

    def control(s: LabSession, qd: np.ndarray, qdd: np.ndarray) -> dynamics.Control:
        kind = controller.value
        if kind == "constant":
            tau = dynamics.inverse_dynamics(s.robot, s.q, qd, qdd, gravity_vector(), friction.value)
            return dynamics.Control(kind, tau=tau)
        if kind in ("pd", "computed_torque"):
            return dynamics.Control(kind, q_ref=state["goal"], gravity_compensation=True)
        return dynamics.Control(kind)

    def replay(s: LabSession, robot, sim: dynamics.Simulation, stop: threading.Event) -> None:
        """Set q(t) on the session in real time (until the end, Stop, another robot or a GUI rebuild)."""
        start, built = time.monotonic(), s.gui_generation
        frame = 1.0 / REPLAY_FPS
        while not stop.is_set():
            elapsed = time.monotonic() - start
            k = min(int(np.searchsorted(sim.t, elapsed)), len(sim.t) - 1)
            with s.lock:
                if s.robot is not robot or s.gui_generation != built:
                    return
                s.set_q(sim.q[k])
            if k == len(sim.t) - 1:
                return
            stop.wait(frame)

    @simulate_button.on_click
    def _simulate(_: viser.GuiEvent) -> None:
        with session.lock:
            state["stop"].set()
            stop = state["stop"] = threading.Event()
            qd, qdd = rates()
            try:
                sim = dynamics.simulate(session.robot, session.q, qd, float(duration.value), SIM_STEP,
                                        control(session, qd, qdd), gravity_vector(), friction.value)
            except ModelInputError as exc:
                sim_status.content = note_html(exc.reason, level="error", testid="dynamics-sim-status")
                return
            done = t(session, "dynamics.sim_done", n=len(sim.t))
            level, text = ("warning", sim.reason) if sim.diverged else ("info", done)
            sim_status.content = note_html(text, level=level, testid="dynamics-sim-status")
            every = max(1, len(sim.t) // 1000)
            q_plot, e_plot = state["plots"]
            q_plot.data = (sim.t[::every], *sim.q[::every].T)
            e_plot.data = (sim.t[::every], sim.energy[::every], sim.kinetic[::every], sim.potential[::every])
            q_plot.visible = e_plot.visible = True
            robot = session.robot
        threading.Thread(target=replay, args=(session, robot, sim, stop), daemon=True).start()

    @stop_button.on_click
    def _stop(_: viser.GuiEvent) -> None:
        state["stop"].set()

    @goal_button.on_click
    def _goal(_: viser.GuiEvent) -> None:
        with session.lock:
            state["goal"] = session.q.copy()
            show_goal(session)

    # --- wiring --------------------------------------------------------------------------------------

    def on_slider(index: int, prismatic: bool) -> None:
        with session.lock:
            sliders = state["sliders"]
            if index >= len(sliders) or len(sliders) != session.robot.dof:
                return
            q = session.q.copy()
            q[index] = from_display(sliders[index].value, not prismatic)
            session.set_q(q)

    def sync_sliders(s: LabSession) -> None:
        for slider, joint, value in zip(state["sliders"], s.robot.joints, s.q):
            shown = to_display(value, not joint.is_prismatic)
            if abs(slider.value - shown) > 1e-9:
                slider.value = shown

    @gravity.on_update
    def _gravity(_: viser.GuiEvent) -> None:
        with session.lock:
            draw_gravity(session)
            refresh(session)

    @friction.on_update
    def _friction(_: viser.GuiEvent) -> None:
        refresh(session)

    @show_3d.on_update
    def _show(_: viser.GuiEvent) -> None:
        session.layer("dynamics").visible = show_3d.value

    def on_robot(s: LabSession) -> None:
        state["stop"].set()
        state["goal"] = s.robot.q_home()
        build_state_inputs(s)
        build_plots(s)
        show_goal(s)
        sim_status.content = ""
        draw_gravity(s)
        refresh(s)

    def on_q(s: LabSession) -> None:
        sync_sliders(s)
        refresh(s)

    on_robot(session)
    session.on_robot_change(on_robot)
    session.on_q_change(on_q)
