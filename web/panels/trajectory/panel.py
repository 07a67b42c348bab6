"""The Trajectory panel's widgets and their wiring (see the package's docstring).

Joint mode: start and end configurations (the current pose, a stored pose, or typed, in ° or m), the
profile (cubic, quintic, trapezoid), synchronisation on/off, K_v, K_a per axis, an optional imposed t_f and
optional via points give a ``JointTrajectory`` (or a ``ViaTrajectory``); q(t), q̇(t), q̈(t) are plotted per
axis with the switching (or via) times marked (dashed lines, top axis). Cartesian mode: the tool goes in
straight lines (with via points, segment speeds V_k and blend distance d_1) from the start pose to the end
pose, through ``server.models.arm.trajectory_cartesian``; each sample is solved by the inverse geometric
model; the path is drawn in 3D and the tool point follows it. Play/pause and the time slider move the robot
(``session.set_q``). A refused value shows its reason in its folder and changes nothing.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import viser

from server.models.arm import trajectory_cartesian as cartesian
from server.models.arm.geometric import check_within_limits, forward_batch, tool_transform
from server.models.arm.trajectory_cartesian import CartesianSamples
from server.models.arm.trajectory_joint import PROFILES, JointTrajectory, ViaTrajectory, default_step
from server.models.core.errors import ModelInputError
from web.display import joints_from_display, joints_to_display, note_html, reason_text
from web.i18n import t
from web.inputs import numbers, rows, vector
from web.panels.trajectory import law
from web.panels.trajectory.state import TrajectoryResult, TrajectoryView
from web.panels.trajectory.state import format_values as _format
from web.scene import segments
from web.widgets import CURVE_COLORS, Plots, Replay, StatusLine, set_value, switch_axis

if TYPE_CHECKING:
    from web.session import LabSession

AXIS_COLORS = CURVE_COLORS
SWITCH_COLOR = "#e8590c"
PATH_COLOR = (230, 90, 20)
FRAME_PERIOD = 1 / 25          # s between two animation frames
JOINT_SAMPLES = 600            # samples of a joint trajectory shown in the plots
PLOT_HEIGHT = 250              # px
PATH_WIDTH_PX = 3.0
SOURCES = ("current", "stored", "typed")


class TrajectoryPanel:
    """The Trajectory panel of one session: widgets wired to ``server.models.arm.trajectory_*``."""

    def __init__(self, session: LabSession, tab: viser.GuiTabHandle) -> None:
        self.session, self.tab = session, tab
        self.view = session.trajectory_view = TrajectoryView()
        self.source_labels = {t(session, f"trajectory.src_{s}"): s for s in SOURCES}
        self.replay = Replay(session, FRAME_PERIOD)
        self.plots = self.view.plots = Plots(session.client.gui, tab)
        with tab:
            self._add_widgets()
        self._wire()

    def _add_widgets(self) -> None:
        session, gui = self.session, self.session.client.gui
        sources, typed = tuple(self.source_labels), t(session, "trajectory.src_typed")
        self.mode = gui.add_dropdown(t(session, "trajectory.mode"),
                                     (t(session, "trajectory.joint"), t(session, "trajectory.cartesian")), order=1)
        with gui.add_folder(t(session, "trajectory.ends"), order=2):
            gui.add_html(note_html(t(session, "trajectory.units")))
            self.start_src = gui.add_dropdown(t(session, "trajectory.start"), sources, initial_value=typed)
            self.start_text = gui.add_text(t(session, "trajectory.start_q"), "")
            self.end_src = gui.add_dropdown(t(session, "trajectory.end"), sources, initial_value=typed)
            self.end_text = gui.add_text(t(session, "trajectory.end_q"), "")
            self.stored = gui.add_dropdown(t(session, "trajectory.stored"), ("—",))
            self.store = gui.add_button(t(session, "trajectory.store"))
        with gui.add_folder(t(session, "trajectory.law"), order=3):
            self.profiles = {t(session, f"trajectory.profile.{p}"): p for p in PROFILES}
            self.profile = gui.add_dropdown(t(session, "trajectory.profile"), tuple(self.profiles),
                                            initial_value=t(session, "trajectory.profile.trapezoid"))
            self.sync = gui.add_checkbox(t(session, "trajectory.sync"), True)
            self.kv = gui.add_text(t(session, "trajectory.kv"), "")
            self.ka = gui.add_text(t(session, "trajectory.ka"), "")
            self.tf = gui.add_text(t(session, "trajectory.tf"), "")
            self.joint_via = gui.add_text(t(session, "trajectory.joint_via"), "")
            self.law_error = StatusLine(gui, "trajectory-law-error")
        with gui.add_folder(t(session, "trajectory.task"), order=4, expand_by_default=False):
            self.vmax = gui.add_number(t(session, "trajectory.vmax"), 0.25, min=1e-3, step=0.01)
            self.amax = gui.add_number(t(session, "trajectory.amax"), 1.0, min=1e-3, step=0.05)
            self.via = gui.add_text(t(session, "trajectory.via"), "")
            self.speeds = gui.add_text(t(session, "trajectory.speeds"), "")
            self.blend = gui.add_text(t(session, "trajectory.blend"), "")
            self.task_error = StatusLine(gui, "trajectory-task-error")
        self.generate = gui.add_button(t(session, "trajectory.generate"), order=5)
        self.status = StatusLine(gui, "trajectory-status", order=6)
        self.time_slider = gui.add_slider(t(session, "trajectory.time"), min=0.0, max=1.0, step=0.001,
                                          initial_value=0.0, order=7)
        self.play = gui.add_button(t(session, "trajectory.play"), order=8)
        self.pause = gui.add_button(t(session, "trajectory.pause"), order=9)
        self.show = gui.add_checkbox(t(session, "trajectory.show"), True, order=10)

    def _wire(self) -> None:
        session, layer = self.session, self.session.layer("trajectory")
        self.time_slider.on_update(lambda _: self._locked_show_at())
        self.play.on_click(lambda _: self.start_replay())
        self.pause.on_click(lambda _: self.replay.stop())
        self.store.on_click(lambda _: self.store_pose())
        self.show.on_update(lambda _: setattr(layer, "visible", self.show.value))
        for widget in (self.mode, self.profile, self.sync, self.start_src, self.end_src):
            widget.on_update(lambda _: self.compute())
        self.generate.on_click(lambda _: self.compute())
        self.reset_fields(session)
        session.on_robot_change(self.on_robot)

    def reset_fields(self, s: LabSession) -> None:
        """Defaults for a (new) robot: start at q, end moved within the limits, K_v/K_a of the robot."""
        q = s.q
        j = np.arange(s.robot.dof)
        span = np.where(s.robot.sigma == 1, 0.1, 0.9) * (1.0 - 0.13 * j) * np.where(j % 2 == 0, 1.0, -1.0)
        q_end = np.clip(q + span, s.robot.q_lower, s.robot.q_upper)
        shown = [joints_to_display(v, s.robot.sigma) for v in (q, q_end, s.robot.qd_max, s.robot.qdd_max)]
        for box, values in zip((self.start_text, self.end_text, self.kv, self.ka), shown):
            set_value(box, _format(values))
        for box in (self.tf, self.joint_via, self.speeds, self.blend):
            set_value(box, "")
        self.view.stored = []
        self.stored.options = ("—",)

    def configuration(self, source: str, text: str, name: str) -> np.ndarray:
        """q (rad | m) of a start or end: the current pose, a stored one, or the typed one (within the limits)."""
        kind, session = self.source_labels.get(source, "typed"), self.session
        if kind == "current":
            return session.q.copy()
        if kind == "stored":
            if not self.view.stored:
                raise ModelInputError(name, t(session, "trajectory.no_stored"))
            options = list(self.stored.options)
            return self.view.stored[options.index(self.stored.value) if self.stored.value in options else 0].copy()
        typed = joints_from_display(numbers(text, session.robot.dof, name), session.robot.sigma)
        return check_within_limits(session.robot, vector(typed), name)

    def clear_path(self) -> None:
        for handle in (self.view.path, self.view.tool):
            if handle is not None:
                handle.remove()
        self.view.path = self.view.tool = None

    def draw_path(self, path: np.ndarray) -> None:
        """The tool point's path (task-space line, or the trace of a joint motion) and a marker on it."""
        self.clear_path()
        scene, seg = self.session.client.scene, segments(path)
        if len(seg):
            self.view.path = scene.add_line_segments("/trajectory/path", seg, PATH_COLOR, thickness=PATH_WIDTH_PX,
                                                     thickness_units="screen")
        size = self.session.drawing.size if self.session.drawing is not None else 1.0
        self.view.tool = scene.add_icosphere("/trajectory/tool", radius=0.02 * size, color=PATH_COLOR,
                                             position=(float(path[0, 0]), float(path[0, 1]), float(path[0, 2])))

    def trajectory(self) -> TrajectoryResult:
        """The trajectory the widgets describe (raises ModelInputError)."""
        robot = self.session.robot
        q_a = self.configuration(self.start_src.value, self.start_text.value, "start")
        q_b = self.configuration(self.end_src.value, self.end_text.value, "end")
        if self.cartesian:
            task = law.task_law(tool_transform(robot, vector(q_a)), tool_transform(robot, vector(q_b)), self.via.value,
                                float(self.vmax.value), float(self.amax.value), self.speeds.value, self.blend.value)
            path = cartesian.sample_joint_path(robot, task, default_step(task.tf, cartesian.CARTESIAN_SAMPLES), q0=q_a)
            return TrajectoryResult("cartesian", task, path.t, path.q, path.position, path)
        kv, ka = (joints_from_display(numbers(box.value, robot.dof, name, fill=True), robot.sigma)
                  for box, name in ((self.kv, "kv"), (self.ka, "ka")))
        joint = law.joint_law(robot, q_a, q_b, kv, ka, self.profiles[self.profile.value], self.sync.value,
                              self.tf.value, self.joint_via.value)
        s = joint.sample(default_step(joint.tf, JOINT_SAMPLES))
        return TrajectoryResult("joint", joint, s.t, s.q, forward_batch(robot, rows(s.q))[:, :3, 3], s)

    @property
    def cartesian(self) -> bool:
        """True in task-space mode."""
        return bool(self.mode.value == t(self.session, "trajectory.cartesian"))

    def refuse(self, exc: ModelInputError) -> None:
        """Show why the trajectory was refused: in the status line, and in the folder of the refused field."""
        reason = f"{exc.field}: {reason_text(self.session, exc.reason)}"
        self.status.show(f"{t(self.session, 'trajectory.refused')} — {reason}", "error")
        folder = law.folder_of(exc.field, self.cartesian)
        for name, line in (("law", self.law_error), ("task", self.task_error)):
            if name == folder:
                line.show(reason, "error")
            else:
                line.clear()

    def compute(self) -> None:
        """Build the trajectory from the widgets, plot it, draw its path; show the reason if refused."""
        self.replay.stop()
        with self.session.lock:
            try:
                result = self.trajectory()
            except ModelInputError as exc:
                self.refuse(exc)
                return
            self.law_error.clear()
            self.task_error.clear()
            self.view.result = result
            self.plot(result)
            self.draw_path(result.points)
            tf = float(result.traj.tf)
            self.time_slider.max = max(tf, 1e-3)
            self.time_slider.step = max(tf / 1000, 1e-4)
            set_value(self.time_slider, 0.0)
            self.show_at(0.0)
            self.describe(result)

    def plot(self, result: TrajectoryResult) -> None:
        """q, q̇, q̈ (joint space) or q, P, Ṗ (task space) over t, the switching times marked."""
        self.plots.clear()
        names = [f"q{j + 1}" for j in range(self.session.robot.dof)]
        switches = [x for x in result.traj.switching_times if x > 0]
        s, sigma = result.samples, self.session.robot.sigma
        q_block = ("q(t)", joints_to_display(s.q, sigma), "q (° | m)", names)
        if isinstance(s, CartesianSamples):
            blocks = [q_block, ("P(t)", s.position, "P (m)", ["x", "y", "z"]),
                      ("Ṗ(t)", s.velocity, "Ṗ (m/s)", ["ẋ", "ẏ", "ż"])]
        else:
            blocks = [q_block, ("q̇(t)", joints_to_display(s.qd, sigma), "q̇ (°/s | m/s)", names),
                      ("q̈(t)", joints_to_display(s.qdd, sigma), "q̈ (°/s² | m/s²)", names)]
        axis = switch_axis(float(result.t[-1]), switches, SWITCH_COLOR)
        for k, (title, Y, unit, labels) in enumerate(blocks):
            self.plots.add(title, result.t, list(Y.T), labels, unit=unit, extra_axes=(axis,), height=PLOT_HEIGHT,
                           order=20.0 + k)

    def describe(self, result: TrajectoryResult) -> None:
        """The status: t_f and the law's figures, or (task space) whether every sample was reached."""
        session, traj, s = self.session, result.traj, result.samples
        if isinstance(traj, (JointTrajectory, ViaTrajectory)):
            text = t(session, "trajectory.summary", tf=f"{traj.tf:.4g}",
                     tau="—" if traj.tau is None else f"{traj.tau:.4g}")
            if traj.tf_min < traj.tf * (1 - 1e-9):
                text += " " + t(session, "trajectory.tf_min", tf=f"{traj.tf_min:.4g}")
            if traj.via_times:
                text += " " + t(session, "trajectory.via_times", times=_format(np.round(traj.via_times, 4)))
            axes = "; ".join(f"q{j + 1}: λ={a.lam:.3g}, γ={a.gamma:.3g}" + (" △" if a.triangular else "")
                             for j, a in enumerate(traj.axes))
            self.status.show(text + (f" ({traj.case})" if traj.case else ""), extra=note_html(axes))
            return
        assert isinstance(s, CartesianSamples)
        issues = "".join(note_html(f"t = {issue.t:.3g}–{issue.t_end:.3g} s: {issue.kind} — {issue.detail}",
                                   level="warning") for issue in s.issues[:6])
        reach = t(session, "trajectory.reachable" if s.reachable else "trajectory.unreachable")
        self.status.show(t(session, "trajectory.summary_cart", tf=f"{traj.tf:.4g}", reach=reach),
                         "info" if s.reachable else "warning", extra=issues)

    def show_at(self, t_now: float) -> None:
        """The robot at time t_now (s) and the marker at its tool point."""
        result, session = self.view.result, self.session
        if result is None:
            return
        # joint space: the law itself at t, the marker at its tool point; task space: the sample at (or
        # just after) t, the marker at its point of the planned path
        if isinstance(result.traj, (JointTrajectory, ViaTrajectory)):
            q = result.traj.evaluate(np.array([t_now]))[0][0]
            point = tool_transform(session.robot, vector(q))[:3, 3]
        else:
            k = min(int(np.searchsorted(result.t, t_now)), len(result.t) - 1)
            q, point = result.q[k], result.points[k]
        if self.view.tool is not None:
            self.view.tool.position = (float(point[0]), float(point[1]), float(point[2]))
        self.view.t = t_now
        self.plots.cursor(t_now)
        if q.shape == session.q.shape:
            session.set_q(q)

    def _locked_show_at(self) -> None:
        with self.session.lock:
            self.show_at(float(self.time_slider.value))

    def start_replay(self) -> None:
        """Play from the time shown (from 0 at the end); the time slider's callback moves the robot."""
        if self.view.result is None:
            self.compute()
        result = self.view.result
        if result is None or self.replay.playing:
            return
        tf = float(result.traj.tf)
        start_at = float(self.time_slider.value if self.time_slider.value < tf else 0.0)
        self.replay.start(lambda now: set_value(self.time_slider, now), tf, start_at=start_at)

    def store_pose(self) -> None:
        self.view.stored.append(self.session.q.copy())
        labels = tuple(f"#{k + 1}: {_format(joints_to_display(q, self.session.robot.sigma))}"
                       for k, q in enumerate(self.view.stored))
        self.stored.options = labels
        set_value(self.stored, labels[-1])

    def on_robot(self, s: LabSession) -> None:
        self.replay.stop()
        self.view.result = None
        self.plots.clear()
        self.clear_path()
        self.reset_fields(s)
        self.status.clear()


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Trajectory panel into ``tab``."""
    TrajectoryPanel(session, tab)
