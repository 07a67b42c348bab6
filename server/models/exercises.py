"""Exercises with self-check: a question on a robot, its answer computed by the models (and kept hidden by the
caller), and the check of a student's answer entry by entry.

Kinds (the course's questions):

* ``T_0n``       MGD (ch. 3): T_{0,n}(q), 4×4 (R_0 → R_n, no base, no tool);
* ``X``          MGD: the operational coordinates X = (X_p, X_r) of the tool at q, X_r in ``representation``;
* ``mgi``        MGI (ch. 4): a q reaching the tool pose T (world → tool). Any q is right whose forward model
                 reaches T on the rows of the robot's task (the other elbow too), within the joint limits;
* ``J``          the geometric Jacobian J(q) (6 × n, [v; ω], world axes) (ch. 5);
* ``det_J``      det of the square task Jacobian (the robot's default task rows) at q;
* ``trajectory`` t_f and τ of the synchronised minimum-time motion q_0 → q_f under K_v, K_a (ch. 8);
* ``A``, ``g``   the inertia matrix A(q) and the gravity torques g(q) (ch. 9).

An entry is right when |given − expected| ≤ tolerance·max(1, |expected|) (an absolute tolerance for entries
up to 1, relative beyond). Entries are named as the course writes them, 1-based: ``T[1,4]``, ``q3``, ``t_f``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from server.models.arm.differential import geometric_jacobian, task_rows
from server.models.arm.dynamics import gravity_torque, inertia_matrix
from server.models.arm.geometric import check_configuration, forward, operational_coordinates, tool_transform
from server.models.arm.inverse_geometric import solve_ik, target_from_matrix
from server.models.arm.trajectory_joint import robot_joint_trajectory
from server.models.core.errors import ModelInputError
from server.models.engine import pose_error
from server.models.robot import Robot

KINDS = ("T_0n", "X", "mgi", "J", "det_J", "trajectory", "A", "g")
#: Default tolerance of an entry (see the module docstring).
DEFAULT_TOLERANCE = 1e-2


@dataclass(frozen=True)
class Check:
    """The verdict on one answer: ``correct``, the largest ``error`` (in the answer's units; for an MGI answer
    the position error of the pose reached, m), the names of the ``wrong`` entries and a ``feedback`` sentence."""

    correct: bool
    error: float
    wrong: list[str]
    feedback: str


def prompt(kind: str, question: dict[str, Any]) -> str:
    """The question as a sentence in the course's notation."""
    q = question.get("q")
    return {
        "T_0n": f"Give T_{{0,n}}(q) (4×4) at q = {q}.",
        "X": f"Give X = (X_p, X_r) of the tool at q = {q}, X_r as {question.get('representation', 'rpy')}.",
        "mgi": f"Give a configuration q whose tool frame is T = {question.get('T')}.",
        "J": f"Give the geometric Jacobian J(q) (6×n, [v; ω] in R_0) at q = {q}.",
        "det_J": f"Give det J(q) of the task Jacobian at q = {q}.",
        "trajectory": (f"Give t_f and τ of the synchronised {question.get('profile', 'trapezoid')} motion "
                       f"q_0 = {question.get('q0')} → q_f = {question.get('qf')} under K_v = {question.get('kv')}, "
                       f"K_a = {question.get('ka')}."),
        "A": f"Give the inertia matrix A(q) at q = {q}.",
        "g": f"Give the gravity torques g(q) at q = {q}.",
    }[kind]


def _q(robot: Robot, question: dict[str, Any]) -> np.ndarray:
    if question.get("q") is None:
        raise ModelInputError("q", "this question is asked at a configuration q: give it")
    return check_configuration(robot, question["q"], "q")


