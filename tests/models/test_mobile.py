"""Wheeled mobile robots (ch. 10): wheel speeds, straight line and turn in place, the car's circle of radius
L / tan φ, the steering bound, H(X), constraints A(X)ᵀ·Ẋ = 0, Lie brackets checked against finite differences
and against the flows' commutator, ranks, Brockett, every controller from several initial conditions, and the
steerable-wheel robot rolling without slipping (checked on the rigid motion of the body)."""
from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from server.models.core.errors import ModelInputError
from server.models.core.limits import MAX_SIMULATION_WORK
from server.models.mobile import (
    Car,
    H_inverse,
    H_matrix,
    Unicycle,
    controllability,
    kinematics,
    make_controller,
    make_path,
    make_vehicle,
    point_position,
    simulate,
    simulate_spec,
    steerable_wheel_commands,
)

UNI = Unicycle(r=0.05, l=0.2)
CAR = Car(L=1.0, phi_max=0.5)


# --- unicycle: wheel speeds, straight line, turn in place -----------------------------------------------

def test_wheel_speeds_known_answer_and_round_trip():
    # r = 0.05, l = 0.2: ω_R = 10, ω_L = 8 → v = 0.05·18/2 = 0.45 m/s, ω = 0.05·2/(2·0.2) = 0.25 rad/s
    assert UNI.body_speeds(10.0, 8.0) == pytest.approx((0.45, 0.25))
    assert UNI.wheel_speeds(0.45, 0.25) == pytest.approx((10.0, 8.0))
    # ω > 0 (left turn) needs the right wheel faster
    wr, wl = UNI.wheel_speeds(0.0, 1.0)
    assert wr > 0 > wl


def test_equal_wheel_speeds_drive_straight():
    sim = simulate(UNI, [1.0, 2.0, 0.3], 0.01, 4.0, inputs=[[10.0, 10.0]], inputs_as="wheel_speeds")
    v = UNI.r * 10.0
    np.testing.assert_allclose(sim.states[:, 2], 0.3, atol=1e-12)
    np.testing.assert_allclose(sim.states[:, 0], 1.0 + v * sim.t * math.cos(0.3), atol=1e-12)
    np.testing.assert_allclose(sim.states[:, 1], 2.0 + v * sim.t * math.sin(0.3), atol=1e-12)
    np.testing.assert_allclose(sim.wheel_speeds, 10.0, atol=1e-12)


def test_opposite_wheel_speeds_turn_in_place():
    sim = simulate(UNI, [1.0, 2.0, 0.3], 0.01, 3.0, inputs=[[4.0, -4.0]], inputs_as="wheel_speeds")
    np.testing.assert_allclose(sim.states[:, :2], [[1.0, 2.0]] * len(sim.t), atol=1e-12)
    np.testing.assert_allclose(sim.states[:, 2], 0.3 + UNI.r * 4.0 / UNI.l * sim.t, atol=1e-12)


def test_constant_inputs_drive_the_exact_arc():
    # v, ω constant: a circle of radius v/ω; compare with the closed form (RK4 error ≪ 1e-8 at dt = 0.01)
    v, w = 0.8, 0.4
    sim = simulate(UNI, [0.0, 0.0, 0.0], 0.01, 5.0, inputs=[[v, w]])
    th = w * sim.t
    np.testing.assert_allclose(sim.states[:, 0], v / w * np.sin(th), atol=1e-8)
    np.testing.assert_allclose(sim.states[:, 1], v / w * (1 - np.cos(th)), atol=1e-8)


