"""The Redundancy panel's wiring: its widgets to ``differential.solve_mdi`` and the played motion."""
from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np
import viser

from server.models.arm import differential
from server.models.arm import resolved_rate as motion
from server.models.core.errors import ModelInputError
from web.display import decimal, note_html, reason_text
from web.i18n import t
from web.inputs import numbers
from web.panels.redundancy import table
from web.widgets import MatrixDisplay, Plots, Replay, StatusLine, set_value

if TYPE_CHECKING:
    from web.session import LabSession

KEY = "redundancy"
#: Wall-clock period of the replay (s) and the sampling of the played motion.
FRAME_S = 0.04
#: The secondary objectives offered: none, the model's named ones, or a q̇_0 typed by the student.
OBJECTIVES = ("none", *differential.SECONDARY_OBJECTIVES, "typed")
#: Gain k of q̇_0 = k·(−∇H) or k·∇w shown first: the gradients are small (H is normalised by the joint ranges).
DEFAULT_GAIN = {"joint_limits": 40.0, "manipulability": 10.0}
#: Each method's symbol, the row label of the table (the same in both languages).
SYMBOLS = {"inverse": "J⁻¹", "pinv": "J⁺", "weighted": "J⁺_W", "dls": "J⁺_λ"}


def redundant_task(robot) -> str:
    """The robot's default task (``differential.default_task``), or the first smaller task of
    ``differential.TASKS`` with fewer rows than joints, so that the arm is redundant for it."""
    names = list(differential.TASKS)
    start = names.index(differential.default_task(robot))
    for name in names[start:]:
        if len(differential.TASKS[name]) < robot.dof:
            return name
    return names[start]


