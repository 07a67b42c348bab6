"""Symbolic derivations (server.models.symbolic) against the numeric models and the course's worked example."""
from __future__ import annotations

import pickle

import numpy as np
import pytest
import sympy as sp

from server.models.arm import dynamics
from server.models.arm.differential import geometric_jacobian
from server.models.arm.geometric import forward
from server.models.core.errors import ModelInputError
from server.models.presets import list_presets, load_preset
from server.models.robot import robot_from_dict
from server.models.symbolic import derive
from server.models.symbolic.fk import forward_derivation
from server.models.symbolic.jacobian import jacobian_derivation
from server.models.symbolic.lagrange import dynamics_derivation
from server.models.symbolic.paul import paul_equations, target_matrix

PRESETS = [p["id"] for p in list_presets()]
SMALL = [p["id"] for p in list_presets() if p["dof"] <= 3]
RNG = np.random.default_rng(7)


def _configs(robot, count=3):
    return [RNG.uniform(robot.q_lower, robot.q_upper) for _ in range(count)]


def _in_r0(robot, T):
    return np.linalg.inv(robot.base) @ T


@pytest.mark.parametrize("robot_id", PRESETS)
def test_fk_matches_numeric_model_and_algorithm_runs(robot_id):
    robot = load_preset(robot_id)
    d = forward_derivation(robot)
    T0n = sp.lambdify([d.table.q], d.in_q(d.T), "numpy")
    namespace: dict = {}
    exec(d.algorithm(), namespace)
    for q in _configs(robot):
        fm = forward(robot, q)
        np.testing.assert_allclose(np.array(T0n(q), dtype=float), _in_r0(robot, fm.frames[-1]), atol=1e-9)
        tool = _in_r0(robot, fm.T)
        X = namespace["mgd"](q)
        np.testing.assert_allclose(X, np.r_[tool[:3, 3], tool[:3, 0], tool[:3, 2]], atol=1e-9)


@pytest.mark.parametrize("robot_id", PRESETS)
def test_jacobian_matches_numeric_jacobian(robot_id):
    robot = load_preset(robot_id)
    d = jacobian_derivation(robot, determinant=False)
    J = sp.lambdify([d.table.q], d.in_q(d.J), "numpy")
    for q in _configs(robot, 2):
        np.testing.assert_allclose(np.array(J(q), dtype=float), geometric_jacobian(robot, q, frame=0), atol=1e-9)


@pytest.mark.parametrize("robot_id", SMALL)
def test_lagrange_matches_numeric_dynamics(robot_id):
    robot = load_preset(robot_id)
    d = dynamics_derivation(robot)
    args = list(d.table.q) + list(d.qd)
    A, C, g = (sp.lambdify(args, d.in_q(M), "numpy") for M in (d.A, d.C, d.g))
    for q in _configs(robot):
        qd = RNG.normal(size=robot.dof)
        np.testing.assert_allclose(np.array(A(*q, *qd), dtype=float), dynamics.inertia_matrix(robot, q), atol=1e-9)
        np.testing.assert_allclose(np.array(C(*q, *qd), dtype=float), dynamics.coriolis_matrix(robot, q, qd),
                                   atol=1e-9)
        np.testing.assert_allclose(np.array(g(*q, *qd), dtype=float).ravel(), dynamics.gravity_torque(robot, q),
                                   atol=1e-9)
        c = np.array(sp.lambdify(args, d.in_q(sp.Array(d.christoffel)), "numpy")(*q, *qd), dtype=float)
        np.testing.assert_allclose(c, dynamics.christoffel(robot, q), atol=1e-9)


def test_rrp_gravity_is_nonzero_and_matches():
    """A case where g(q) is not identically zero (the planar robots' axes are vertical)."""
    robot = load_preset("rrp")
    d = dynamics_derivation(robot)
    assert any(e != 0 for e in d.g)
    g = sp.lambdify(list(d.table.q), d.in_q(d.g), "numpy")
    q = np.array([0.4, -0.7, 0.2])
    expected = dynamics.gravity_torque(robot, q)
    assert np.abs(expected).max() > 1e-3                          # a case where g(q) ≠ 0 numerically too
    np.testing.assert_allclose(np.array(g(*q), dtype=float).ravel(), expected, atol=1e-9)