# --- car ------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("phi", [0.2, -0.35, 0.5])
def test_car_constant_steering_drives_circle_of_radius_L_over_tan_phi(phi):
    v, x0 = 1.5, [1.0, -0.5, 0.7, phi]
    R = CAR.L / math.tan(abs(phi))
    T = 2 * math.pi * R / v
    sim = simulate(CAR, x0, T / 2000, T, inputs=[[v, 0.0]])
    side = math.copysign(1.0, phi)                   # centre on the left for φ > 0
    centre = np.array([x0[0] - side * R * math.sin(x0[2]), x0[1] + side * R * math.cos(x0[2])])
    np.testing.assert_allclose(np.hypot(*(sim.states[:, :2] - centre).T), R, atol=1e-9)
    np.testing.assert_allclose(sim.states[-1, :2], x0[:2], atol=1e-8)       # closes after 2πR/v
    assert sim.states[-1, 2] == pytest.approx(x0[2] + side * 2 * math.pi, abs=1e-9)
    assert sim.t[-1] == pytest.approx(T)


def test_r_min():
    assert CAR.r_min == pytest.approx(1.0 / math.tan(0.5))


def test_phi_never_exceeds_phi_max_and_phi_dot_bound_holds():
    car = Car(L=1.0, phi_max=0.5, phi_dot_max=0.8)
    U = [[1.0, 3.0]] * 100 + [[1.0, -5.0]] * 200 + [[1.0, 2.0]] * 100
    sim = simulate(car, [0, 0, 0, 0], 0.01, 4.0, inputs=U)
    phi = sim.states[:, 3]
    assert np.abs(phi).max() <= car.phi_max + 1e-15
    assert phi.max() == pytest.approx(0.5) and phi.min() == pytest.approx(-0.5)     # the bound is reached
    assert np.abs(np.diff(phi)).max() <= 0.8 * 0.01 + 1e-12
    assert sim.steering_saturated > 0
    # under a controller asking for a turn tighter than r_min
    law = make_controller(car, {"kind": "path_following", "speed": 1.0},
                          make_path({"kind": "circle", "center": [0, 0], "radius": 0.5}))
    sim = simulate(car, [3.0, 0.0, 1.0, 0.0], 0.01, 10.0, controller=law)
    assert np.abs(sim.states[:, 3]).max() <= car.phi_max + 1e-15


def test_car_front_wheels_do_not_slip():
    # the front axle midpoint F = C + L(cos θ, sin θ) must move along the front wheels' direction θ + φ
    U = np.column_stack([np.full(400, 1.2), 0.6 * np.sin(np.linspace(0, 6, 400))])
    dt = 1e-3
    sim = simulate(CAR, [0, 0, 0.2, 0.1], dt, 0.4, inputs=U)
    F = sim.states[:, :2] + CAR.L * np.column_stack([np.cos(sim.states[:, 2]), np.sin(sim.states[:, 2])])
    dF = (F[2:] - F[:-2]) / (2 * dt)
    a = sim.states[1:-1, 2] + sim.states[1:-1, 3]
    lateral = -dF[:, 0] * np.sin(a) + dF[:, 1] * np.cos(a)
    assert np.abs(lateral).max() < 1e-5


# --- a body point and H(X) ------------------------------------------------------------------------------

@pytest.mark.parametrize("p,q", [(0.3, 0.0), (0.2, -0.1), (-0.4, 0.25)])
def test_H_matches_finite_difference_of_point_position(p, q):
    X, U = np.array([0.4, -1.0, 0.9]), np.array([0.7, -1.3])
    Xd = np.array(UNI.state_dot(X, U))
    eps = 1e-6
    fd = (point_position(X + eps * Xd, p, q) - point_position(X - eps * Xd, p, q)) / (2 * eps)
    np.testing.assert_allclose(H_matrix(X[2], p, q) @ U, fd, atol=1e-9)
    assert np.linalg.det(H_matrix(X[2], p, q)) == pytest.approx(p)
    np.testing.assert_allclose(H_inverse(X[2], p, q) @ H_matrix(X[2], p, q), np.eye(2), atol=1e-12)


