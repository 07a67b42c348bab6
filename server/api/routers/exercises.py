"""Exercises with self-check: an instructor poses a question on a robot (its answer computed by the models and
kept hidden), students answer it by id or by its short code and are told which entries are off; the instructor
reads the per-student results (JSON or CSV) with the key ``ROBOLAB_PRESENTER_KEY``."""
from __future__ import annotations

import hmac
import os
from typing import Annotated, Any, Literal

from fastapi import APIRouter, Header, HTTPException, Path, Query, Request
from fastapi.responses import Response
from pydantic import BaseModel, ConfigDict, Field

from server.api.deps import resolve_robot
from server.api.responses import NumpyJSONResponse, out
from server.api.routing import OrjsonRoute
from server.api.schemas import FiniteFloat, JointVector, Matrix4, Profile, Representation, RobotRef
from server.models.core.limits import MAX_JOINTS
from server.models.exercises import DEFAULT_TOLERANCE
from server.storage import (
    Exercise,
    ExerciseFull,
    ExerciseTooLarge,
    UnknownExercise,
    default_exercise_store,
)
from server.storage.exercises import (
    MAX_ANSWERS_PER_EXERCISE,
    MAX_ANSWERS_PER_STUDENT,
    MAX_EXERCISES_PER_HOUR,
    MAX_STUDENT_CHARS,
)
from server.storage.robots import QuotaExceeded

#: The environment variable holding the instructor's key.
KEY_VARIABLE = "ROBOLAB_PRESENTER_KEY"
QUOTA_RETRY_AFTER_S = 600

#: The path parameters of an exercise.
ExerciseId = Annotated[str, Path(description="the exercise's id, as POST /v1/exercises answered it")]
ExerciseCode = Annotated[str, Path(description="the exercise's short code, as students type it")]

router = APIRouter(prefix="/v1/exercises", tags=["exercises"], route_class=OrjsonRoute)

ExerciseKind = Literal["T_0n", "X", "mgi", "J", "det_J", "trajectory", "A", "g"]
Bound = Annotated[float, Field(gt=0, allow_inf_nan=False)]
Row = Annotated[list[FiniteFloat], Field(min_length=1, max_length=MAX_JOINTS)]
#: A student's answer: one number, a vector, a matrix, or an object ({"position", "orientation"} for X,
#: {"tf", "tau"} for a trajectory, {"q"} accepted for an MGI).
Answer = FiniteFloat | Row | Annotated[list[Row], Field(min_length=1, max_length=MAX_JOINTS)] | dict[
    Literal["position", "orientation", "tf", "tau", "q"], FiniteFloat | Row | Annotated[list[Row], Field(max_length=4)] | None]


class ExerciseIn(BaseModel):
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"robot": "puma560", "kind": "mgi", "q": [0.3, -0.6, 0.9, 0.2, 0.5, -0.4], "title": "MGI of the Puma"},
        {"robot": "planar_2r", "kind": "trajectory", "q0": [0, 0], "qf": [1, 2], "kv": [1, 1], "ka": [2, 2]}]})
    robot: RobotRef
    kind: ExerciseKind = Field(description="T_0n: T_{0,n}(q); X: the tool's X at q; mgi: a q reaching T; J: J(q) "
                                           "(6×n, [v; ω] in R_0); det_J: det of the square task Jacobian; trajectory: "
                                           "t_f and τ of q0 → qf; A: A(q); g: g(q)")
    q: JointVector | None = Field(None, description="the configuration the question is asked at (T_0n, X, J, det_J, "
                                                    "A, g); for mgi, a reference configuration whose tool pose is "
                                                    "the target (the q itself stays hidden)")
    T: Matrix4 | None = Field(None, description="mgi: the target world → tool frame (4×4), when no q is given")
    q0: JointVector | None = Field(None, description="trajectory: start configuration")
    qf: JointVector | None = Field(None, description="trajectory: end configuration")
    kv: list[Bound] | None = Field(None, max_length=MAX_JOINTS, description="trajectory: K_v per axis (default: the "
                                                                            "robot's)")
    ka: list[Bound] | None = Field(None, max_length=MAX_JOINTS, description="trajectory: K_a per axis")
    profile: Profile | None = Field(None, description="trajectory: the law (default trapezoid)")
    representation: Representation | None = Field(None, description="X: the representation of X_r (default rpy)")
    tolerance: Bound = Field(DEFAULT_TOLERANCE, le=1.0, description="an entry is right within tolerance·max(1, "
                                                                    "|expected|); for mgi, on each task coordinate "
                                                                    "of the pose reached (m or rad)")
    title: str = Field("", max_length=200, description="shown to students above the question")


