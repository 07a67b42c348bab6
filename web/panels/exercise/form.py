"""The answer form of each kind of exercise: one text field per scalar, vector or matrix row, typed in the GUI's
units (degrees for joint angles and for orientation angles, the label says so), converted to SI for the check."""
from __future__ import annotations

import html
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import viser

from server.models.core import spatial
from server.models.core.errors import ModelInputError
from web.display import decimal, note_html, number, reason_text
from web.i18n import t
from web.inputs import numbers

if TYPE_CHECKING:
    from server.models.robot import Robot
    from server.storage import Exercise
    from web.session import LabSession

#: Indices of the values typed in degrees, per orientation representation (the others are unitless).
ANGLE_VALUES = {"bryant": (0, 1, 2), "euler_zxz": (0, 1, 2), "rpy": (0, 1, 2), "axis_angle": (3,)}
_WRONG = "background:#ffc9c9;color:#c92a2a;font-weight:600"
_CELL = "padding:0 0.45em;text-align:right;white-space:nowrap;border:1px solid #dee2e6"


@dataclass
class Field:
    """One quantity of the answer: ``name`` as the models name its entries (``T`` → ``T[1,4]``, ``q`` → ``q3``),
    its ``shape``, the label key, and which entries are typed in degrees (converted to rad)."""

    name: str
    shape: tuple[int, ...]
    label: str
    degrees: np.ndarray
    inputs: list[viser.GuiTextHandle] = field(default_factory=list)
    errors: list[viser.GuiHtmlHandle] = field(default_factory=list)

    def entry(self, index: tuple[int, ...]) -> str:
        """The model's name of one entry (1-based), as in ``server.models.exercises``' feedback."""
        if not self.shape:
            return self.name
        if len(self.shape) == 1:
            return f"{self.name}{index[0] + 1}"
        return f"{self.name}[{','.join(str(i + 1) for i in index)}]"


def fields(robot: Robot, exercise: Exercise) -> list[Field]:
    """The fields of the answer to ``exercise`` (on ``robot``)."""
    n, kind = robot.dof, exercise.kind
    none = np.zeros(0, dtype=bool)
    if kind == "T_0n":
        return [Field("T", (4, 4), "exercise.field.T", np.zeros((4, 4), bool))]
    if kind == "J":
        return [Field("J", (6, n), "exercise.field.J", np.zeros((6, n), bool))]
    if kind == "A":
        return [Field("A", (n, n), "exercise.field.A", np.zeros((n, n), bool))]
    if kind == "det_J":
        return [Field("det J", (), "exercise.field.det_J", none)]
    if kind == "g":
        return [Field("g", (n,), "exercise.field.g", np.zeros(n, bool))]
    if kind == "mgi":
        return [Field("q", (n,), "exercise.field.q", np.array([j.sigma == 0 for j in robot.joints]))]
    if kind == "trajectory":
        return [Field("t_f", (), "exercise.field.tf", none), Field("τ", (), "exercise.field.tau", none)]
    representation = exercise.question.get("representation", "rpy")
    count = spatial.REPRESENTATIONS[representation]
    shape = (3, 3) if representation == "matrix" else (count,)
    angles = np.zeros(count, bool)
    angles[list(ANGLE_VALUES.get(representation, ()))] = True
    return [Field("X_p", (3,), "exercise.field.X_p", np.zeros(3, bool)),
            Field("X_r", shape, "exercise.field.X_r", angles.reshape(shape))]


def add_inputs(session: LabSession, f: Field, representation: str = "") -> None:
    """The text fields of ``f`` (one per matrix row), each followed by the line where its refusal is shown."""
    gui = session.client.gui
    label = t(session, f.label, representation=representation)
    rows = f.shape[0] if len(f.shape) == 2 else 1
    for r in range(rows):
        text = label if rows == 1 else t(session, "exercise.row", name=label, i=r + 1)
        f.inputs.append(gui.add_text(text, initial_value=""))
        f.errors.append(gui.add_html(""))


def parse(session: LabSession, f: Field) -> np.ndarray | None:
    """The typed values of ``f`` in SI units, or None after showing each refusal next to its field."""
    rows: list[np.ndarray] = []
    count = f.shape[-1] if f.shape else 1
    for k, (box, error) in enumerate(zip(f.inputs, f.errors)):
        text = box.value.replace(",", ".") if count == 1 else box.value
        try:
            rows.append(numbers(text, count, f.name))
            error.content = ""
        except ModelInputError as exc:
            error.content = note_html(reason_text(session, exc.reason), level="error",
                                      testid=f"exercise-input-{f.name}-{k + 1}")
    if len(rows) != len(f.inputs):
        return None
    values = np.concatenate(rows).reshape(f.shape) if f.shape else np.array(rows[0][0])
    return np.where(f.degrees, np.radians(values), values) if f.degrees.any() else values


def answer(kind: str, values: list[np.ndarray]) -> Any:
    """The answer as ``ExerciseStore.answer`` takes it (the JSON of the REST API)."""
    if kind == "X":
        return {"position": values[0].tolist(), "orientation": values[1].tolist()}
    if kind == "trajectory":
        return {"tf": float(values[0]), "tau": float(values[1])}
    return values[0].tolist()


def typed_values(f: Field, values: np.ndarray) -> np.ndarray:
    """The values of ``f`` back in the units they were typed in (degrees where the label says so)."""
    return np.where(f.degrees, np.degrees(values), values) if f.degrees.any() else values


def graded_html(session: LabSession, f: Field, values: np.ndarray, wrong: list[str]) -> str:
    """The answer to ``f`` as typed, each entry the models named wrong highlighted (``data-wrong``)."""
    comma = session.language == "fr"
    named = {w.split(" ")[0] for w in wrong}      # "q3 (outside its limits)" names q3
    grid = np.atleast_2d(typed_values(f, values))
    body = []
    for i, row in enumerate(grid):
        cells = []
        for j, x in enumerate(row):
            index = () if not f.shape else ((j,) if len(f.shape) == 1 else (i, j))
            name = f.entry(index)
            bad = name in named
            cells.append(f"<td data-entry='{html.escape(name)}' data-wrong='{str(bad).lower()}' "
                         f"style='{_CELL};{_WRONG if bad else ''}'>{number(x, 4, comma)}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return (f"<div data-testid='exercise-graded-{html.escape(f.name)}' style='font-family:ui-monospace,monospace;"
            f"font-size:0.82em;overflow-x:auto;margin:2px 0'><div style='font-weight:600'>"
            f"{html.escape(f.name)}</div><table style='border-collapse:collapse'>{''.join(body)}</table></div>")


def verdict_html(session: LabSession, correct: bool, wrong: list[str], error: float, feedback: str) -> str:
    """The verdict: right, or which entries are off; the model's own sentence under it."""
    if correct:
        text, level = t(session, "exercise.correct", error=decimal(f"{error:.3g}", session.language == "fr")), "info"
    else:
        text, level = t(session, "exercise.wrong", wrong=", ".join(wrong)), "error"
    color = "#2b8a3e" if correct else "#c92a2a"
    return (f"<div data-testid='exercise-verdict' data-correct='{str(correct).lower()}' "
            f"style='color:{color};font-weight:600;margin:4px 0'>{html.escape(text)}</div>"
            + note_html(reason_text(session, feedback), level=level, testid="exercise-feedback"))