def test_H_singular_on_the_axle():
    assert abs(np.linalg.det(H_matrix(0.3, 0.0, 0.2))) < 1e-15
    with pytest.raises(ModelInputError):
        H_inverse(0.3, 0.0, 0.2)
    k = kinematics(UNI, [0, 0, 0.3], {"v": 1.0, "omega": 0.5}, point=[0.0, 0.1])
    assert k.H_invertible is False


def test_kinematics_inputs_conventions():
    k = kinematics(UNI, [0, 0, math.pi / 2], {"wheel_speeds": [10.0, 8.0]})
    np.testing.assert_allclose(k.state_dot, [0.0, 0.45, 0.25], atol=1e-15)
    k = kinematics(CAR, [0, 0, 0, 0.5], {"v": 2.0, "phi_dot": 1.0})
    assert k.U == (2.0, 0.0)                           # at +φ_max, φ̇ > 0 is cut
    assert k.omega == pytest.approx(2.0 * math.tan(0.5))
    with pytest.raises(ModelInputError) as e:
        kinematics(UNI, [0, 0, 0], {"v": 1.0, "phi_dot": 0.1})
    assert e.value.field == "inputs"
    with pytest.raises(ModelInputError) as e:
        make_vehicle("car", {"L": 1.0, "phi_max": math.pi / 2})
    assert e.value.field == "params.phi_max"
    with pytest.raises(ModelInputError):
        make_vehicle("unicycle", {"r": 0.05})


# --- constraints, brackets, controllability -------------------------------------------------------------

