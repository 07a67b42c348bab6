"""Closed-form MGI of the UR-type arms (three parallel axes, no spherical wrist): every solution, each
reaching the target, and as many as a numeric solver finds from many random starts (an independent count)."""
from __future__ import annotations

import numpy as np
import pytest

from server.models.arm.geometric import tool_transform
from server.models.arm.inverse_closed_form import recognise
from server.models.arm.inverse_geometric import solve_ik
from server.models.presets import load_preset
from server.models.robot import robot_from_dict


def _distinct(Q: list[np.ndarray]) -> list[np.ndarray]:
    """The configurations of Q that differ modulo 2π (1e-5 rad)."""
    out: list[np.ndarray] = []
    for q in Q:
        if not any(np.abs(np.mod(q - p + np.pi, 2 * np.pi) - np.pi).max() < 1e-5 for p in out):
            out.append(q)
    return out


@pytest.mark.parametrize("seed", range(4))
def test_ur5_closed_form_finds_every_solution_a_multistart_solver_finds(seed):
    robot = load_preset("ur5")
    assert recognise(robot).family == "three_parallel"
    rng = np.random.default_rng(seed)
    T = tool_transform(robot, rng.uniform(-3, 3, 6))
    analytic = solve_ik(robot, T)
    assert analytic.method == "analytic" and analytic.converged
    for q in analytic.solutions:
        np.testing.assert_allclose(tool_transform(robot, q), T, atol=1e-9)
    numeric = [r.q for r in (solve_ik(robot, T, method="dls", q0=rng.uniform(-np.pi, np.pi, 6), restarts=0)
                             for _ in range(150)) if r.converged]
    assert len(_distinct(list(analytic.solutions))) == len(analytic.solutions)
    assert len(analytic.solutions) == len(_distinct(numeric)) in (2, 4, 6, 8)


def test_a_typed_ur_like_table_is_solved_too():
    # UR10-like dimensions typed as a DHM table: the family is recognised from the structure alone
    half_pi = np.pi / 2
    rows = [(0, 0, 0.128, 0), (0, half_pi, 0, 0), (0.612, 0, 0, 0), (0.572, 0, 0.164, 0), (0, half_pi, 0.116, 0),
            (0, -half_pi, 0.092, 0)]
    robot = robot_from_dict({"name": "UR10-like", "joints": [
        {"sigma": 0, "a": a, "alpha": alpha, "r": r, "theta": theta} for a, alpha, r, theta in rows]})
    assert recognise(robot).family == "three_parallel"
    q = np.array([0.4, -1.1, 1.3, -0.7, 0.9, 0.2])
    T = tool_transform(robot, q)
    answer = solve_ik(robot, T)
    assert answer.converged and len(answer.solutions) == 8
    assert any(np.abs(np.mod(s - q + np.pi, 2 * np.pi) - np.pi).max() < 1e-7 for s in answer.solutions)


def test_a_far_target_is_out_of_reach():
    robot = load_preset("ur5")
    T = np.eye(4)
    T[:3, 3] = [3.0, 0.0, 0.5]
    answer = solve_ik(robot, T, method="analytic")
    assert not answer.converged and "out of reach" in answer.reason