class ExerciseCreated(BaseModel):
    id: str = Field(description="the exercise's id (for answers and results)")
    code: str = Field(description="the short code students type in the lab (or GET /v1/exercises/by-code/{code})")
    kind: str = Field(description="the kind of question posed")
    prompt: str = Field(description="the question in the course's notation")


class ExerciseOut(BaseModel):
    """The question as students see it: never the answer."""

    model_config = ConfigDict(json_schema_extra={"examples": [{
        "id": "ex-3f9a0c1b2d4e5f60", "code": "K7PQ2M", "kind": "det_J", "title": "", "tolerance": 0.01,
        "prompt": "Give det J(q) of the task Jacobian at q = [0.0, 1.5708].", "robot_id": "planar_2r",
        "robot": {"name": "Planar 2R", "joints": [{"sigma": 0, "a": 0.0, "alpha": 0.0, "r": 0.0, "theta": 0.0}]},
        "question": {"q": [0.0, 1.5708]}}]})
    id: str = Field(description="the exercise's id (for its answers and results)")
    code: str = Field(description="the short code students type to open it")
    kind: str = Field(description="the kind of question (T_0n, X, mgi, J, det_J, trajectory, A, g)")
    title: str = Field(description="the title shown above the question")
    prompt: str = Field(description="the question in the course's notation")
    tolerance: float = Field(description="an entry is right within tolerance·max(1, |expected|)")
    robot_id: str | None = Field(description="the preset or saved id it was posed on (null for an inline robot)")
    robot: dict[str, Any] = Field(description="the robot as posed (the inline description, usable as `robot`)")
    question: dict[str, Any] = Field(description="the question's data: q, T, q0, qf, kv, ka, profile, representation")


class AnswerIn(BaseModel):
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"answer": [[0, -1, 0, 0.4], [1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], "student": "Ada"},
        {"answer": {"tf": 2.5, "tau": 1.0}, "student": "Ada"}]})
    answer: Answer = Field(description="a number (det_J), a vector (q for mgi, g), a matrix (T_0n, J, A), or "
                                       '{"position": […], "orientation": […]} (X), {"tf": …, "tau": …} (trajectory)')
    student: str | None = Field(None, max_length=MAX_STUDENT_CHARS,
                                description=f"the student's name in the results (default anonymous); at most "
                                            f"{MAX_ANSWERS_PER_STUDENT} answers per named student, "
                                            f"{MAX_ANSWERS_PER_EXERCISE} per exercise")


class AnswerOut(BaseModel):
    model_config = ConfigDict(json_schema_extra={"examples": [
        {"correct": False, "error": 0.3, "wrong": ["T[1,4]"], "feedback": "1 of 16 entries are off: T[1,4]."}]})
    correct: bool = Field(description="true when every entry is within the exercise's tolerance")
    error: float = Field(description="the largest entry error (for mgi: the position error of the pose reached, m)")
    wrong: list[str] = Field(description="the entries that are off, named as the course writes them (1-based): "
                                         "T[1,4], q3, t_f, τ, X_p2, …; for mgi the pose coordinates missed (x, y, z, "
                                         "ω_x, …) and joints outside their limits")
    feedback: str = Field(description="the verdict as a sentence")


class StudentResultOut(BaseModel):
    student: str = Field(description="the student's name (anonymous when none was given)")
    attempts: int = Field(description="answers sent")
    correct: bool = Field(description="some answer was right")
    best_error: float = Field(description="the smallest error among them")
    first_correct: float | None = Field(description="when the first right answer came, Unix time s (null: none)")
    last: float = Field(description="when the last answer came, Unix time s")


class ResultsOut(BaseModel):
    model_config = ConfigDict(json_schema_extra={"examples": [{
        "id": "ex-3f9a0c1b2d4e5f60", "code": "K7PQ2M", "kind": "det_J", "answers": 3,
        "students": [{"student": "Ada", "attempts": 2, "correct": True, "best_error": 0.0,
                      "first_correct": 1765900000.0, "last": 1765900100.0}]}]})
    id: str = Field(description="the exercise's id")
    code: str = Field(description="the exercise's short code")
    kind: str = Field(description="the kind of question")
    answers: int = Field(description="answers received")
    students: list[StudentResultOut] = Field(description="one row per student")


def _client(request: Request) -> str:
    return request.client.host if request.client else "unknown"


def _exercise(get) -> Exercise:
    try:
        return get()
    except UnknownExercise as exc:
        raise HTTPException(status_code=404, detail=exc.reason) from exc


def _shown(ex: Exercise) -> NumpyJSONResponse:
    return NumpyJSONResponse(out(ExerciseOut, ex, prompt=ex.prompt, robot_id=ex.robot.id, robot=ex.robot.to_dict()))


@router.post("", response_model=ExerciseCreated, status_code=201,
             responses={429: {"description": f"this client posed {MAX_EXERCISES_PER_HOUR} exercises in the last hour"},
                        413: {"description": "the exercise is over the store's size bound"}})