def solve(robot: Robot, kind: str, question: dict[str, Any]) -> tuple[dict[str, Any], Any]:
    """(the question as shown to students, the expected answer) for ``kind``; the question completed by what
    the models derive (the MGI target T from a reference q, which is then hidden). Raises ModelInputError."""
    if kind not in KINDS:
        raise ModelInputError("kind", f"unknown kind {kind!r}; choose one of {', '.join(KINDS)}")
    shown = {k: v for k, v in question.items() if v is not None}
    if kind == "T_0n":
        return shown, forward(robot, _q(robot, question)).T_0n.tolist()
    if kind == "X":
        position, orientation = operational_coordinates(tool_transform(robot, _q(robot, question)),
                                                        question.get("representation") or "rpy")
        shown["representation"] = orientation.representation
        return shown, {"position": position.tolist(), "orientation": np.asarray(orientation.value).tolist()}
    if kind == "mgi":
        if question.get("q") is not None:                  # a reference configuration: its pose is the target
            T = tool_transform(robot, _q(robot, question))
            shown.pop("q")
            shown["T"] = T.tolist()
            return shown, {"q": list(map(float, question["q"])), "T": T.tolist()}
        if question.get("T") is None:
            raise ModelInputError("T", "an MGI question needs the target T (4×4) or a reference q")
        target = target_from_matrix(question["T"], "T")
        result = solve_ik(robot, target)
        if not result.converged:
            raise ModelInputError("T", f"{robot.name} cannot reach this T ({result.reason}): no answer exists")
        return shown, {"q": result.q.tolist(), "T": target.T.tolist()}
    if kind == "J":
        return shown, geometric_jacobian(robot, _q(robot, question)).tolist()
    if kind == "det_J":
        rows = list(task_rows(None, robot))
        if len(rows) != robot.dof:
            raise ModelInputError("kind", f"the task Jacobian of {robot.name} is {len(rows)}×{robot.dof}: det J "
                                          "needs a square one")
        return shown, float(np.linalg.det(geometric_jacobian(robot, _q(robot, question))[rows]))
    if kind == "trajectory":
        for name in ("q0", "qf"):
            if question.get(name) is None:
                raise ModelInputError(name, "a trajectory question needs q0 and qf")
        motion = robot_joint_trajectory(robot, question["q0"], question["qf"], question.get("kv"),
                                        question.get("ka"), question.get("profile") or "trapezoid")
        shown.setdefault("kv", robot.qd_max.tolist())
        shown.setdefault("ka", robot.qdd_max.tolist())
        return shown, {"tf": motion.tf, "tau": motion.tau}
    if kind == "A":
        return shown, inertia_matrix(robot, _q(robot, question)).tolist()
    return shown, gravity_torque(robot, _q(robot, question)).tolist()


def _entries(expected: Any, given: Any, name: str, field: str) -> list[tuple[str, float, float]]:
    """(name, expected, given) per entry, 1-based indices; ModelInputError when the shapes differ."""
    exp = np.asarray(expected, dtype=float)
    try:
        got = np.asarray(given, dtype=float)
    except (TypeError, ValueError):
        raise ModelInputError(field, f"expected numbers shaped {list(exp.shape) or 'as one number'}") from None
    if got.shape != exp.shape:
        raise ModelInputError(field, f"expected {'one number' if exp.ndim == 0 else 'shape ' + str(list(exp.shape))}"
                                     f", got {'one number' if got.ndim == 0 else 'shape ' + str(list(got.shape))}")
    if not np.all(np.isfinite(got)):
        raise ModelInputError(field, "the answer must hold finite numbers")
    if exp.ndim == 0:
        return [(name, float(exp), float(got))]
    out = []
    for index in np.ndindex(exp.shape):
        label = f"{name}[{','.join(str(i + 1) for i in index)}]" if exp.ndim > 1 else f"{name}{index[0] + 1}"
        out.append((label, float(exp[index]), float(got[index])))
    return out


def _verdict(entries: list[tuple[str, float, float]], tolerance: float) -> Check:
    errors = [abs(g - e) for _, e, g in entries]
    wrong = [n for (n, e, _), err in zip(entries, errors) if err > tolerance * max(1.0, abs(e))]
    error = max(errors, default=0.0)
    if not wrong:
        return Check(True, error, [], f"Right: every entry within {tolerance:g} (largest error {error:.3g}).")
    shown = ", ".join(wrong[:12]) + (f" and {len(wrong) - 12} more" if len(wrong) > 12 else "")
    return Check(False, error, wrong, f"{len(wrong)} of {len(entries)} entries are off: {shown}.")



