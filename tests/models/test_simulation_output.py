"""Issue 17, part 3: simulations integrate at dt and return every k-th step; the bounds are on the returned
samples and on the work (steps × state size), so a 50 s car circle at dt = 1 ms is answered. The circle is
checked against its closed form: from (0, 0, 0, φ) at speed v, θ = v·tan φ·t / L and the point runs on the
circle of centre (0, R), R = L / tan φ: x = R sin θ, y = R (1 − cos θ)."""
import math

import numpy as np
import pytest

from server.models.arm import dynamics
from server.models.core.errors import ModelInputError
from server.models.core.limits import MAX_SIMULATION_SAMPLES, MAX_SIMULATION_WORK
from server.models.mobile.kinematics import make_vehicle
from server.models.mobile.simulation import simulate
from server.models.presets import load_preset

L, PHI, V = 1.0, 0.1, 1.0
R = L / math.tan(PHI)
LAP = 2 * math.pi * R / V           # 62.8 s: 62 832 steps at 1 ms, more than the old 20 000-step bound


def test_a_car_circle_at_one_millisecond_is_answered():
    car = make_vehicle("car", {"L": L, "phi_max": 0.5})
    run = simulate(car, [0.0, 0.0, 0.0, PHI], dt=1e-3, duration=LAP, inputs=[[V, 0.0]])
    assert run.steps == math.ceil(LAP / 1e-3 - 1e-9) and run.dt == 1e-3
    assert len(run.t) <= MAX_SIMULATION_SAMPLES and run.output_dt == pytest.approx(4e-3)   # the smallest k that fits
    theta = V * math.tan(PHI) * run.t / L
    np.testing.assert_allclose(run.states[:, 2], theta, atol=1e-9)
    np.testing.assert_allclose(run.states[:, 0], R * np.sin(theta), atol=1e-8)
    np.testing.assert_allclose(run.states[:, 1], R * (1 - np.cos(theta)), atol=1e-8)
    assert run.t[-1] == pytest.approx(run.steps * 1e-3)


def test_output_dt_returns_the_samples_of_the_full_run():
    uni = make_vehicle("unicycle", {"r": 0.05, "l": 0.2})
    every = simulate(uni, [0.0, 0.0, 0.0], dt=0.01, duration=2.05, inputs=[[0.5, 0.7]])
    some = simulate(uni, [0.0, 0.0, 0.0], dt=0.01, duration=2.05, inputs=[[0.5, 0.7]], output_dt=0.1)
    assert some.output_dt == pytest.approx(0.1) and len(some.t) == 22          # 0, 0.1, …, 2.0 and 2.05
    idx = list(range(0, 206, 10)) + [205]
    np.testing.assert_allclose(some.t, every.t[idx])
    np.testing.assert_allclose(some.states, every.states[idx], atol=1e-14)
    np.testing.assert_allclose(some.wheel_speeds, every.wheel_speeds[idx], atol=1e-14)


def test_a_controller_run_is_sampled_the_same_way():
    uni = make_vehicle("unicycle", {"r": 0.05, "l": 0.2})
    from server.models.mobile.simulation import simulate_spec
    spec = {"kind": "posture", "goal": [1.0, 1.0, 0.5]}
    every = simulate_spec(uni, [0.0, 0.0, 0.0], 0.01, 3.0, controller=spec)
    some = simulate_spec(uni, [0.0, 0.0, 0.0], 0.01, 3.0, controller=spec, output_dt=0.05)
    np.testing.assert_allclose(some.states, every.states[::5], atol=1e-14)
    for name, values in some.errors.items():
        np.testing.assert_allclose(values, every.errors[name][::5], atol=1e-14)
    assert some.converged == every.converged


def test_the_bounds_are_on_the_work_and_on_the_returned_samples():
    uni = make_vehicle("unicycle", {"r": 0.05, "l": 0.2})
    with pytest.raises(ModelInputError) as e:                      # 3 state values per step
        simulate(uni, [0, 0, 0], 1e-3, (MAX_SIMULATION_WORK // 3 + 2) * 1e-3, inputs=[[1, 0]])
    assert e.value.field == "duration" and "work" in e.value.reason
    with pytest.raises(ModelInputError) as e:
        simulate(uni, [0, 0, 0], 1e-3, 100.0, inputs=[[1, 0]], output_dt=1e-3)
    assert e.value.field == "output_dt" and str(MAX_SIMULATION_SAMPLES) in e.value.reason
    with pytest.raises(ModelInputError) as e:
        simulate(uni, [0, 0, 0], 0.01, 1.0, inputs=[[1, 0]], output_dt=0.015)
    assert e.value.field == "output_dt" and "multiple" in e.value.reason


def test_dynamics_returns_every_kth_step_of_the_same_integration():
    robot = load_preset("planar_2r")
    every = dynamics.simulate(robot, [0.5, 0.0], [0.0, 0.0], 0.5, 1e-3)
    some = dynamics.simulate(robot, [0.5, 0.0], [0.0, 0.0], 0.5, 1e-3, output_dt=0.01)
    assert len(every.t) == 501 and len(some.t) == 51 and some.output_dt == pytest.approx(0.01) and some.steps == 500
    np.testing.assert_allclose(some.t, every.t[::10])
    np.testing.assert_allclose(some.q, every.q[::10], atol=1e-13)
    np.testing.assert_allclose(some.energy, every.energy[::10], atol=1e-12)


def test_dynamics_long_runs_are_bounded_by_the_work():
    robot = load_preset("planar_2r")               # 4 state values per step
    run = dynamics.simulate(robot, [0.5, 0.0], [0.0, 0.0], 30.0, 1e-3)          # 30 000 steps: over the old bound
    assert run.steps == 30_000 and len(run.t) <= MAX_SIMULATION_SAMPLES and run.t[-1] == pytest.approx(30.0)
    # without torque nor friction ... the robot has friction: its energy only decreases (checked loosely)
    assert run.energy[-1] <= run.energy[0] + 1e-6
    with pytest.raises(ModelInputError) as e:
        dynamics.simulate(robot, [0.5, 0.0], [0.0, 0.0], 200.0, 1e-3)
    assert e.value.field == "dt" and "work" in e.value.reason
