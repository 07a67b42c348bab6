"""The Exercise panel's wiring: a code opens an exercise of ``server.storage`` (its robot goes into the session,
at the question's q), its answer form is built for its kind, and "Check" sends the answer to the store, which
checks it against the hidden one (``server.models.exercises.check``) and records it under the student's name."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import viser

from server.models.core.errors import ModelInputError
from server.storage import Exercise, StorageError, UnknownExercise, default_exercise_store
from web.display import note_html, reason_text
from web.i18n import t
from web.panels.exercise.form import Field, add_inputs, answer, fields, graded_html, parse, verdict_html
from web.panels.exercise.statement import data_html
from web.session import RobotChangeError
from web.widgets import StatusLine

if TYPE_CHECKING:
    from web.session import LabSession

KEY = "exercise"


class ExercisePanel:
    """The Exercise panel of one session: the open exercise and its answer fields."""

    def __init__(self, session: LabSession, tab: viser.GuiTabHandle) -> None:
        self.session, self.gui = session, session.client.gui
        self.exercise: Exercise | None = None
        self.fields: list[Field] = []
        self.help: viser.GuiHtmlHandle | None = None
        gui = self.gui
        with tab:
            self.code = gui.add_text(t(session, "exercise.code"), initial_value="")
            self.open = gui.add_button(t(session, "exercise.open"))
            self.opened = StatusLine(gui, "exercise-status")
            self.statement = gui.add_html("")
            self.form = gui.add_folder(t(session, "exercise.answer"), visible=False)
            self.student = gui.add_text(t(session, "exercise.student"), initial_value="", visible=False)
            self.check = gui.add_button(t(session, "exercise.check"), visible=False)
            self.verdict = gui.add_html("")
            self.graded = gui.add_html("")
        self.open.on_click(lambda _: self.on_open())
        self.code.on_update(lambda _: self.on_open())
        self.check.on_click(lambda _: self.on_check())

    def on_open(self) -> None:
        """Open the exercise of the typed code: its robot at the question's q, its question and answer form."""
        session = self.session
        with session.lock:
            code = self.code.value.strip()
            if not code:
                return
            try:
                exercise = default_exercise_store().by_code(code)
            except UnknownExercise:
                self.opened.show(t(session, "exercise.unknown", code=code), "error")
                return
            except StorageError as exc:
                self.opened.show(str(exc), "error")
                return
            question = exercise.question
            q = question.get("q") if question.get("q") is not None else question.get("q0")
            try:
                session.set_robot(exercise.robot, q=None if q is None else np.asarray(q, dtype=float))
            except RobotChangeError as exc:
                self.opened.show(reason_text(session, str(exc.cause)), "error")
                return
            self.exercise = exercise
            self.opened.show(t(session, "exercise.opened", code=exercise.code, robot=exercise.robot.name,
                               kind=exercise.kind))
            self.statement.content = data_html(session, exercise)
            self.build_form(exercise)

    def build_form(self, exercise: Exercise) -> None:
        """The answer fields of this exercise's kind (the previous exercise's removed)."""
        for f in self.fields:
            for box in f.inputs:
                box.remove()
            for line in f.errors:
                line.remove()
        if self.help is not None:
            self.help.remove()
        self.fields = fields(exercise.robot, exercise)
        representation = exercise.question.get("representation", "rpy")
        with self.form:
            self.help = self.gui.add_html(note_html(t(self.session, f"exercise.help.{exercise.kind}")))
            for f in self.fields:
                add_inputs(self.session, f, representation)
        self.form.visible = self.student.visible = self.check.visible = True
        self.verdict.content = self.graded.content = ""

    def on_check(self) -> None:
        """Send the typed answer; show the verdict and the answer with its wrong entries highlighted."""
        session, exercise = self.session, self.exercise
        if exercise is None:
            return
        with session.lock:
            values = [parse(session, f) for f in self.fields]
            if any(v is None for v in values):
                self.verdict.content = note_html(t(session, "exercise.refused"), level="error",
                                                 testid="exercise-verdict")
                self.graded.content = ""
                return
            typed = [v for v in values if v is not None]
            try:
                check = default_exercise_store().answer(exercise.id, answer(exercise.kind, typed),
                                                        self.student.value)
            except ModelInputError as exc:
                self.verdict.content = note_html(reason_text(session, exc.reason), level="error",
                                                 testid="exercise-verdict")
                return
            except StorageError as exc:
                self.verdict.content = note_html(str(exc), level="error", testid="exercise-verdict")
                return
            self.verdict.content = verdict_html(session, check.correct, check.wrong, check.error, check.feedback)
            self.graded.content = "".join(graded_html(session, f, v, check.wrong) for f, v in zip(self.fields, typed))


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Exercise panel into ``tab``."""
    ExercisePanel(session, tab)