class RedundancyPanel:
    """ẋ typed in, q̇ by J⁻¹, J⁺, J⁺_W, J⁺_λ and the null-space term (I − J⁺J)·q̇_0; Play moves the robot."""

    def __init__(self, session: LabSession, tab: viser.GuiTabHandle) -> None:
        self.session, self.tab = session, tab
        gui = session.client.gui
        self.methods = {t(session, f"redundancy.method.{m}"): m for m in differential.MDI_METHODS}
        self.objectives = {t(session, f"redundancy.objective.{o}"): o for o in OBJECTIVES}
        self.tasks = {t(session, f"task.{k}"): k for k in differential.TASKS}
        self.replay = Replay(session, FRAME_S)
        self.motion: motion.Motion | None = None
        with tab:
            gui.add_markdown(t(session, "redundancy.intro"))
            self.task = gui.add_dropdown(t(session, "redundancy.task"), tuple(self.tasks),
                                         initial_value=t(session, f"task.{redundant_task(session.robot)}"))
            self.xdot = gui.add_text(t(session, "redundancy.xdot"), initial_value="")
            self.rows = gui.add_html("")
            self.method = gui.add_dropdown(t(session, "redundancy.method"), tuple(self.methods),
                                           initial_value=t(session, "redundancy.method.pinv"))
            self.weights = gui.add_text(t(session, "redundancy.weights"), initial_value="")
            self.damping = gui.add_number(t(session, "redundancy.damping"), initial_value=0.05, min=1e-4,
                                          max=10.0, step=0.01)
            self.objective = gui.add_dropdown(t(session, "redundancy.objective"), tuple(self.objectives),
                                              initial_value=t(session, "redundancy.objective.joint_limits"))
            self.gain = gui.add_number(t(session, "redundancy.gain"), initial_value=DEFAULT_GAIN["joint_limits"],
                                       step=1.0)
            self.qdot0 = gui.add_text(t(session, "redundancy.qdot0"), initial_value="")
            self.duration = gui.add_number(t(session, "redundancy.duration"), initial_value=3.0, min=0.1,
                                           max=motion.MAX_DURATION_S, step=0.5)
            self.play = gui.add_button(t(session, "redundancy.play"))
            self.stop = gui.add_button(t(session, "redundancy.stop"))
            self.status = StatusLine(gui, "redundancy-status")
            self.figures = MatrixDisplay(gui)
        self.plots = Plots(gui, tab)
        self.reset_fields(session)
        for widget in (self.xdot, self.method, self.weights, self.damping, self.gain, self.qdot0):
            widget.on_update(lambda _: self.refresh())
        self.task.on_update(lambda _: self.on_task())
        self.objective.on_update(lambda _: self.on_objective())
        self.play.on_click(lambda _: self.on_play())
        self.stop.on_click(lambda _: self.replay.stop())
        session.on_q_change(session.when_shown(KEY, self.update))  # its q̇ table: while the tab is open
        session.on_robot_change(self.on_robot)
        self.update(session)

    # --- the form ---------------------------------------------------------------------------

    @property
    def task_name(self) -> str:
        """The chosen task's name in ``differential.TASKS`` (the dropdown shows its label)."""
        return self.tasks.get(self.task.value, redundant_task(self.session.robot))

    def reset_fields(self, s: LabSession) -> None:
        """ẋ = 0 for the task's rows, W = 1 per joint, q̇_0 = 0 (the fields sized for the robot and task)."""
        m = len(differential.task_rows(self.task_name))
        set_value(self.xdot, ", ".join(["0"] * m))
        set_value(self.weights, ", ".join(["1"] * s.robot.dof))
        set_value(self.qdot0, ", ".join(["0"] * s.robot.dof))
        names = [table.TWIST_NAMES[r] for r in differential.task_rows(self.task_name)]
        self.rows.content = note_html(t(s, "redundancy.rows", rows=", ".join(names)))

    def request(self, s: LabSession) -> motion.Request:
        """The form read into the model's inputs (ModelInputError naming the field for a malformed one)."""
        rows = differential.task_rows(self.task_name)
        method = self.methods.get(self.method.value, "pinv")
        weights = numbers(self.weights.value, s.robot.dof, "W", fill=True) if method == "weighted" else None
        objective = self.objectives.get(self.objective.value, "none")
        qdot0: str | np.ndarray | None = None if objective == "none" else objective
        if objective == "typed":
            qdot0 = numbers(self.qdot0.value, s.robot.dof, "q̇_0", fill=True)
        return motion.Request(self.task_name, numbers(self.xdot.value, len(rows), "ẋ", fill=True), method,
                              weights, float(self.damping.value), qdot0, float(self.gain.value))

    # --- what is shown ----------------------------------------------------------------------

    def update(self, s: LabSession) -> None:
        """q̇ at the session's q by every method (with the chosen q̇_0), and the null-space term."""
        try:
            request = self.request(s)
        except ModelInputError as exc:
            self.status.show(reason_text(s, exc.reason), "error")
            return
        rows, refused, notes = [], [], []
        chosen: differential.MDIResult | None = None
        for method in self.methods.values():
            try:
                result = motion.qdot_at(s.robot, s.q, replace(request, method=method))
            except ModelInputError as exc:
                refused.append((SYMBOLS[method], reason_text(s, exc.reason)))
                continue
            rows.append((SYMBOLS[method], np.append(result.qdot, np.linalg.norm(result.qdot))))
            chosen = result if method == request.method else chosen
            notes += [f"{SYMBOLS[method]}: {reason_text(s, result.note)}"] if result.note else []
        headers = table.joint_headers([j.is_prismatic for j in s.robot.joints])
        blocks = [table.labelled_table(t(s, "redundancy.compare"), headers, rows, testid="redundancy-compare",
                                              comma=s.language == "fr")]
        if request.qdot0 is not None:
            try:
                null = motion.qdot_at(s.robot, s.q, replace(request, method="pinv"),
                                      xdot=np.zeros_like(request.xdot)).qdot
                blocks.append(table.labelled_table(t(s, "redundancy.null"), headers,
                                                   [("(I − J⁺J)·q̇_0", np.append(null, np.linalg.norm(null)))],
                                                   testid="redundancy-null", comma=s.language == "fr"))
            except ModelInputError as exc:
                refused.append(("q̇_0", reason_text(s, exc.reason)))
        self.figures.show(*blocks, table.refusals(refused))
        self.show_status(s, chosen, notes)

    def show_status(self, s: LabSession, chosen: differential.MDIResult | None, notes: list[str]) -> None:
        if chosen is None:
            self.status.show(t(s, "redundancy.refused"), "error")
        elif not chosen.compatible:
            self.status.show(t(s, "redundancy.incompatible",
                               residual=decimal(f"{np.linalg.norm(chosen.residual):.4g}", s.language == "fr")), "warning")
        elif notes:
            self.status.show("; ".join(notes), "warning")
        else:
            self.status.show(t(s, "redundancy.ready", residual=f"{np.linalg.norm(chosen.residual):.3g}"))

    def refresh(self) -> None:
        with self.session.lock:
            self.update(self.session)

    def on_task(self) -> None:
        with self.session.lock:
            self.reset_fields(self.session)
            self.update(self.session)

    def on_objective(self) -> None:
        objective = self.objectives.get(self.objective.value, "none")
        if objective in DEFAULT_GAIN:
            set_value(self.gain, DEFAULT_GAIN[objective])
        self.refresh()

    def on_robot(self, s: LabSession) -> None:
        self.replay.stop()
        set_value(self.task, t(s, f"task.{redundant_task(s.robot)}"))   # its callback resets the fields and updates
        self.reset_fields(s)
        self.plots.clear()
        self.update(s)

    # --- the played motion ------------------------------------------------------------------

    def on_play(self) -> None:
        session = self.session
        with session.lock:
            try:
                request = self.request(session)
                self.motion = motion.play(session.robot, session.q.copy(), request, float(self.duration.value),
                                          FRAME_S)
            except ModelInputError as exc:
                self.status.show(reason_text(session, exc.reason), "error")
                return
            self.show_plots(session, self.motion, request)
            self.status.show(t(session, "redundancy.playing"))
        played = self.motion
        self.replay.start(lambda time_s: self.frame(played, time_s), float(played.t[-1]),
                          on_end=lambda: self.status.show(t(session, "redundancy.played")))

    def frame(self, played: motion.Motion, time_s: float) -> None:
        self.session.set_q(played.q[played.at(time_s)])

    def show_plots(self, s: LabSession, played: motion.Motion, request: motion.Request) -> None:
        label = next(k for k, v in self.methods.items() if v == request.method)
        names = [f"q̇{i}" for i in range(1, s.robot.dof + 1)]
        self.plots.clear()
        self.plots.add(t(s, "redundancy.plot_qdot", method=label), played.t, list(played.qdot.T), names,
                       unit="q̇ (rad/s, m/s)", height=220)
        self.plots.add(t(s, "redundancy.plot_speed", method=label), played.t, [played.speed], ["‖q̇‖"],
                       unit="‖q̇‖", height=180)


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Redundancy panel into ``tab``."""
    RedundancyPanel(session, tab)
