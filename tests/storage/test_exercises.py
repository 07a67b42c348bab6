"""Exercises in the store: durable across restarts, checked by the models, bounded, on SQLite and on a real
PostgreSQL server (the ``database`` fixture of conftest.py)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from server.models.arm.geometric import forward, tool_transform
from server.models.core.errors import ModelInputError
from server.models.presets import load_preset
from server.models.robot import robot_from_dict
from server.storage import ExerciseFull, ExerciseStore, UnknownExercise, exercises
from server.storage.robots import QuotaExceeded

PUMA_Q = [0.3, -0.6, 0.9, 0.2, 0.5, -0.4]


def test_an_exercise_and_its_answers_survive_a_new_store_on_the_same_file(database):
    first = ExerciseStore(database())
    ex = first.create(load_preset("planar_2r"), "T_0n", {"q": [0.0, math.pi / 2]}, title="MGD")
    first.answer(ex.id, forward(load_preset("planar_2r"), [0.0, math.pi / 2]).T_0n.tolist(), "Ada")
    again = ExerciseStore(database())                          # as after a restart
    loaded = again.by_code(ex.code)
    assert loaded.id == ex.id and loaded.kind == "T_0n" and loaded.title == "MGD"
    assert loaded.question == {"q": [0.0, math.pi / 2]} and loaded.robot.dof == 2
    (result,) = again.results(ex.id)
    assert result.student == "Ada" and result.correct and result.attempts == 1
    assert "Ada,1,yes" in again.results_csv(ex.id)


def test_the_hidden_answer_is_not_in_the_question(database):
    store = ExerciseStore(database())
    ex = store.create(load_preset("puma560"), "mgi", {"q": PUMA_Q})
    assert "q" not in ex.question and np.asarray(ex.question["T"]).shape == (4, 4)
    np.testing.assert_allclose(ex.question["T"], tool_transform(load_preset("puma560"), PUMA_Q))


def test_mgi_accepts_any_q_reaching_the_target_the_other_elbow_of_the_puma(database):
    from server.models.arm.inverse_geometric import solve_ik, target_from_matrix
    puma = load_preset("puma560")
    store = ExerciseStore(database())
    ex = store.create(puma, "mgi", {"q": PUMA_Q})
    solutions = solve_ik(puma, target_from_matrix(ex.question["T"]), method="analytic").solutions
    others = [q for q in solutions if np.abs(np.asarray(q) - PUMA_Q).max() > 0.1
              and np.all(puma.q_lower <= q) and np.all(q <= puma.q_upper)]
    assert others, "the Puma has other solutions for this pose"
    for q in others:                                             # every other arm/elbow/wrist solution
        verdict = store.answer(ex.id, list(map(float, q)), "Ada")
        assert verdict.correct, verdict.feedback
    wrong = store.answer(ex.id, [0.3, -0.6, 0.9, 0.2, 0.5, 0.4], "Bob")     # q6 off: orientation only
    assert not wrong.correct and "x" not in wrong.wrong and any(w.startswith("ω") for w in wrong.wrong)
    wrong = store.answer(ex.id, [0.5, -0.6, 0.9, 0.2, 0.5, -0.4], "Bob")
    assert not wrong.correct and {"x", "y"} <= set(wrong.wrong) and "misses T" in wrong.feedback


def test_right_and_wrong_answers_of_each_kind_name_the_wrong_entries(database):
    store = ExerciseStore(database())
    r2 = load_preset("planar_2r")
    q = [0.3, 1.1]
    cases = []
    ex = store.create(r2, "T_0n", {"q": q})
    T = forward(r2, q).T_0n
    bad = T.copy()
    bad[1, 3] += 0.1
    cases.append((ex, T.tolist(), bad.tolist(), ["T[2,4]"]))
    ex = store.create(r2, "J", {"q": q})
    from server.models.arm.differential import geometric_jacobian
    J = geometric_jacobian(r2, q)
    bad = J.copy()
    bad[0, 1] = 0.0
    cases.append((ex, J.tolist(), bad.tolist(), ["J[1,2]"]))
    ex = store.create(r2, "det_J", {"q": q})
    cases.append((ex, 0.4 * 0.3 * math.sin(1.1), 0.4 * 0.3 * math.cos(1.1), ["det J"]))   # l1·l2·sin q2
    ex = store.create(r2, "X", {"q": q, "representation": "rpy"})
    p = [0.4 * math.cos(0.3) + 0.3 * math.cos(1.4), 0.4 * math.sin(0.3) + 0.3 * math.sin(1.4), 0.0]
    cases.append((ex, {"position": p, "orientation": [0.0, 0.0, 1.4]},
                  {"position": [p[1], p[0], 0.0], "orientation": [0.0, 0.0, 1.4]}, ["X_p1", "X_p2"]))
    ex = store.create(r2, "trajectory", {"q0": [-2, -2], "qf": [-1, 2], "kv": [1, 2], "ka": [2, 2]})
    cases.append((ex, {"tf": 3.0, "tau": 1.0}, {"tf": 3.0, "tau": 0.5}, ["τ"]))   # ch. 8 §3-2's example
    ex = store.create(r2, "g", {"q": q})
    cases.append((ex, [0.0, 0.0], [1.0, 0.0], ["g1"]))                 # a horizontal arm: gravity along z_0
    from server.models.arm.dynamics import inertia_matrix
    A = inertia_matrix(r2, q)
    ex = store.create(r2, "A", {"q": q})
    bad = A.copy()
    bad[0, 1] = bad[1, 0] = A[0, 1] + 0.05
    cases.append((ex, A.tolist(), bad.tolist(), ["A[1,2]", "A[2,1]"]))
    for ex, right, wrong, names in cases:
        verdict = store.answer(ex.id, right, "Ada")
        assert verdict.correct, (ex.kind, verdict.feedback)
        verdict = store.answer(ex.id, wrong, "Ada")
        assert not verdict.correct and verdict.wrong == names, (ex.kind, verdict.wrong)
        assert all(n in verdict.feedback for n in names)


def test_a_wrong_shape_is_refused_and_an_unknown_exercise_too(database):
    store = ExerciseStore(database())
    ex = store.create(load_preset("planar_2r"), "T_0n", {"q": [0.0, 0.0]})
    with pytest.raises(ModelInputError, match="shape"):
        store.answer(ex.id, [[1, 0], [0, 1]])
    with pytest.raises(UnknownExercise):
        store.answer("ex-0000000000000000", 1.0)
    with pytest.raises(UnknownExercise):
        store.by_code("ZZZZZZ")
    with pytest.raises(ModelInputError):
        store.create(load_preset("tx2_60"), "mgi", {"T": np.diag([1.0, 1, 1, 1]).tolist()})   # R_0 itself: out of reach
    planar_4r = robot_from_dict({"name": "4R", "joints": [{"sigma": 0, "a": a} for a in (0.0, 0.3, 0.3, 0.3)]})
    with pytest.raises(ModelInputError, match="square"):                # 3 task rows, 4 joints
        store.create(planar_4r, "det_J", {"q": [0.1, 0.2, 0.3, 0.4]})


def test_bounds_answers_per_exercise_per_student_and_quota(database, monkeypatch):
    store = ExerciseStore(database())
    monkeypatch.setattr(exercises, "MAX_ANSWERS_PER_STUDENT", 2)
    monkeypatch.setattr(exercises, "MAX_ANSWERS_PER_EXERCISE", 4)
    ex = store.create(load_preset("planar_2r"), "det_J", {"q": [0.0, 1.0]})
    store.answer(ex.id, 0.1, "Ada"), store.answer(ex.id, 0.1, "Ada")
    with pytest.raises(ExerciseFull, match="Ada"):
        store.answer(ex.id, 0.1, "Ada")
    store.answer(ex.id, 0.1, "Bob"), store.answer(ex.id, 0.1, "Cy")
    with pytest.raises(ExerciseFull, match="its 4 answers"):
        store.answer(ex.id, 0.1, "Dee")
    monkeypatch.setattr(exercises, "MAX_EXERCISES_PER_HOUR", 1)
    with pytest.raises(QuotaExceeded):
        store.create(load_preset("planar_2r"), "det_J", {"q": [0.0, 1.0]})
    assert store.create(load_preset("planar_2r"), "det_J", {"q": [0.0, 1.0]}, client="other").code


def test_codes_are_short_unambiguous_and_typed_loosely(database):
    store = ExerciseStore(database())
    ex = store.create(load_preset("planar_2r"), "det_J", {"q": [0.0, 1.0]})
    assert len(ex.code) == 6 and set(ex.code) <= set(exercises.CODE_ALPHABET) and not set("01OIL") & set(ex.code)
    typed = f" {ex.code[:3].lower()}-{ex.code[3:]} "
    assert store.by_code(typed).id == ex.id