def create(req: ExerciseIn, request: Request) -> NumpyJSONResponse:
    """Pose an exercise: the models compute its answer now (a question without one is a 422 that says why) and
    the store keeps it hidden, durably. Students open it with `code`."""
    robot = resolve_robot(req.robot)
    question = req.model_dump(include={"q", "T", "q0", "qf", "kv", "ka", "profile", "representation"},
                              exclude_none=True)
    try:
        ex = default_exercise_store().create(robot, req.kind, question, req.tolerance, req.title, _client(request))
    except QuotaExceeded as exc:
        raise HTTPException(status_code=429, detail=exc.reason,
                            headers={"Retry-After": str(QUOTA_RETRY_AFTER_S)}) from exc
    except ExerciseTooLarge as exc:
        raise HTTPException(status_code=413, detail=exc.reason) from exc
    return NumpyJSONResponse(out(ExerciseCreated, ex, prompt=ex.prompt), status_code=201)


@router.get("/by-code/{code}", response_model=ExerciseOut, responses={404: {"description": "no exercise has it"}})
def by_code(code: ExerciseCode) -> NumpyJSONResponse:
    """The question of the exercise with this code (case, spaces and dashes ignored), without its answer."""
    return _shown(_exercise(lambda: default_exercise_store().by_code(code[:40])))


@router.get("/{exercise_id}", response_model=ExerciseOut, responses={404: {"description": "no exercise has it"}})
def question(exercise_id: ExerciseId) -> NumpyJSONResponse:
    """The question of the exercise with this id, without its answer."""
    return _shown(_exercise(lambda: default_exercise_store().load(exercise_id[:40])))


@router.post("/{exercise_id}/answers", response_model=AnswerOut,
             responses={404: {"description": "no exercise has this id"},
                        429: {"description": "the exercise, or this student, has used up its answers"}})
def answer(exercise_id: ExerciseId, req: AnswerIn) -> NumpyJSONResponse:
    """Check an answer against the hidden one and record it: which entries are off (an MGI answer is right when
    its forward model reaches the target, whichever solution it is). An answer of the wrong shape is a 422."""
    store = default_exercise_store()
    try:
        verdict = store.answer(exercise_id[:40], req.answer, req.student)
    except UnknownExercise as exc:
        raise HTTPException(status_code=404, detail=exc.reason) from exc
    except ExerciseFull as exc:
        raise HTTPException(status_code=429, detail=exc.reason) from exc
    except ExerciseTooLarge as exc:
        raise HTTPException(status_code=413, detail=exc.reason) from exc
    return NumpyJSONResponse(out(AnswerOut, verdict))


def _require_instructor(key: str | None) -> None:
    expected = os.environ.get(KEY_VARIABLE)
    if not expected:
        raise HTTPException(status_code=403, detail=f"results are for the instructor only, and no instructor key is "
                                                    f"set: start the server with the environment variable "
                                                    f"{KEY_VARIABLE}=<a secret> and send it as the X-Instructor-Key "
                                                    "header")
    if key is None or not hmac.compare_digest(key.encode(), expected.encode()):
        raise HTTPException(status_code=403, detail=f"results are for the instructor only: send the key "
                                                    f"{KEY_VARIABLE} as the X-Instructor-Key header")


@router.get("/{exercise_id}/results", response_model=ResultsOut,
            responses={200: {"content": {"application/json": {}, "text/csv": {"schema": {"type": "string"}}}},
                       403: {"description": f"no X-Instructor-Key, a wrong one, or {KEY_VARIABLE} unset"},
                       404: {"description": "no exercise has this id"}})
def results(exercise_id: ExerciseId, request: Request,
            x_instructor_key: str | None = Header(None, max_length=200, description=f"the value of {KEY_VARIABLE}"),
            format: Literal["json", "csv"] | None = Query(None, description="csv: the same table as text/csv "
                                                                            "(also with Accept: text/csv)")
            ) -> Response:
    """Per-student results (attempts, right or not, best error, times), for the instructor only; as CSV with
    `?format=csv` or `Accept: text/csv`."""
    _require_instructor(x_instructor_key)
    store = default_exercise_store()
    ex = _exercise(lambda: store.load(exercise_id[:40]))
    wants_csv = format == "csv" or (format is None and "text/csv" in request.headers.get("accept", ""))
    if wants_csv:
        return Response(store.results_csv(ex.id), media_type="text/csv",
                        headers={"Content-Disposition": f'attachment; filename="{ex.code}-results.csv"'})
    rows = store.results(ex.id)
    return NumpyJSONResponse(out(ResultsOut, ex, answers=sum(r.attempts for r in rows),
                                 students=[out(StudentResultOut, r) for r in rows]))
