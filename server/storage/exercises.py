"""Exercises and their answers: durable, in the same database as saved robots (:mod:`.database`).

An instructor poses a question on a robot; the store keeps the robot's description (so that the exercise
outlives a changed preset or a deleted saved robot), the question, and the answer the models computed
(:mod:`server.models.exercises`), which is never shown. Each exercise gets an unguessable id and a short code
that students type; each answer a student sends is checked, recorded and told what is right and what is not.
Bounded: exercises per client per hour, answers per exercise, and the size of every stored text.
"""
from __future__ import annotations

import csv
import io
import json
import secrets
import time
from dataclasses import dataclass
from typing import Any

from server.models import exercises as model
from server.models.core.errors import ModelInputError
from server.models.robot import Robot, robot_from_dict
from server.storage.database import Database
from server.storage.robots import QuotaExceeded, StorageError

#: Exercises one client may pose in an hour.
MAX_EXERCISES_PER_HOUR = 100
#: Answers kept per exercise (a class of a few hundred students, several tries each).
MAX_ANSWERS_PER_EXERCISE = 5_000
#: Answers one student may send to one exercise.
MAX_ANSWERS_PER_STUDENT = 50
#: Largest JSON of one exercise (robot, question, answer) and of one answer, bytes.
MAX_EXERCISE_BYTES = 128_000
MAX_ANSWER_BYTES = 16_000
#: Longest student name kept, characters.
MAX_STUDENT_CHARS = 100
#: The alphabet of the codes students type: no 0/O, 1/I/L to misread.
CODE_ALPHABET = "ABCDEFGHJKMNPQRSTUVWXYZ23456789"
CODE_LENGTH = 6
ID_PREFIX = "ex-"

_SCHEMA = (
    "CREATE TABLE IF NOT EXISTS exercises (id TEXT PRIMARY KEY, code TEXT NOT NULL UNIQUE, client TEXT NOT NULL, "
    "created DOUBLE PRECISION NOT NULL, body TEXT NOT NULL, expected TEXT NOT NULL)",
    "CREATE INDEX IF NOT EXISTS exercises_by_client ON exercises (client, created)",
    "CREATE TABLE IF NOT EXISTS exercise_answers (exercise_id TEXT NOT NULL, student TEXT NOT NULL, "
    "created DOUBLE PRECISION NOT NULL, answer TEXT NOT NULL, correct INTEGER NOT NULL, "
    "error DOUBLE PRECISION NOT NULL, feedback TEXT NOT NULL)",
    "CREATE INDEX IF NOT EXISTS exercise_answers_by_exercise ON exercise_answers (exercise_id, student)",
)


class UnknownExercise(StorageError):
    """No exercise has this id or code."""


class ExerciseFull(StorageError):
    """The exercise, or this student, has used up its answers."""


class ExerciseTooLarge(StorageError):
    """The question or the answer is over its size bound."""


@dataclass(frozen=True)
class Exercise:
    """A posed exercise: ``question`` as shown to students (the hidden answer is not part of it)."""

    id: str
    code: str
    kind: str
    robot: Robot
    question: dict[str, Any]
    tolerance: float
    title: str
    created: float

    @property
    def prompt(self) -> str:
        return model.prompt(self.kind, self.question)


@dataclass(frozen=True)
class StudentResult:
    """One student's record on one exercise."""

    student: str
    attempts: int
    correct: bool
    best_error: float
    first_correct: float | None
    last: float


def _code() -> str:
    return "".join(secrets.choice(CODE_ALPHABET) for _ in range(CODE_LENGTH))


def normalise_code(code: str) -> str:
    """A typed code as stored: upper case, spaces and dashes dropped."""
    return code.strip().upper().replace(" ", "").replace("-", "")


