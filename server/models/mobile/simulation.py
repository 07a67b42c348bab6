"""Fixed-step simulation of a wheeled robot, from an input sequence or a controller.

Each step holds the input U_k on [t_k, t_k + dt) and integrates Ẋ = B(X)·U with one Runge-Kutta 4 step; the car's
steering is kept in [−φ_max, φ_max] (and |φ̇| ≤ φ̇_max when given). The run integrates at ``dt`` and returns every
k-th step (k = output_dt / dt; by default every step, or the fewest skipped that fit) and the last one: the work,
steps × state size, is bounded by ``limits.MAX_SIMULATION_WORK`` and the returned samples by
``limits.MAX_SIMULATION_SAMPLES``, both checked before any work. All arrays have one row per returned time
t_j = j·k·dt (and t_n = n·dt); the last input row is the command at the final state (not applied).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from server.models.core.errors import ModelInputError, require_positive
from server.models.core.limits import MAX_SIMULATION_SAMPLES, MAX_SIMULATION_WORK
from server.models.mobile.control import Controller, car_input, make_controller, reference_drawing
from server.models.mobile.kinematics import (
    MAX_GAIN,
    Car,
    Unicycle,
    Vehicle,
    car_fields,
    check_positive,
    check_state,
    unicycle_fields,
)
from server.models.mobile.paths import make_path

#: Default steering servo gain of the car under a controller, 1/s.
STEERING_GAIN = 10.0


@dataclass
class Simulation:
    """t (s, n+1), states (n+1 × nx), inputs U (n+1 × 2), wheel_speeds (rad/s, n+1 × 2, or None for a car without
    r and l), errors name → (n+1) array, with the controller's tolerance, whether the final errors meet it, the
    reference to draw (k × 2 points) and the reference vehicle's point over time (n+1 × 2) when tracking;
    ``steering_saturated`` counts the steps (all of them, returned or not) where the bounds cut φ̇; ``dt`` the
    integration step, ``output_dt`` the time between returned samples (a multiple of dt), ``steps`` integrated."""

    t: np.ndarray
    states: np.ndarray
    inputs: np.ndarray
    wheel_speeds: np.ndarray | None
    errors: dict[str, np.ndarray] = field(default_factory=dict)
    tolerance: dict[str, float] = field(default_factory=dict)
    converged: bool | None = None
    reference_path: np.ndarray | None = None
    reference_points: np.ndarray | None = None
    steering_saturated: int = 0
    dt: float = 0.0
    output_dt: float = 0.0
    steps: int = 0


def step_count(dt: float, duration: float, state_size: int = 4) -> int:
    """n = ⌈duration / dt⌉ steps (ModelInputError if not finite, not positive, or if n × ``state_size`` is over
    MAX_SIMULATION_WORK)."""
    require_positive(dt, "dt", "dt", "s")
    require_positive(duration, "duration", "the duration", "s")
    ratio = duration / dt
    if ratio * state_size > MAX_SIMULATION_WORK:
        raise ModelInputError("duration", f"duration / dt = {ratio:.0f} steps of {state_size} state values exceeds "
                              f"the work bound of {MAX_SIMULATION_WORK} (at most "
                              f"{MAX_SIMULATION_WORK // state_size} steps): raise dt or shorten the run")
    return max(1, math.ceil(ratio - 1e-9))


def output_stride(n: int, dt: float, output_dt: float | None) -> int:
    """k: every k-th of the n steps is returned (and the last). ``output_dt`` a multiple of dt (s), or None: every
    step when the n + 1 samples fit MAX_SIMULATION_SAMPLES, else the smallest k that fits."""
    if output_dt is None:
        return max(1, math.ceil(n / (MAX_SIMULATION_SAMPLES - 1)))
    require_positive(output_dt, "output_dt", "output_dt", "s")
    k = round(output_dt / dt)
    if k < 1 or abs(k * dt - output_dt) > 1e-9 * max(1.0, output_dt):
        raise ModelInputError("output_dt", f"output_dt = {output_dt:g} s is not a whole multiple of dt = {dt:g} s")
    samples = math.ceil(n / k) + 1
    if samples > MAX_SIMULATION_SAMPLES:
        raise ModelInputError("output_dt", f"output_dt = {output_dt:g} s returns {samples} samples, over "
                              f"{MAX_SIMULATION_SAMPLES}: use output_dt ≥ {math.ceil(n / (MAX_SIMULATION_SAMPLES - 1)) * dt:.6g} s")
    return k


def _kept(n: int, k: int) -> np.ndarray:
    """Indices 0, k, 2k, … of the n + 1 samples, and n."""
    idx = np.arange(0, n + 1, k)
    return idx if idx[-1] == n else np.append(idx, n)


def rk4_step(vehicle: Vehicle, X: Sequence[float], U: Sequence[float], dt: float) -> list[float]:
    """X(t + dt) for the input U held over the step (plain floats: this is the simulation's inner loop)."""
    f, h = vehicle.state_dot, dt / 2
    k1 = f(X, U)
    k2 = f([x + h * k for x, k in zip(X, k1)], U)
    k3 = f([x + h * k for x, k in zip(X, k2)], U)
    k4 = f([x + dt * k for x, k in zip(X, k3)], U)
    X = [x + dt / 6 * (a + 2 * b + 2 * c + d) for x, a, b, c, d in zip(X, k1, k2, k3, k4)]
    if isinstance(vehicle, Car):
        X[3] = vehicle.clamp_steering(X[3])
    return X


def _open_loop(vehicle: Vehicle, X0: list[float], U: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray, int]:
    """RK4 with held inputs, vectorised over the steps: (states (n+1 × nx), applied inputs (n × 2), saturations).

    θ̇ depends on U and φ only (and φ̇ = u_2 is held), so every RK4 stage of θ — hence of ẋ = v cos θ,
    ẏ = v sin θ — is known from the step's start; the same stages as ``rk4_step``, summed with cumulative sums."""
    n, h = len(U), dt / 2
    v = U[:, 0]
    saturated = 0
    if isinstance(vehicle, Car):
        phi, rate = np.empty(n + 1), np.empty(n)
        phi[0] = X0[3]
        for k in range(n):                       # the steering bounds: a cheap scalar recursion
            rate[k] = vehicle.steering_rate(phi[k], U[k, 1])
            phi[k + 1] = vehicle.clamp_steering(phi[k] + dt * rate[k])
        saturated = int(np.count_nonzero(rate != U[:, 1]))

        def theta_rate(ph: np.ndarray) -> np.ndarray:
            return v * car_fields(0.0, vehicle.clamp_steering(ph), vehicle.L, tan=np.tan)[2][0]

        k1 = theta_rate(phi[:-1])
        k2 = theta_rate(phi[:-1] + h * rate)
        k3, k4 = k2, theta_rate(phi[:-1] + dt * rate)
        applied = np.column_stack([v, rate])
    else:
        k1 = k2 = k3 = k4 = U[:, 1]
        applied = U
    theta = np.cumsum(np.concatenate([[X0[2]], dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)]))
    th = theta[:-1]
    stages = (th, th + h * k1, th + h * k2, th + dt * k3)
    rows = [unicycle_fields(s, np.cos, np.sin) for s in stages]           # ẋ, ẏ per unit v at each stage
    columns: list[np.ndarray] = []                                      # x(t_k), y(t_k)
    for axis in (0, 1):
        a, b, c, d = (v * r[axis][0] for r in rows)
        columns.append(np.cumsum(np.concatenate([[X0[axis]], dt / 6 * (a + 2 * b + 2 * c + d)])))
    states = np.column_stack([columns[0], columns[1], theta] + ([phi] if isinstance(vehicle, Car) else []))
    return states, applied, saturated