def test_prrrrp_reproduces_the_course_intermediate_variables():
    robot = load_preset("prrrrp")
    d = forward_derivation(robot, ["a2", "a3", "r7"])
    s = {name: sp.Symbol(name, real=True) for name in
         "c2 s2 c3 s3 c4 s4 c5 s5 c34 s34 q1 q6 a2 a3 r7 D1 D2 D3 D4 D5 D6 D7 D8".split()}
    S = type("S", (), s)
    course = [S.c4 * S.c5, S.s4 * S.c5, S.s4 * S.q6 + S.a3, -S.c4 * S.q6,
              S.c3 * S.D1 - S.s3 * S.D2, S.s3 * S.D1 + S.c3 * S.D2,
              S.c3 * S.D3 - S.s3 * S.D4 + S.a2, S.s3 * S.D3 + S.c3 * S.D4]
    assert [str(name) for name, _ in d.intermediates] == [f"D{k}" for k in range(1, 9)]
    for (name, expr), expected in zip(d.intermediates, course):
        assert sp.expand(expr - expected) == 0, (name, expr)
    # x = c2.(D7 + s34.r7), y = s2.(D7 + s34.r7) (the notes print c2 here: a typo), z = D8 + q1 − c34.r7
    expected_X = [S.c2 * (S.D7 + S.s34 * S.r7), S.s2 * (S.D7 + S.s34 * S.r7), S.D8 + S.q1 - S.c34 * S.r7,
                  S.c2 * S.D5 + S.s2 * S.s5, S.s2 * S.D5 - S.c2 * S.s5, S.D6,
                  S.c2 * S.s34, S.s2 * S.s34, -S.c34]
    assert len(d.X) == len(expected_X)
    for got, expected in zip(d.X, expected_X):
        assert sp.expand(got - expected) == 0, got
    abbreviations = {str(k): v for k, v in d.abbreviations()}
    assert sp.expand(abbreviations["s34"] - (S.s3 * S.c4 + S.c3 * S.s4)) == 0
    assert sp.expand(abbreviations["c34"] - (S.c3 * S.c4 - S.s3 * S.s4)) == 0


def test_prrrrp_algorithm_returns_the_numeric_pose_with_its_parameters():
    robot = load_preset("prrrrp")
    d = forward_derivation(robot, ["a2", "a3", "r7"])
    namespace: dict = {}
    exec(d.algorithm(), namespace)
    q = np.array([0.2, 0.7, -0.4, 1.1, 0.3, 0.15])
    T = forward(robot, q).T
    np.testing.assert_allclose(namespace["mgd"](q), np.r_[T[:3, 3], T[:3, 0], T[:3, 2]], atol=1e-12)
    # another a_2: the keyword argument of the algorithm equals the numeric model of the edited table
    joints = list(robot.joints)
    from dataclasses import replace
    joints[2] = replace(joints[2], a=0.5)
    T2 = forward(robot.with_joints(joints), q).T
    np.testing.assert_allclose(namespace["mgd"](q, a2=0.5)[:3], T2[:3, 3], atol=1e-12)
    assert "D8 = " in d.algorithm() and "D9" not in d.algorithm()


def test_planar_2r_det_is_l1_l2_sin_q2():
    d = jacobian_derivation(load_preset("planar_2r"), ["a1", "a2"])
    a1, a2, q2 = (sp.Symbol(n, real=True) for n in ("a1", "a2", "q2"))
    assert d.square and d.rows == (0, 1)
    assert sp.simplify(d.det - a1 * a2 * sp.sin(q2)) == 0          # J = [[∂x/∂q1, ∂x/∂q2], [∂y/∂q1, ∂y/∂q2]]
    roots = {tuple(s.items())[0] for entry in d.singular for s in entry.solutions}
    assert roots == {("q2", "0"), ("q2", "pi")}


@pytest.mark.parametrize("robot_id", ["rrprrr", "puma560", "scara", "rrp"])
def test_det_matches_numeric_determinant(robot_id):
    robot = load_preset(robot_id)
    d = jacobian_derivation(robot)
    det = sp.lambdify([d.table.q], d.det, "numpy")
    for q in _configs(robot, 3):
        J = geometric_jacobian(robot, q, frame=0)[list(d.rows)]
        assert d.square
        assert det(q) == pytest.approx(np.linalg.det(J), abs=1e-10)


def test_rrprrr_singularities_are_the_textbook_ones():
    d = jacobian_derivation(load_preset("rrprrr"))
    assert d.task == "full"
    q2, q3, q5 = (sp.Symbol(n, real=True) for n in ("q2", "q3", "q5"))
    assert sp.simplify(d.det - q3 ** 2 * sp.sin(q2) * sp.sin(q5)) == 0     # det J = r_3²·s2·s5 (Stanford arm)
    assert {e.condition for e in d.singular} == {"sin(q5) = 0", "sin(q2) = 0", "q3 = 0"}


def test_paul_equations_hold_and_are_typed():
    robot = load_preset("rrprrr")
    d = paul_equations(robot, 1)
    q = np.array([0.4, -0.7, 0.3, 0.9, 0.5, -1.2])
    T0n = np.linalg.inv(robot.base) @ forward(robot, q).frames[-1]
    U = target_matrix()
    values = {U[r, c]: T0n[r, c] for r in range(3) for c in range(4)}
    values.update({s: v for s, v in zip(d.table.q, q)})
    for e in d.equations:
        lhs = float(d.table.notation.to_trig(e.lhs).subs(values))
        rhs = float(d.table.notation.to_trig(e.rhs).subs(values))
        assert lhs == pytest.approx(rhs, abs=1e-9)
    types = {(e.type, tuple(str(u) for u in e.unknowns)) for e in d.equations if e.type}
    assert ("1", ("q1",)) in types                 # c1·p_y − s1·p_x = r2-type equation in q1 alone
    assert ("3", ("q2", "q3")) in types            # then q3·s2 = …, q3·c2 = … (type 3, q1 known)


