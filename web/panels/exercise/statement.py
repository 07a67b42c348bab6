"""The question of an exercise in the session's language (the models' prompt in English, its French from
``web.i18n``), and its data in the GUI's units: q in degrees (m for a prismatic joint), the target T, K_v, K_a."""
from __future__ import annotations

import html
from typing import TYPE_CHECKING

import numpy as np

from web.display import decimal, joints_to_display, matrix_html
from web.i18n import t

if TYPE_CHECKING:
    from server.storage import Exercise
    from web.session import LabSession


def prompt(session: LabSession, exercise: Exercise) -> str:
    """The question as a sentence: the models' ``prompt`` in English, its translation in French."""
    if session.language != "fr":
        return exercise.prompt
    q = exercise.question

    def short(key: str) -> object:          # 4 decimals in the sentence; the table under it gives the data
        value = q.get(key)
        return value if value is None else decimal(str(np.round(np.asarray(value, dtype=float), 4).tolist()).replace(", ", " ; "), True)

    return t(session, f"exercise.prompt.{exercise.kind}", q=short("q"), T=short("T"),
             representation=q.get("representation", "rpy"), profile=q.get("profile", "trapezoid"),
             q0=short("q0"), qf=short("qf"), kv=short("kv"), ka=short("ka"))


def _joint_row(session: LabSession, exercise: Exercise, key: str, rate: str = "") -> str:
    """Joint values of the question (``q``, ``q0``, …) in ° (or m) per joint, a header per joint."""
    robot = exercise.robot
    sigma = np.array([j.sigma for j in robot.joints])
    values = joints_to_display(np.asarray(exercise.question[key], dtype=float), sigma)
    name = {"kv": "K_v", "ka": "K_a"}.get(key, key)
    headers = [f"{name}{i} ({'m' if s else '°'}{rate})" for i, s in enumerate(sigma, start=1)]
    return matrix_html(values, t(session, f"exercise.data.{key}"), digits=3, headers=headers,
                       testid=f"exercise-data-{key}", comma=session.language == "fr")


def data_html(session: LabSession, exercise: Exercise) -> str:
    """The data of the question in the GUI's units, under the sentence."""
    question, comma = exercise.question, session.language == "fr"
    blocks = [f"<div data-testid='exercise-prompt' style='font-weight:600;margin:4px 0'>"
              f"{html.escape(prompt(session, exercise))}</div>"]
    if exercise.title:
        blocks.insert(0, f"<div style='font-size:1.05em;font-weight:700'>{html.escape(exercise.title)}</div>")
    for key in ("q", "q0", "qf"):
        if question.get(key) is not None:
            blocks.append(_joint_row(session, exercise, key))
    for key in ("kv", "ka"):
        if question.get(key) is not None:
            blocks.append(_joint_row(session, exercise, key, "/s" if key == "kv" else "/s²"))
    if question.get("T") is not None:
        blocks.append(matrix_html(np.asarray(question["T"], dtype=float), t(session, "exercise.data.T"), digits=4,
                                  testid="exercise-data-T", comma=comma))
    blocks.append(f"<div style='font-size:0.8em'>{html.escape(t(session, 'exercise.tolerance', tolerance=decimal(f'{exercise.tolerance:g}', comma)))}</div>")
    return "".join(blocks)