def _input_rows(vehicle: Vehicle, inputs: Sequence[Sequence[float]], n: int, inputs_as: str) -> np.ndarray:
    U = np.asarray(inputs, dtype=float)
    if U.ndim != 2 or U.shape[1] != 2:
        raise ModelInputError("inputs", "inputs are rows [u_1, u_2]: (v, ω), (v, φ̇) or wheel speeds")
    if len(U) not in (1, n):
        raise ModelInputError("inputs", f"give one row per step ({n}) or a single row, got {len(U)}")
    if not np.all(np.isfinite(U)):
        raise ModelInputError("inputs", "inputs must be finite")
    if inputs_as == "wheel_speeds":
        if not isinstance(vehicle, Unicycle):
            raise ModelInputError("inputs_as", "wheel speeds drive the unicycle only")
        U = np.array([vehicle.body_speeds(wr, wl) for wr, wl in U])
    elif inputs_as != "U":
        raise ModelInputError("inputs_as", f"use 'U' or 'wheel_speeds', got {inputs_as!r}")
    return np.repeat(U, n, axis=0) if len(U) == 1 else U


def _closed_loop(vehicle: Vehicle, controller: Controller, X: list[float], t: np.ndarray, dt: float,
                 steering_gain: float, states: np.ndarray, U_all: np.ndarray, wheels: np.ndarray,
                 errors: np.ndarray, refs: np.ndarray | None) -> int:
    """Step by step: the law reads X_k, its command is held over [t_k, t_k+1). Fills the arrays; returns how many
    samples had φ̇ cut by the steering bounds. Stops (NaN left in place) if the state leaves the finite numbers."""
    n = len(t) - 1
    saturated = 0
    for k in range(n + 1):
        states[k] = X
        (v, omega), errors[k] = controller.evaluate(t[k], X)
        U = car_input(vehicle, X, v, omega, steering_gain, dt) if isinstance(vehicle, Car) else (v, omega)
        if refs is not None:
            refs[k] = controller.reference_point(t[k])
        if isinstance(vehicle, Car):
            applied = vehicle.steering_rate(X[3], U[1])
            saturated += applied != U[1]
            U = (U[0], applied)
        U_all[k] = U
        speeds = vehicle.wheel_speeds(*vehicle.body_rates(X, U))
        wheels[k] = speeds if speeds is not None else np.nan
        if k < n:
            X = rk4_step(vehicle, X, U, dt)
            if not math.isfinite(sum(X)):
                states[k + 1:] = np.nan
                break
    return saturated