def test_paul_type_6_for_the_planar_3r():
    d = paul_equations(load_preset("planar_3r"), 0)
    assert any(s.type == "6" and s.unknowns == ["q1", "q2"] for s in d.systems)


def test_symbol_names_are_checked():
    robot = load_preset("planar_2r")
    with pytest.raises(ModelInputError) as err:
        forward_derivation(robot, ["a9"])
    assert err.value.field == "symbols[0]"
    with pytest.raises(ModelInputError):
        forward_derivation(robot, ["a1", "length"])
    with pytest.raises(ModelInputError):
        paul_equations(robot, 2)


def test_bounded_runner_times_out_then_keeps_serving():
    # the Panda's 6×7 J alone takes sympy 6–24 s (unloaded to loaded machine): a 2 s bound always cuts it
    bounded = derive("jacobian", load_preset("panda"), timeout=2.0)
    assert bounded.timed_out is True and bounded.complete is False
    assert bounded.reason is not None and "2 s bound" in bounded.reason
    assert bounded.answer is None or bounded.answer.det is None       # at most the part finished in time
    again = derive("fk", load_preset("planar_2r"))
    assert again.timed_out is False and again.complete is True
    assert again.answer is not None and again.answer.X["x"] == "0.4*c1 + 0.3*c12"


def test_answers_cross_the_pipe():
    """The worker pickles each answer: every kind comes back equal, and derive answers the same dataclass."""
    robot = load_preset("planar_2r")
    answers = [forward_derivation(robot).answer(), jacobian_derivation(robot).answer(),
               dynamics_derivation(robot).answer(), paul_equations(robot, 1).answer()]
    for answer in answers:
        assert pickle.loads(pickle.dumps(answer)) == answer
    bounded = derive("fk", robot)
    assert bounded.answer == answers[0]
    assert (bounded.timed_out, bounded.complete, bounded.reason) == (False, True, None)


def test_bounded_runner_reraises_input_errors():
    with pytest.raises(ModelInputError) as err:
        derive("dynamics", load_preset("puma560"))
    assert err.value.field == "robot"


def test_planar_2r_lagrange_with_named_inertial_parameters_is_the_textbook_model():
    """Hand-derived: a11 = I1 + I2 + m1·l_c1² + m2·(l1² + l_c2² + 2·l1·l_c2·c2), a12 = I2 + m2·(l_c2² + l1·l_c2·c2),
    a22 = I2 + m2·l_c2²; h = m2·l1·l_c2·s2, C = [[−h·q̇2, −h·(q̇1 + q̇2)], [h·q̇1, 0]]."""
    names = ["m1", "m2", "cx1", "cx2", "Izz1", "Izz2", "a1"]
    d = dynamics_derivation(load_preset("planar_2r"), names)
    m1, m2, l_c1, l_c2, I1, I2, l1, c2, s2, qd1, qd2 = (sp.Symbol(n, real=True) for n in
                                                       names + ["c2", "s2", "qdot_1", "qdot_2"])
    expected_A = sp.Matrix([[I1 + I2 + m1 * l_c1 ** 2 + m2 * (l1 ** 2 + l_c2 ** 2 + 2 * l1 * l_c2 * c2),
                             I2 + m2 * (l_c2 ** 2 + l1 * l_c2 * c2)],
                            [I2 + m2 * (l_c2 ** 2 + l1 * l_c2 * c2), I2 + m2 * l_c2 ** 2]])
    h = m2 * l1 * l_c2 * s2
    expected_C = sp.Matrix([[-h * qd2, -h * (qd1 + qd2)], [h * qd1, 0]])
    assert (d.A - expected_A).applyfunc(sp.expand) == sp.zeros(2, 2)
    assert (d.C - expected_C).applyfunc(sp.expand) == sp.zeros(2, 2)
    assert d.g == sp.zeros(2, 1)                 # vertical axes: gravity does no work


def test_each_derivation_refuses_a_robot_over_its_joint_bound():
    from server.models.core import limits
    joints = [{"sigma": 0, "a": 1.0}] * (limits.MAX_SYMBOLIC_JOINTS + 1)
    robot = robot_from_dict({"name": "long", "joints": joints})
    for derivation in (forward_derivation, jacobian_derivation, lambda r: paul_equations(r, 1)):
        with pytest.raises(ModelInputError) as err:
            derivation(robot)
        assert err.value.field == "robot" and str(limits.MAX_SYMBOLIC_JOINTS) in err.value.reason