def _numeric_bracket(g, h, X, eps=1e-6):
    """[g, h] = Dh·g − Dg·h by central differences (an independent check of the symbolic brackets)."""
    n = len(X)
    Dg, Dh = np.zeros((n, n)), np.zeros((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = eps
        Dg[:, j] = (g(X + e) - g(X - e)) / (2 * eps)
        Dh[:, j] = (h(X + e) - h(X - e)) / (2 * eps)
    return Dh @ g(X) - Dg @ h(X)


@pytest.mark.parametrize("theta", [0.0, 0.7, -2.4])
def test_unicycle_bracket_is_sin_minus_cos(theta):
    c = controllability("unicycle")
    assert c.brackets[0].name == "[g, h]"
    th = sp.Symbol("theta", real=True)
    value = np.array(c.brackets[0].expr.subs(th, theta).evalf(), dtype=float).ravel()
    np.testing.assert_allclose(value, [math.sin(theta), -math.cos(theta), 0.0], atol=1e-14)
    def g(X):
        return UNI.B(X)[:, 0]

    def h(X):
        return UNI.B(X)[:, 1]

    np.testing.assert_allclose(_numeric_bracket(g, h, np.array([0.3, 0.1, theta])), value, atol=1e-8)


def test_bracket_sign_from_the_flows_commutator():
    # v for ε, ω for ε, −v for ε, −ω for ε moves the unicycle by ε²·[g, h] + O(ε³)
    eps, theta = 1e-2, 0.6
    U = [[1.0, 0.0]] * 10 + [[0.0, 1.0]] * 10 + [[-1.0, 0.0]] * 10 + [[0.0, -1.0]] * 10
    sim = simulate(UNI, [0.0, 0.0, theta], eps / 10, 4 * eps, inputs=U)
    move = (sim.states[-1] - sim.states[0]) / eps**2
    np.testing.assert_allclose(move, [math.sin(theta), -math.cos(theta), 0.0], atol=2 * eps)


def test_ranks_unicycle_3_car_4_wheel_4():
    u, c, w = controllability("unicycle"), controllability("car"), controllability("wheel")
    assert (u.rank, u.dimension, u.controllable) == (3, 3, True)
    assert (c.rank, c.dimension, c.controllable) == (4, 4, True)
    assert (w.rank, w.dimension, w.integrable_constraints) == (4, 4, 0)
    # the car's brackets against finite differences of its numeric B(X), at a generic point
    X = np.array([0.2, -0.3, 0.8, 0.3])
    g1, g2 = (lambda Y: CAR.B(Y)[:, 0]), (lambda Y: CAR.B(Y)[:, 1])
    b12 = _numeric_bracket(g1, g2, X)
    np.testing.assert_allclose(b12, [0, 0, -1 / (CAR.L * math.cos(0.3) ** 2), 0], atol=1e-7)
    b112 = _numeric_bracket(g1, lambda Y: _numeric_bracket(g1, g2, Y, 1e-5), X, 1e-4)
    np.testing.assert_allclose(b112, [-math.sin(0.8) / math.cos(0.3) ** 2, math.cos(0.8) / math.cos(0.3) ** 2, 0, 0],
                               atol=1e-5)
    assert np.linalg.matrix_rank(np.column_stack([g1(X), g2(X), b12, b112])) == 4
    assert c.rank_at({"theta": 0.8, "phi": 0.3, "L": 1.0}) == 4


def test_wheel_brackets_match_the_course_up_to_its_typo():
    w = controllability("wheel")
    names = {b.name: b.text for b in w.brackets}
    assert names["[g1, g2]"] == ["sin(theta)", "-cos(theta)", "0", "0"]
    assert names["[g1, [g1, g2]]"] == ["0", "0", "0", "0"]
    assert names["[g2, [g1, g2]]"] == ["cos(theta)", "sin(theta)", "0", "0"]     # printed "[b2, b2]" in the notes
    # the rolling constraint with the course's sign, ẋ·cos θ + ẏ·sin θ + r·ψ̇ = 0, and B(q) orthogonal to it
    assert w.constraints_text[3] == ["0", "r"] and w.constraints_annihilate_fields()


@pytest.mark.parametrize("model,vehicle,X", [("unicycle", UNI, [0.1, 0.2, 0.4]), ("car", CAR, [0.1, 0.2, 0.4, -0.3])])
def test_constraints_annihilate_the_fields_and_hold_along_a_motion(model, vehicle, X):
    c = controllability(model)
    assert c.constraints_annihilate_fields()
    # numerically, on a simulated motion: A(X)ᵀ·Ẋ ≈ 0 with Ẋ from finite differences of the states
    dt = 1e-3
    sim = simulate(vehicle, X, dt, 0.3, inputs=[[0.9, 0.7]])
    names = {"x": 0, "y": 1, "theta": 2, "phi": 3}
    A = c.constraints
    for k in (50, 150, 250):
        Xk = sim.states[k]
        subs = {s: (1.0 if s.name == "L" else Xk[names[s.name]]) for s in A.free_symbols}
        An = np.array(A.subs(subs).evalf(), dtype=float)
        Xd = (sim.states[k + 1] - sim.states[k - 1]) / (2 * dt)
        np.testing.assert_allclose(An.T @ Xd, 0.0, atol=1e-6)


def test_brockett_fails_and_tangent_linearisation_is_not_controllable():
    for model in ("unicycle", "car"):
        c = controllability(model)
        assert c.inputs_rank == 2 < c.dimension and not c.brockett_satisfied
        assert not c.tangent_linearization_controllable()
    # independently: at (X*, U = 0), ∂f/∂X = 0 and ∂f/∂U = B(X*), Kalman matrix [B, AB, A²B] has rank 2
    X = np.array([0.0, 0.0, 0.0])
    eps = 1e-6
    A = np.column_stack([(np.array(UNI.state_dot(X + e, [0, 0])) - np.array(UNI.state_dot(X - e, [0, 0]))) / (2 * eps)
                         for e in np.eye(3) * eps])
    B = UNI.B(X)
    assert np.linalg.matrix_rank(np.hstack([B, A @ B, A @ A @ B])) == 2


# --- controllers: every one brings its error below its stated tolerance ---------------------------------

CASES = [
    (UNI, {"kind": "path_following", "speed": 1.0}, {"kind": "line", "point": [0, 0], "heading": 0.3},
     [[0, 1, 0], [0, -2, 2.0], [3, 0.5, -2.5]], 30),
    (UNI, {"kind": "path_following", "speed": 1.0}, {"kind": "circle", "center": [0, 0], "radius": 2},
     [[0, 1, 0], [0, -3, 2.0], [3, 0.5, -2.5]], 30),
    (UNI, {"kind": "path_following", "speed": 1.0}, {"kind": "figure_eight", "size": 6},
     [[0, 1, 0], [0, -2, 2.0], [3, 0.5, -2.5]], 30),
    (UNI, {"kind": "tracking", "speed": 0.5, "point": [0.2, 0.0]}, {"kind": "circle", "center": [0, 0], "radius": 2},
     [[0, 1, 0], [0, -2, 2.0], [3, 0.5, -2.5]], 20),
    (UNI, {"kind": "tracking", "speed": 0.5, "point": [0.3, 0.1]}, {"kind": "figure_eight", "size": 6},
     [[0, 1, 0], [-1, -0.5, 0.5], [2, 2, 3.0]], 20),
    (UNI, {"kind": "posture", "goal": [1, 1, 0.5]}, None,
     [[0, 1, 0], [0, -2, 2.0], [3, 0.5, -2.5], [2, 1, 0.5], [-1, -1, -3], [1, 3, 3.1]], 30),
    (UNI, {"kind": "pure_pursuit", "speed": 0.5}, {"kind": "waypoints", "points": [[0, 0], [2, 0], [2, 2], [4, 3]]},
     [[0, 1, 0], [0, -2, 2.0], [3, 0.5, -2.5]], 40),
    (UNI, {"kind": "pure_pursuit", "speed": 0.5}, {"kind": "circle", "center": [0, 3], "radius": 3},
     [[0, 0.3, 0], [-1, -0.5, 0.5], [0.5, -0.5, -0.5]], 40),
    (CAR, {"kind": "path_following", "speed": 1.0}, {"kind": "line", "point": [0, 0], "heading": 0.3},
     [[0, 1, 0, 0], [0, -2, 2.0, 0.2], [3, 0.5, -2.5, 0]], 30),
    (CAR, {"kind": "path_following", "speed": 1.0}, {"kind": "circle", "center": [0, 0], "radius": 3},
     [[0, 1, 0, 0], [0, -2, 2.0, 0.2], [3, 0.5, -2.5, 0]], 30),
    (CAR, {"kind": "path_following", "speed": 1.0}, {"kind": "figure_eight", "size": 20},
     [[0, 0.3, 0, 0], [-1, -0.5, 0.5, 0], [0, 0, -0.5, 0.2]], 60),
    (CAR, {"kind": "tracking", "speed": 0.5, "point": [1.0, 0.0]}, {"kind": "circle", "center": [0, 0], "radius": 3},
     [[3, -1, 1.2, 0], [2.5, 0.5, 1.8, 0], [4, -0.5, 1.57, 0.3]], 40),
    (CAR, {"kind": "pure_pursuit", "speed": 0.5, "lookahead": 1.0},
     {"kind": "waypoints", "points": [[0, 0], [3, 0], [6, 2], [9, 2]]},
     [[0, 0.3, 0, 0], [-1, -0.5, 0.5, 0], [0, 0, -0.5, 0.2]], 40),
]


def _geometric_miss(kind: str, reference: dict | None, xy: np.ndarray) -> float | None:
    """Distance (m) of the controlled point from the reference: the line or circle followed, or the last
    waypoint; None where the controlled point is not the state's (x, y) (tracking, posture, figure-eight)."""
    if kind not in ("path_following", "pure_pursuit") or reference is None:
        return None
    if reference["kind"] == "line":
        h = reference["heading"]
        d = xy - np.asarray(reference["point"])
        return abs(d[0] * math.sin(h) - d[1] * math.cos(h))
    if reference["kind"] == "circle":
        return abs(np.hypot(*(xy - np.asarray(reference["center"]))) - reference["radius"])
    if reference["kind"] == "waypoints":
        return float(np.hypot(*(xy - np.asarray(reference["points"][-1]))))
    return None


@pytest.mark.parametrize("vehicle,spec,reference,starts,duration", CASES,
                         ids=[f"{c[0].model}-{c[1]['kind']}-{c[2]['kind'] if c[2] else 'goal'}" for c in CASES])
def test_controller_reaches_its_tolerance_from_several_starts(vehicle, spec, reference, starts, duration):
    for x0 in starts:
        sim = simulate_spec(vehicle, x0, 0.01, duration, controller={**spec, "reference": reference})
        final = {name: abs(values[-1]) for name, values in sim.errors.items()}
        assert sim.tolerance, "every controller states its tolerance"
        assert sim.converged, (x0, final, sim.tolerance)
        for name, tol in sim.tolerance.items():
            assert final[name] <= tol
        # the error really started above the tolerance: the controller did the work
        assert any(abs(sim.errors[name][0]) > tol for name, tol in sim.tolerance.items())
        # and the end state lies on the reference by its own geometry, not only by the controller's errors
        miss = _geometric_miss(spec["kind"], reference, sim.states[-1, :2])
        if miss is not None:
            assert miss <= next(iter(sim.tolerance.values())) + 1e-9, (x0, miss)
        if isinstance(vehicle, Car):
            assert np.abs(sim.states[:, 3]).max() <= vehicle.phi_max + 1e-15


def test_posture_goal_is_reached_in_position_and_heading_by_the_states_themselves():
    sim = simulate_spec(UNI, [-1, 2, -2.0], 0.01, 30, controller={"kind": "posture", "goal": [0.5, -0.5, 1.2]})
    assert np.hypot(*(sim.states[-1, :2] - [0.5, -0.5])) < 0.01
    assert abs(math.remainder(sim.states[-1, 2] - 1.2, 2 * math.pi)) < 0.02


def test_tracking_error_decays_exponentially_for_the_unicycle():
    k = 2.0
    sim = simulate_spec(UNI, [0.0, 0.5, 0.0], 1e-4, 1.5,
                        controller={"kind": "tracking", "speed": 0.5, "k": k, "point": [0.2, 0.0],
                                    "reference": {"kind": "line", "point": [0, 0], "heading": 0.0}})
    e = sim.errors["distance"]
    # ė = −k e, up to the O(dt) error of holding the command over each step
    np.testing.assert_allclose(e, e[0] * np.exp(-k * sim.t), rtol=1e-3)


def test_posture_refused_for_the_car_and_tracking_on_the_axle():
    with pytest.raises(ModelInputError) as e:
        simulate_spec(CAR, [0, 0, 0, 0], 0.01, 1.0, controller={"kind": "posture", "goal": [1, 1, 0]})
    assert e.value.field == "controller.kind"
    with pytest.raises(ModelInputError) as e:
        simulate_spec(UNI, [0, 0, 0], 0.01, 1.0, controller={
            "kind": "tracking", "speed": 1.0, "point": [0.0, 0.1], "reference": {"kind": "line"}})
    assert e.value.field == "controller.point"


# --- simulation bounds and input shapes -----------------------------------------------------------------

def test_simulation_bounds_and_shapes():
    with pytest.raises(ModelInputError) as e:
        simulate(UNI, [0, 0, 0], 1e-3, (MAX_SIMULATION_WORK // 3 + 1) * 1e-3, inputs=[[1, 0]])   # the work bound
    assert e.value.field == "duration"
    with pytest.raises(ModelInputError) as e:
        simulate(UNI, [0, 0, 0], 0.1, 1.0, inputs=[[1, 0]] * 3)
    assert e.value.field == "inputs"
    with pytest.raises(ModelInputError):
        simulate(CAR, [0, 0, 0, 0.7], 0.1, 1.0, inputs=[[1, 0]])
    sim = simulate(UNI, [0, 0, 0], 0.1, 1.0, inputs=[[1, 0]] * 10)
    assert sim.states.shape == (11, 3) and sim.inputs.shape == (11, 2) and sim.t[-1] == pytest.approx(1.0)


# --- steerable-wheel robot ------------------------------------------------------------------------------

WHEELS = [[0.3, 0.0], [-0.15, 0.26], [-0.15, -0.26], [0.0, 0.0]]


@pytest.mark.parametrize("theta,v,omega", [(0.0, 1.0, 0.0), (0.7, 0.5, 0.8), (4.0, 1.0, -1.0), (2.0, 0.0, 0.6)])
def test_steerable_wheels_roll_without_slipping(theta, v, omega):
    cmd = steerable_wheel_commands(WHEELS, theta, v, omega, radius=0.05)
    # rigid motion over a small dt, body starting at the origin with heading 0: V_C = v(cos θ, sin θ), rotation ω dt
    dt = 1e-6
    rho = np.array(WHEELS)

    def contacts(t):
        a = omega * t
        R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        centre = (v * np.array([math.cos(theta), math.sin(theta)]) * (math.sin(a) / omega if omega else t)
                  if not omega else v / omega * np.array([math.sin(theta + a) - math.sin(theta),
                                                          math.cos(theta) - math.cos(theta + a)]))
        return centre + rho @ R.T

    V = (contacts(dt) - contacts(-dt)) / (2 * dt)
    for i in range(len(WHEELS)):
        direction = np.array([math.cos(cmd.angles[i]), math.sin(cmd.angles[i])])
        lateral = -V[i, 0] * direction[1] + V[i, 1] * direction[0]
        assert abs(lateral) < 1e-8                                   # no sideways slip
        assert V[i] @ direction == pytest.approx(cmd.speeds[i], abs=1e-8)   # rolls at v_i
        assert cmd.spin_rates[i] == pytest.approx(cmd.speeds[i] / 0.05)
        assert 0.0 <= cmd.angles[i] < 2 * math.pi
    np.testing.assert_allclose(cmd.slip, 0.0, atol=1e-14)
    if omega:                                                        # every wheel axle passes through the ICR
        for i in range(len(WHEELS)):
            to_icr = cmd.icr - rho[i]
            assert abs(to_icr @ [math.cos(cmd.angles[i]), math.sin(cmd.angles[i])]) < 1e-12
    else:
        assert cmd.icr is None


def test_steerable_wheel_at_the_icr_stands_still():
    cmd = steerable_wheel_commands(WHEELS, 0.0, 0.0, 1.0)
    assert cmd.at_icr.tolist() == [False, False, False, True] and cmd.speeds[3] == 0.0
    np.testing.assert_allclose(cmd.icr, [0.0, 0.0])


@pytest.mark.parametrize("vehicle", [UNI, Car(L=1.0, phi_max=0.5, phi_dot_max=0.8)], ids=["unicycle", "car"])
def test_vectorised_open_loop_equals_step_by_step_rk4(vehicle):
    from server.models.mobile.simulation import rk4_step

    rng = np.random.default_rng(0)
    U = np.column_stack([rng.uniform(-1, 2, 500), rng.uniform(-3, 3, 500)])
    x0 = [0.1, 0.2, 0.3] + ([0.1] if isinstance(vehicle, Car) else [])
    sim = simulate(vehicle, x0, 0.01, 5.0, inputs=U)
    X, states = list(x0), [list(x0)]
    for u in U:
        if isinstance(vehicle, Car):
            u = (u[0], vehicle.steering_rate(X[3], u[1]))
        X = rk4_step(vehicle, X, u, 0.01)
        states.append(X)
    np.testing.assert_allclose(sim.states, states, atol=1e-12)


# --- regressions of the code review ------------------------------------------------------------------------------

@pytest.mark.parametrize("spec,field", [
    ({"kind": "figure_eight", "size": 1e-300}, "reference.size"),
    ({"kind": "circle", "radius": 1e-300}, "reference.radius"),
    ({"kind": "waypoints", "points": [[0, 0], [1e-9, 0]]}, "reference.points"),          # 1 nm long
    ({"kind": "waypoints", "points": [[0, 0], [1e300, 0]]}, "reference.points"),
])
def test_degenerate_or_huge_paths_are_refused_naming_the_field(spec, field):
    with pytest.raises(ModelInputError) as exc:
        make_path(spec)
    assert exc.value.field == field


def test_closed_polyline_with_repeated_end_and_vertex_headings_is_consistent():
    from server.models.mobile.paths import Polyline
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]], dtype=float)
    headings = np.array([0, math.pi / 2, math.pi, -math.pi / 2, 0])
    path = Polyline(square, closed=True, headings=headings, curvatures=np.zeros(5))
    assert path.length == pytest.approx(4.0)
    assert len(path.P) == 5 and np.allclose(path.P[-1], path.P[0])
    mid = path.at(3.5)                                       # halfway down the last side, heading between −π/2 and 0
    assert (mid.x, mid.y, mid.heading) == pytest.approx((0.0, 0.5, -math.pi / 4))


def test_circle_at_keeps_its_precision_for_large_arc_lengths():
    circle = make_path({"kind": "circle", "center": [1.0, 2.0], "radius": 0.5})
    far = circle.at(0.3 + 10_000 * circle.length)
    near = circle.at(0.3)
    assert (far.x, far.y) == pytest.approx((near.x, near.y), abs=1e-9)
    assert math.hypot(far.x - 1.0, far.y - 2.0) == pytest.approx(0.5)


@pytest.mark.parametrize("opts,field", [
    ({"speed": 1e6}, "controller.speed"), ({"speed": 1.0, "k": 1e300}, "controller.k"),
    ({"speed": 1.0, "s0": 1e300}, "controller.s0"), ({"speed": 1.0, "point": [1e-300, 0.0]}, "controller.point"),
])
def test_tracking_parameters_out_of_range_are_refused(opts, field):
    with pytest.raises(ModelInputError) as exc:
        make_controller(UNI, {"kind": "tracking", **opts}, make_path({"kind": "circle", "radius": 1.0}))
    assert exc.value.field == field


def test_point_velocity_overflow_is_refused_on_inputs():
    with pytest.raises(ModelInputError) as exc:
        kinematics(UNI, [0, 0, 0], {"v": 1e300, "omega": 1e300}, point=[1e300, 1e300])
    assert exc.value.field == "inputs"


def test_vanishing_omega_is_the_straight_line_limit():
    cmd = steerable_wheel_commands([[1.0, 0.0], [0.0, -2.0]], 0.4, 2.0, 1e-320)
    assert cmd.icr is None                                   # |v / ω| overflows: the ICR is at infinity
    np.testing.assert_allclose(cmd.speeds, 2.0)
    np.testing.assert_allclose(cmd.angles, 0.4)
    with pytest.raises(ModelInputError) as exc:
        steerable_wheel_commands([[1e300, 0.0]], 0.0, 1.0, 1e10)
    assert exc.value.field == "omega"


def test_rank_at_refuses_unknown_names_and_non_positive_lengths():
    with pytest.raises(ModelInputError) as exc:
        controllability("car").rank_at({"zzz": 1.0})
    assert exc.value.field == "state.zzz"
    with pytest.raises(ModelInputError) as exc:
        controllability("wheel").rank_at({"r": 0.0})
    assert exc.value.field == "state.r"
    assert controllability("car").rank_at({"theta": 0.2, "L": 2.0}) == 4


def test_brockett_consequence_and_constraints_text():
    c = controllability("car")
    assert c.constraints_text[2] == ["0", "L*cos(phi)"]
    assert "rank(g_1, …, g_m) = 2 < n = 4" in c.brockett_consequence and not c.brockett_satisfied