def simulate(vehicle: Vehicle, x0: Sequence[float], dt: float, duration: float,
             inputs: Sequence[Sequence[float]] | None = None, controller: Controller | None = None,
             inputs_as: str = "U", steering_gain: float = STEERING_GAIN, output_dt: float | None = None) -> Simulation:
    """Simulate ``vehicle`` from x0 over ``duration`` (s) with step dt (s), from ``inputs`` (rows of U, or of
    wheel speeds [ω_right, ω_left] with inputs_as="wheel_speeds") or from a ``controller``; the samples are
    returned every ``output_dt`` (s, a multiple of dt; see :func:`output_stride`).

    Examples:
        The unicycle of chapter 10 driven at v = 0.5 m/s, ω = π/4 rad/s for 2 s from X = (0, 0, 0): a quarter of
        the circle of radius v/ω = 2/π m, ending at (2/π, 2/π, π/2); the right wheel turns at
        (v + l·ω)/r = 13.1416 rad/s, the left one at (v − l·ω)/r = 6.8584 rad/s:

        >>> from server.models.mobile.kinematics import make_vehicle
        >>> robot = make_vehicle("unicycle", {"r": 0.05, "l": 0.2})
        >>> run = simulate(robot, [0.0, 0.0, 0.0], dt=0.01, duration=2.0, inputs=[[0.5, math.pi / 4]])
        >>> len(run.t), np.round(run.states[-1], 4) + 0.0
        (201, array([0.6366, 0.6366, 1.5708]))
        >>> np.round(run.wheel_speeds[0], 4) + 0.0
        array([13.1416,  6.8584])
    """
    X = check_state(vehicle, x0, "x0").tolist()
    n = step_count(dt, duration, len(X))
    k = output_stride(n, dt, output_dt)
    if (inputs is None) == (controller is None):
        raise ModelInputError("inputs", "give either inputs or a controller")
    rows = None if inputs is None else _input_rows(vehicle, inputs, n, inputs_as)
    t = np.arange(n + 1) * dt
    if controller is None:
        assert rows is not None      # exactly one of inputs and controller is given (checked above)
        with np.errstate(over="ignore", invalid="ignore"):
            states, applied, saturated = _open_loop(vehicle, X, rows, dt)
            U_all = np.vstack([applied, applied[-1:]])
            if isinstance(vehicle, Car):       # the last row: the command at the final state, bounds applied
                U_all[-1, 1] = vehicle.steering_rate(states[-1, 3], rows[-1, 1])
            speeds = vehicle.wheel_speeds(*vehicle.body_rates(states, U_all))
        wheels = None if speeds is None else np.column_stack(speeds)
        if not (np.isfinite(states).all() and np.isfinite(U_all).all() and (wheels is None or np.isfinite(wheels).all())):
            raise ModelInputError("inputs", "the simulation left the range of finite numbers: reduce the inputs or dt")
        keep = _kept(n, k)
        return Simulation(t=t[keep], states=states[keep], inputs=U_all[keep],
                          wheel_speeds=None if wheels is None else wheels[keep], steering_saturated=saturated,
                          dt=dt, output_dt=k * dt, steps=n)
    states = np.full((n + 1, len(X)), np.nan)
    U_all = np.full((n + 1, 2), np.nan)
    wheels = np.full((n + 1, 2), np.nan)
    errors = np.full((n + 1, len(controller.error_names)), np.nan)
    refs = np.full((n + 1, 2), np.nan) if controller.reference_point(0.0) is not None else None
    saturated = 0
    try:
        with np.errstate(over="ignore", invalid="ignore"):
            saturated = _closed_loop(vehicle, controller, X, t, dt, steering_gain, states, U_all, wheels, errors, refs)
    except (ValueError, OverflowError, ZeroDivisionError):     # math on a state that left the finite numbers
        states[-1] = np.nan
    has_wheels = vehicle.wheel_speeds(1.0, 0.0) is not None
    if not (np.isfinite(states).all() and np.isfinite(U_all).all() and np.isfinite(errors).all()
            and (not has_wheels or np.isfinite(wheels).all()) and (refs is None or np.isfinite(refs).all())):
        raise ModelInputError("controller", "the simulation left the range of finite numbers: reduce the gains, "
                                            "the speed or dt")
    keep = _kept(n, k)
    errors_by_name = {name: errors[keep, i] for i, name in enumerate(controller.error_names)}
    tolerance = dict(controller.tolerance)
    return Simulation(t=t[keep], states=states[keep], inputs=U_all[keep], wheel_speeds=wheels[keep] if has_wheels else None,
                      errors=errors_by_name, tolerance=tolerance,
                      converged=all(abs(errors_by_name[name][-1]) <= tol for name, tol in tolerance.items()),
                      reference_path=reference_drawing(controller, x0),
                      reference_points=None if refs is None else refs[keep],
                      steering_saturated=int(saturated), dt=dt, output_dt=k * dt, steps=n)


def simulate_spec(vehicle: Vehicle, x0: Sequence[float], dt: float, duration: float,
                  inputs: Sequence[Sequence[float]] | None = None, controller: dict | None = None,
                  inputs_as: str = "U", output_dt: float | None = None) -> Simulation:
    """``simulate`` with the controller given by its description {kind, reference: {kind, …}, speed, gains…,
    steering_gain} (the REST body and the lab's widgets)."""
    output_stride(step_count(dt, duration, len(vehicle.state_names)), dt, output_dt)
    law = None
    if controller is not None:
        reference = controller.get("reference")
        try:
            path = make_path(reference) if reference else None
        except ModelInputError as exc:
            raise ModelInputError(f"controller.{exc.field}", exc.reason) from exc
        law = make_controller(vehicle, controller, path)
    gain = (controller or {}).get("steering_gain") or STEERING_GAIN
    check_positive(gain, "controller.steering_gain", "the steering gain k_s (1/s)", high=MAX_GAIN)
    return simulate(vehicle, x0, dt, duration, inputs=inputs, controller=law, inputs_as=inputs_as, steering_gain=gain,
                    output_dt=output_dt)