def check(robot: Robot, kind: str, question: dict[str, Any], expected: Any, answer: Any,
          tolerance: float = DEFAULT_TOLERANCE) -> Check:
    """Check ``answer`` against the ``expected`` answer of :func:`solve` (an MGI answer by the forward model).

    Examples:
        The planar 2R (l_1 = 0.4 m, l_2 = 0.3 m) asked for the tool pose at (0.5, 0): the elbow-down
        q = (−0.6435, π/2) (q_1 = −atan2(l_2, l_1)) is stored; the other elbow (0.6435, −π/2) reaches it too and is right, a
        guessed (0, 1.5) is not, with the coordinates it misses named:

        >>> from server.models.presets import load_preset
        >>> robot = load_preset("planar_2r")
        >>> question, expected = solve(robot, "mgi", {"q": [-0.6435, 1.5708]})
        >>> check(robot, "mgi", question, expected, [0.6435, -1.5708]).correct
        True
        >>> verdict = check(robot, "mgi", question, expected, [0.0, 1.5])
        >>> verdict.correct, verdict.wrong
        (False, ['x', 'y'])

        T_{0,n} of the 2R at q = (0, π/2) has O_2 at (0.4, 0, 0): an answer with the wrong T[1,4] is named so:

        >>> question, expected = solve(robot, "T_0n", {"q": [0.0, 1.5707963]})
        >>> check(robot, "T_0n", question, expected, [[0, -1, 0, 0.7], [1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]).wrong
        ['T[1,4]']
    """
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise ModelInputError("tolerance", "the tolerance is a finite number > 0")
    if kind == "mgi":
        return _check_mgi(robot, expected, answer, tolerance)
    if kind == "X":
        if not isinstance(answer, dict) or set(answer) != {"position", "orientation"}:
            raise ModelInputError("answer", 'an X answer is {"position": [x, y, z], "orientation": [...]}')
        entries = (_entries(expected["position"], answer["position"], "X_p", "answer.position")
                   + _entries(expected["orientation"], answer["orientation"], "X_r", "answer.orientation"))
        return _verdict(entries, tolerance)
    if kind == "trajectory":
        if not isinstance(answer, dict) or "tf" not in answer:
            raise ModelInputError("answer", 'a trajectory answer is {"tf": …, "tau": …} (s)')
        entries = _entries(expected["tf"], answer["tf"], "t_f", "answer.tf")
        if expected.get("tau") is not None:
            if answer.get("tau") is None:
                raise ModelInputError("answer.tau", "give τ too (s)")
            entries += _entries(expected["tau"], answer["tau"], "τ", "answer.tau")
        return _verdict(entries, tolerance)
    name = {"T_0n": "T", "J": "J", "det_J": "det J", "A": "A", "g": "g"}[kind]
    return _verdict(_entries(expected, answer, name, "answer"), tolerance)


def _check_mgi(robot: Robot, expected: dict[str, Any], answer: Any, tolerance: float) -> Check:
    """Right when the forward model of the answer reaches T on the task's rows, within the joint limits."""
    if isinstance(answer, dict):
        answer = answer.get("q")
    try:
        q = check_configuration(robot, answer, "answer")
    except ModelInputError as exc:
        raise ModelInputError("answer", exc.reason) from None
    rows = task_rows(None, robot)
    e = pose_error(tool_transform(robot, q), np.asarray(expected["T"], dtype=float))
    names = ["x", "y", "z", "ω_x", "ω_y", "ω_z"]
    wrong = [names[r] for r in rows if abs(e[r]) > tolerance]
    position_error = float(np.linalg.norm(e[[r for r in rows if r < 3]]))
    rotation_error = float(np.linalg.norm(e[[r for r in rows if r >= 3]])) if any(r >= 3 for r in rows) else 0.0
    outside = [f"q{j + 1}" for j in range(robot.dof)
               if not robot.q_lower[j] - 1e-9 <= q[j] <= robot.q_upper[j] + 1e-9]
    if outside:
        wrong += [f"{n} (outside its limits)" for n in outside]
    reach = f"position error {position_error:.3g} m" + (f", rotation error {rotation_error:.3g} rad"
                                                       if any(r >= 3 for r in rows) else "")
    if not wrong:
        return Check(True, position_error, [], f"Right: this q reaches T by the forward model ({reach}).")
    misses = [w for w in wrong if "limits" not in w]
    parts = [f"the forward model of this q misses T on {', '.join(misses)} ({reach})"] if misses else []
    if outside:
        parts.append(f"{', '.join(outside)} {'is' if len(outside) == 1 else 'are'} outside the joint limits")
    return Check(False, max(position_error, rotation_error), wrong, "Not yet: " + "; ".join(parts) + ".")
