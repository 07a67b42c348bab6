"""Panel Dynamics (chapter 9): τ = A(q) q̈ + C(q, q̇) q̇ + g(q) + friction, and simulation.

Per joint: the q_i slider (° or m, shared with the other panels) beside the q̇_i, q̈_i inputs (SI: rad/s,
rad/s² or m/s, m/s²). Shown: τ split into inertial A q̈, centrifugal/Coriolis C q̇, gravity g and friction
parts (bar chart), A(q), C(q, q̇), g(q); the gravity direction g₀ (drawn in 3D). Simulate integrates the
model from (q, q̇) under a controller (``server.models.arm.dynamics.simulate``, RK4, 1 ms) and replays q(t) in
real time; q(t) and the energy E = K + V are plotted. Every number comes from ``server.models.arm.dynamics``.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Callable

import numpy as np
import viser
from viser import uplot

from server.models.arm import dynamics
from server.models.core.errors import ModelInputError
from web.chart_export import Chart, chart_of
from web.display import note_html, reason_text
from web.i18n import t
from web.widgets import DOWNLOAD_ORDER_STEP, JointSliders, MatrixDisplay, Plots, Replay, StatusLine, add_downloads

if TYPE_CHECKING:
    from server.models.robot import Robot
    from web.session import LabSession

#: |g₀| (m/s²): the magnitude of the model's default gravity.
G0 = float(np.linalg.norm(dynamics.DEFAULT_GRAVITY))
#: Gravity directions offered (world axes), m/s².
GRAVITY_DIRECTIONS: dict[str, tuple[float, float, float]] = {
    "−z": (0.0, 0.0, -G0), "−y": (0.0, -G0, 0.0), "−x": (-G0, 0.0, 0.0),
    "+x": (G0, 0.0, 0.0), "+y": (0.0, G0, 0.0), "+z": (0.0, 0.0, G0), "0": (0.0, 0.0, 0.0),
}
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


class DynamicsPanel:
    """The Dynamics panel of one session: its widgets, and the wiring of them to ``server.models.arm.dynamics``."""

    def __init__(self, session: LabSession, tab: viser.GuiTabHandle) -> None:
        self.session, self.tab = session, tab
        gui = self.gui = session.client.gui
        self.sliders: JointSliders | None = None
        self.rates: list[viser.GuiVector2Handle] = []
        self.bars: viser.GuiUplotHandle | None = None
        self.bars_downloads: viser.GuiButtonGroupHandle | None = None
        self.parts = np.zeros((4, 0))      # the parts of τ the bars show (4, n)
        self.plots = Plots(gui, tab)
        self.goal = session.robot.q_home()
        self.replay = Replay(session, 1.0 / REPLAY_FPS)
        with tab:
            self.gravity = gui.add_dropdown(t(session, "dynamics.gravity"), tuple(GRAVITY_DIRECTIONS),
                                            initial_value="−z", order=_ORDER_OPTIONS)
            self.friction = gui.add_checkbox(t(session, "dynamics.friction"), True, order=_ORDER_OPTIONS)
            self.show_3d = gui.add_checkbox(t(session, "dynamics.show"), False, order=_ORDER_OPTIONS)
            self.note = gui.add_html("", order=_ORDER_NOTE)
            self.terms = MatrixDisplay(gui, order=_ORDER_TERMS)
            with gui.add_folder(t(session, "dynamics.simulation"), order=_ORDER_SIM):
                self.control_kinds = {t(session, f"dynamics.control.{k}"): k for k in dynamics.CONTROL_KINDS}
                self.controller = gui.add_dropdown(t(session, "dynamics.controller"), tuple(self.control_kinds),
                                                   initial_value=t(session, "dynamics.control.zero"))
                gui.add_html(note_html(t(session, "dynamics.controllers")))
                self.duration = gui.add_number(t(session, "dynamics.duration"), 3.0, min=0.1, max=20.0, step=0.1)
                self.goal_button = gui.add_button(t(session, "dynamics.set_goal"))
                self.goal_html = MatrixDisplay(gui)
                self.simulate_button = gui.add_button(t(session, "dynamics.simulate"))
                self.stop_button = gui.add_button(t(session, "dynamics.stop"))
                self.sim_status = StatusLine(gui, "dynamics-sim-status")
        self._wire()

    def _wire(self) -> None:
        session = self.session
        self.gravity.on_update(lambda _: self._locked(self.draw_gravity, self.refresh))
        self.friction.on_update(lambda _: self.refresh())
        self.show_3d.on_update(lambda _: setattr(session.layer("dynamics"), "visible", self.show_3d.value))
        self.simulate_button.on_click(lambda _: self.simulate())
        self.stop_button.on_click(lambda _: self.replay.stop())
        self.goal_button.on_click(lambda _: self._locked(self.set_goal))
        self.on_robot(session)
        session.on_robot_change(self.on_robot)
        self.numbers = session.when_shown("dynamics", lambda _: self.refresh())  # τ, A, C, g: while in view
        session.on_q_change(self.on_q)

    def _locked(self, *steps: Callable[[], None]) -> None:
        with self.session.lock:
            for step in steps:
                step()

    def gravity_vector(self) -> np.ndarray:
        return np.array(GRAVITY_DIRECTIONS[self.gravity.value])

    def state_rates(self) -> tuple[np.ndarray, np.ndarray]:
        """(q̇, q̈) as typed, SI units."""
        values = np.array([r.value for r in self.rates], dtype=float).reshape(-1, 2)
        return values[:, 0], values[:, 1]

    # --- widgets that depend on the robot ---------------------------------------------------------

    def build_state_inputs(self) -> None:
        """The q_i sliders, each followed by its q̇_i, q̈_i input."""
        if self.sliders is not None:
            self.sliders.remove()
        self.rates = []

        def add_rate(i: int, prismatic: bool) -> None:
            rate = self.gui.add_vector2(rate_label(i + 1, prismatic), (0.0, 0.0), step=0.01)
            rate.on_update(lambda _: self.refresh())
            self.rates.append(rate)

        self.sliders = JointSliders(self.session, self.tab, t(self.session, "dynamics.state"), _ORDER_STATE,
                                    after_each=add_rate)

    def build_plots(self) -> None:
        """The τ bar chart and the (hidden until a simulation) q(t) and energy charts."""
        s, gui = self.session, self.gui
        for old in (self.bars, self.bars_downloads):
            if old is not None:
                old.remove()
        self.plots.clear()
        n = s.robot.dof
        names = [t(s, f"dynamics.part.{p}") for p in ("inertial", "coriolis", "gravity", "friction")]
        bar_series: list[uplot.Series] = [{"label": name, "stroke": color, "fill": color + "99", "fillTo": 0.0,
                                           "width": 1.0, "points": {"show": False}}
                                          for name, color in zip(names, PART_COLORS)]
        with self.tab:
            self.bars = gui.add_uplot(
                bar_data(np.zeros((4, n))), ({"label": "x"}, *bar_series),
                title=t(s, "dynamics.bars"), scales={"x": {"time": False, "range": (0.5, n + 0.5)}},
                axes=({"splits": tuple(float(j) for j in range(1, n + 1)),
                       "values": tuple(f"q{j}" for j in range(1, n + 1))}, {"label": "N·m | N"}),
                aspect=1.6, order=_ORDER_BARS)
            bars = self.bars
            self.bars_downloads = add_downloads(gui, t(s, "dynamics.bars"), self.parts_chart,
                                                order=_ORDER_BARS + DOWNLOAD_ORDER_STEP,
                                                picture=lambda: chart_of(bars.title or "", bars.data, bars.series,
                                                                         bars.axes))
        empty = np.array([0.0, 1.0])
        self.plots.add(t(s, "dynamics.q_plot"), empty, [np.zeros(2)] * n, [f"q{j + 1}" for j in range(n)],
                       unit="q (rad | m)", colors=JOINT_COLORS, width=1.5, legend=False, aspect=1.6,
                       order=_ORDER_PLOTS, visible=False)
        self.plots.add(t(s, "dynamics.energy_plot"), empty, [np.zeros(2)] * 3, ["E = K + V", "K", "V"], unit="E (J)",
                       colors=("#e03131", "#1c7ed6", "#2f9e44"), width=(2.0, 1.0, 1.0), legend=False, aspect=1.6,
                       order=_ORDER_PLOTS + 0.5, visible=False)     # after q(t) and its download row

    def parts_chart(self) -> Chart:
        """The parts of τ shown by the bars, per joint j (what the bars' CSV holds)."""
        s = self.session
        names = tuple(t(s, f"dynamics.part.{p}") for p in ("inertial", "coriolis", "gravity", "friction"))
        return Chart(t(s, "dynamics.bars"), np.arange(1.0, self.parts.shape[1] + 1), tuple(self.parts), names,
                     PART_COLORS, "j", "τ (N·m | N)")

    # --- display of the dynamic model at the current state --------------------------------------------

    def refresh(self) -> None:
        """τ and its parts, A, C, g at (q, q̇, q̈), or the model's reason for refusing them."""
        s = self.session
        with s.lock:
            if len(self.rates) != s.robot.dof or self.bars is None:
                return
            qd, qdd = self.state_rates()
            try:
                terms = dynamics.dynamic_terms(s.robot, s.q, qd, qdd, self.gravity_vector(), self.friction.value)
            except ModelInputError as exc:
                self.note.content = note_html(reason_text(s, exc.reason), level="error", testid="dynamics-error")
                self.terms.clear()
                self.bars.visible = False
                if self.bars_downloads is not None:
                    self.bars_downloads.visible = False
                self.simulate_button.disabled = True
                return
            self.note.content = ""
            self.bars.visible = True
            if self.bars_downloads is not None:
                self.bars_downloads.visible = True
            self.simulate_button.disabled = False
            parts = np.vstack([terms.inertial, terms.coriolis, terms.g, terms.friction])
            self.bars.data = bar_data(parts)
            self.parts = parts
            digits, comma = (4 if s.robot.dof <= 4 else 3), s.language == "fr"
            blocks = ((terms.tau, "dynamics.tau", "tau"), (parts, "dynamics.parts", "parts"), (terms.A, "A(q)", "A"),
                      (terms.C, "C(q, q̇)", "C"), (terms.g, "g(q)", "g"))
            self.terms.show(*(MatrixDisplay.matrix(M, t(s, title), testid=f"dynamics-{key}", digits=digits,
                                                   comma=comma) for M, title, key in blocks))

    def draw_gravity(self) -> None:
        """The arrow g₀ beside the robot's base, under the "dynamics" layer."""
        s = self.session
        size = s.drawing.size if s.drawing is not None else 1.0
        g0 = self.gravity_vector()
        s.layer("dynamics").visible = self.show_3d.value
        norm = float(np.linalg.norm(g0))
        centre = s.robot.base[:3, 3] + np.array([-0.6, -0.6, 0.4]) * size    # beside the base, clear of the arm
        half = 0.2 * size * (g0 / norm if norm > 0 else np.zeros(3))
        start, end = centre - half, centre + half
        s.client.scene.add_arrows("/dynamics/gravity", np.array([[start, end]]), (200, 40, 40),
                                  shaft_radius=0.01 * size, head_radius=0.025 * size,
                                  head_length=0.06 * size, visible=norm > 0)
        s.client.scene.add_label("/dynamics/gravity_label", "g₀", position=(float(end[0]), float(end[1]),
                                                                             float(end[2])), visible=norm > 0)

    def set_goal(self) -> None:
        self.goal = self.session.q.copy()
        self.show_goal()

    def show_goal(self) -> None:
        self.goal_html.show(MatrixDisplay.matrix(self.goal, t(self.session, "dynamics.goal"), testid="dynamics-goal",
                                                 comma=self.session.language == "fr"))

    # --- simulation ------------------------------------------------------------------------------------

    def control(self, qd: np.ndarray, qdd: np.ndarray) -> dynamics.Control:
        s, kind = self.session, self.control_kinds[self.controller.value]
        if kind == "constant":
            tau = dynamics.inverse_dynamics(s.robot, s.q, qd, qdd, self.gravity_vector(), self.friction.value)
            return dynamics.Control(kind, tau=tau)
        if kind in ("pd", "computed_torque"):
            return dynamics.Control(kind, q_ref=self.goal, gravity_compensation=True)
        return dynamics.Control(kind)

    def simulate(self) -> None:
        """Integrate from (q, q̇) under the controller, plot q(t) and E(t), replay q(t) in real time."""
        s = self.session
        with s.lock:
            self.replay.stop()
            qd, qdd = self.state_rates()
            try:
                sim = dynamics.simulate(s.robot, s.q, qd, float(self.duration.value), SIM_STEP,
                                        self.control(qd, qdd), self.gravity_vector(), self.friction.value)
            except ModelInputError as exc:
                self.sim_status.show(reason_text(s, exc.reason), "error")
                return
            done = t(s, "dynamics.sim_done", n=len(sim.t))
            self.sim_status.show(*((reason_text(s, sim.reason), "warning") if sim.diverged else (done, "info")))
            every = max(1, len(sim.t) // 1000)
            q_plot, e_plot = self.plots.handles
            q_plot.data = (sim.t[::every], *sim.q[::every].T)
            e_plot.data = (sim.t[::every], sim.energy[::every], sim.kinetic[::every], sim.potential[::every])
            self.plots.set_visible(True)
            robot = s.robot
            self.replay.start(lambda now: self.replay_frame(robot, sim, now), float(sim.t[-1]))

    def replay_frame(self, robot: Robot, sim: dynamics.Simulation, now: float) -> bool:
        """Set q(now) on the session; False (the replay ends) once another robot is shown."""
        if self.session.robot is not robot:
            return False
        self.session.set_q(sim.q[min(int(np.searchsorted(sim.t, now)), len(sim.t) - 1)])
        self.plots.cursor(now)
        return True

    # --- wiring --------------------------------------------------------------------------------------

    def on_robot(self, s: LabSession) -> None:
        self.replay.stop()
        self.goal = s.robot.q_home()
        self.build_state_inputs()
        self.build_plots()
        self.show_goal()
        self.sim_status.clear()
        self.draw_gravity()
        self.refresh()

    def on_q(self, s: LabSession) -> None:
        if self.sliders is not None:
            self.sliders.sync()
        self.numbers(s)


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Dynamics panel into ``tab``."""
    DynamicsPanel(session, tab)
