"""Issue 17, part 4: symbolic Jacobian determinants of 6-joint arms by the course's technique (J of the wrist
centre in R_3, det A·det C), checked against the numeric det J at random q; a robot whose task has no
determinant says so at once; the worker pool keeps a worker for small robots."""
import time

import numpy as np
import pytest
import sympy as sp

from server.models.arm.differential import tool_jacobian
from server.models.arm.geometric import forward
from server.models.presets import load_preset
from server.models.symbolic import bounded
from server.models.symbolic.jacobian import jacobian_derivation


def _numeric_check(robot, d, count=6):
    f = sp.lambdify(d.table.notation.q, d.det, "numpy")
    rng = np.random.default_rng(3)
    for _ in range(count):
        q = rng.uniform(-2.5, 2.5, robot.dof)
        J = tool_jacobian(robot, forward(robot, q))[list(d.rows)]
        expected = np.linalg.det(J) if d.square else np.linalg.det(J @ J.T)
        assert f(*q) == pytest.approx(expected, rel=1e-9, abs=1e-14)


@pytest.mark.parametrize("robot_id", ["puma560", "tx2_60", "rrprrr"])
def test_spherical_wrist_determinants_by_blocks_equal_the_numeric_det(robot_id):
    robot = load_preset(robot_id)
    d = jacobian_derivation(robot)
    assert d.det_method == "wrist blocks" and d.square and d.task == "full"
    _numeric_check(robot, d)
    # the wrist factor det C = ±sin(q5) (z_4, z_5, z_6 in R_3) is one of the singular configurations
    assert any(s.condition in ("sin(q5) = 0", "s5 = 0") or "q5" in s.condition for s in d.singular)


def test_the_planar_2r_by_hand():
    robot = load_preset("planar_2r")              # l_1 = 0.4, l_2 = 0.3: det J = l_1·l_2·sin q_2
    d = jacobian_derivation(robot)
    q1, q2 = d.table.notation.q
    assert d.det_method == "square" and sp.simplify(d.det - sp.Rational(12, 100) * sp.sin(q2)) == 0


def test_a_rank_deficient_arm_says_it_has_no_determinant_at_once():
    robot = load_preset("prrrrp")
    start = time.monotonic()
    d = jacobian_derivation(robot)
    assert time.monotonic() - start < 10          # before: over the 20 s bound
    assert d.det is None and d.det_method == "refused" and d.singular == []
    assert "rank 5 < 6" in d.det_note and "no determinant" in d.det_note
    # the structure's rank, read independently: one singular value of the 6×6 J vanishes at any q
    rng = np.random.default_rng(0)
    for _ in range(3):
        s = np.linalg.svd(tool_jacobian(robot, forward(robot, rng.uniform(-1, 1, 6))), compute_uv=False)
        assert s[-1] < 1e-12 * s[0] and s[-2] > 1e-3
    answer = d.answer()
    assert answer.det is None and answer.det_method == "refused" and "4×6" in answer.det_note


def test_heavy_robots_leave_a_worker_for_small_ones():
    small, heavy = load_preset("planar_2r"), load_preset("puma560")
    held = [bounded._HEAVY.acquire(timeout=1) for _ in range(bounded.HEAVY_SLOTS)]   # every heavy slot busy
    try:
        assert all(held)
        refused = bounded.derive("fk", heavy, timeout=0.3)
        assert refused.timed_out and refused.answer is None and "smaller robots" in refused.reason
        served = bounded.derive("fk", small)
        assert served.complete and served.answer is not None
    finally:
        for _ in held:
            bounded._HEAVY.release()


def test_a_6x6_jacobian_without_spherical_wrist_from_the_preferred_frame_and_point():
    robot = load_preset("ur5")                      # z_2 ∥ z_3 ∥ z_4: no spherical wrist
    start = time.monotonic()
    d = jacobian_derivation(robot)
    assert time.monotonic() - start < 15            # before: O_6 in R_3, 8–13 s for the det alone
    assert d.det_method == "intermediate frame"
    _numeric_check(robot, d)