class ExerciseStore:
    """Exercises and answers in a :class:`~server.storage.database.Database`."""

    def __init__(self, db: Database) -> None:
        self.db = db
        for statement in _SCHEMA:
            db.execute(statement)

    def create(self, robot: Robot, kind: str, question: dict[str, Any], tolerance: float = model.DEFAULT_TOLERANCE,
               title: str = "", client: str = "local") -> Exercise:
        """Pose an exercise: its answer is computed now (ModelInputError for a question without one) and kept.

        Examples:
            >>> from server.models.presets import load_preset
            >>> from server.storage.database import SQLiteDatabase
            >>> import tempfile, pathlib
            >>> store = ExerciseStore(SQLiteDatabase(pathlib.Path(tempfile.mkdtemp()) / "db.sqlite3"))
            >>> ex = store.create(load_preset("planar_2r"), "det_J", {"q": [0.0, 1.5707963267948966]})
            >>> len(ex.code), store.by_code(ex.code.lower()).id == ex.id
            (6, True)
            >>> store.answer(ex.id, 0.12, "ada").correct      # det J = l_1·l_2·sin q_2 = 0.4 × 0.3
            True
        """
        shown, expected = model.solve(robot, kind, question)
        if not (0 < tolerance < float("inf")):
            raise ModelInputError("tolerance", "the tolerance is a finite number > 0")
        body = json.dumps({"kind": kind, "robot": robot.to_dict(), "robot_id": robot.id, "question": shown,
                           "tolerance": tolerance, "title": title[:200]}, separators=(",", ":"))
        hidden = json.dumps(expected, separators=(",", ":"))
        if len(body.encode()) + len(hidden.encode()) > MAX_EXERCISE_BYTES:
            raise ExerciseTooLarge(f"an exercise takes at most {MAX_EXERCISE_BYTES} bytes of JSON")
        now = time.time()
        (recent,), = self.db.execute("SELECT COUNT(*) FROM exercises WHERE client = ? AND created > ?",
                                     (client[:100], now - 3600.0))
        if recent >= MAX_EXERCISES_PER_HOUR:
            raise QuotaExceeded(f"at most {MAX_EXERCISES_PER_HOUR} exercises may be posed per hour from one client")
        for _ in range(20):
            exercise_id, code = ID_PREFIX + secrets.token_hex(8), _code()
            if not self.db.execute("SELECT 1 FROM exercises WHERE code = ?", (code,)):
                break
        self.db.execute("INSERT INTO exercises (id, code, client, created, body, expected) VALUES (?, ?, ?, ?, ?, ?)",
                        (exercise_id, code, client[:100], now, body, hidden))
        return self.load(exercise_id)

    def _row(self, column: str, value: str) -> tuple[Any, ...]:
        rows = self.db.execute(f"SELECT id, code, created, body, expected FROM exercises WHERE {column} = ?", (value,))
        if not rows:
            raise UnknownExercise(f"no exercise with {'code' if column == 'code' else 'id'} {value[:40]!r}")
        return rows[0]

    @staticmethod
    def _exercise(row: tuple[Any, ...]) -> Exercise:
        exercise_id, code, created, body, _ = row
        d = json.loads(body)
        robot = robot_from_dict(d["robot"], id=d.get("robot_id"), source="exercise")
        return Exercise(exercise_id, code, d["kind"], robot, d["question"], float(d["tolerance"]), d["title"],
                        float(created))

    def load(self, exercise_id: str) -> Exercise:
        """The exercise with this id (its question only); raises UnknownExercise."""
        return self._exercise(self._row("id", exercise_id))

    def by_code(self, code: str) -> Exercise:
        """The exercise with this code, as a student types it (case, spaces and dashes ignored)."""
        return self._exercise(self._row("code", normalise_code(code)))

    def answer(self, exercise_id: str, answer: Any, student: str | None = None) -> model.Check:
        """Check ``answer`` against the hidden one, record it for ``student`` and return the verdict; raises
        UnknownExercise, ExerciseFull, ExerciseTooLarge, or ModelInputError for an answer of the wrong shape."""
        row = self._row("id", exercise_id)
        exercise = self._exercise(row)
        text = json.dumps(answer, separators=(",", ":"))
        if len(text.encode()) > MAX_ANSWER_BYTES:
            raise ExerciseTooLarge(f"an answer takes at most {MAX_ANSWER_BYTES} bytes of JSON")
        name = (student or "").strip()[:MAX_STUDENT_CHARS] or "anonymous"
        (total,), = self.db.execute("SELECT COUNT(*) FROM exercise_answers WHERE exercise_id = ?", (exercise_id,))
        if total >= MAX_ANSWERS_PER_EXERCISE:
            raise ExerciseFull(f"this exercise has received its {MAX_ANSWERS_PER_EXERCISE} answers")
        (mine,), = self.db.execute("SELECT COUNT(*) FROM exercise_answers WHERE exercise_id = ? AND student = ?",
                                   (exercise_id, name))
        if mine >= MAX_ANSWERS_PER_STUDENT and name != "anonymous":
            raise ExerciseFull(f"{name} has sent {MAX_ANSWERS_PER_STUDENT} answers to this exercise already")
        verdict = model.check(exercise.robot, exercise.kind, exercise.question, json.loads(row[4]), answer,
                              exercise.tolerance)
        self.db.execute("INSERT INTO exercise_answers (exercise_id, student, created, answer, correct, error, "
                        "feedback) VALUES (?, ?, ?, ?, ?, ?, ?)",
                        (exercise_id, name, time.time(), text, int(verdict.correct), verdict.error,
                         verdict.feedback))
        return verdict

    def results(self, exercise_id: str) -> list[StudentResult]:
        """Per student (in name order): attempts, ever right, best error, first right and last answer times."""
        self._row("id", exercise_id)
        rows = self.db.execute(
            "SELECT student, COUNT(*), MAX(correct), MIN(error), MIN(CASE WHEN correct = 1 THEN created END), "
            "MAX(created) FROM exercise_answers WHERE exercise_id = ? GROUP BY student ORDER BY student",
            (exercise_id,))
        return [StudentResult(s, int(n), bool(c), float(e), None if f is None else float(f), float(last))
                for s, n, c, e, f, last in rows]

    def results_csv(self, exercise_id: str) -> str:
        """:meth:`results` as CSV (a header row; times as ISO 8601 UTC)."""
        buffer = io.StringIO()
        writer = csv.writer(buffer)
        writer.writerow(["student", "attempts", "correct", "best_error", "first_correct", "last_answer"])

        def iso(t: float | None) -> str:
            return "" if t is None else time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(t))

        for r in self.results(exercise_id):
            writer.writerow([r.student, r.attempts, "yes" if r.correct else "no", f"{r.best_error:.6g}",
                             iso(r.first_correct), iso(r.last)])
        return buffer.getvalue()


_DEFAULT: ExerciseStore | None = None


def default_exercise_store() -> ExerciseStore:
    """The process's exercise store, on the same database as the saved robots (``default_store().db``)."""
    global _DEFAULT
    from server.storage.robots import default_store

    store = default_store()
    if _DEFAULT is None or _DEFAULT.db is not store.db:
        _DEFAULT = ExerciseStore(store.db)
    return _DEFAULT
