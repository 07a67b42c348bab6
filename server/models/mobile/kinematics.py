"""Kinematic models of wheeled mobile robots (chapter 10), rolling without slipping on a flat ground.

World frame: x, y on the ground, z up; θ is the heading (angle from x to the robot's forward axis, rad).

- Unicycle / differential drive, state X = (x, y, θ) of the axle midpoint C, input U = (v, ω):
  Ẋ = B(X)·U with B = [[cos θ, 0], [sin θ, 0], [0, 1]]. Wheels of radius r at ±l along the axle
  (l = half the distance between the wheels); the right wheel is at (0, −l) in the robot frame, so
  r·ω_right = v + l·ω and r·ω_left = v − l·ω  ⇔  v = r(ω_right + ω_left)/2, ω = r(ω_right − ω_left)/(2l).
  (The course prints 1/l in both entries of the θ̇ row; the derivation gives ±r/(2l).)
- Car-like robot, state X = (x, y, θ, φ) of the rear-axle midpoint, input U = (u_1 = v, u_2 = φ̇):
  Ẋ = [[cos θ, 0], [sin θ, 0], [tan φ / L, 0], [0, 1]]·U with |φ| ≤ φ_max, r_min = L / tan φ_max.
  (The front-wheel midpoint at (L, 0) moves with body velocity (v, ω L), which must point along the
  steered wheel (cos φ, sin φ): ω = v tan φ / L.)
- A body point P = (p, q) in the robot frame: (ẋ_P, ẏ_P) = H(X)·(v, ω) with
  H = [[cos θ, −(p sin θ + q cos θ)], [sin θ, p cos θ − q sin θ]], det H = p: invertible iff p ≠ 0.
- Steerable-wheel robot (each wheel steers and turns): the body command (θ, v, ω), θ the direction of the
  centre's velocity in the robot frame, gives each wheel i at ρ_i = (a_i, b_i) the velocity
  V_i = v(cos θ, sin θ) + ω × ρ_i = (v cos θ − ω b_i, v sin θ + ω a_i); rolling without slipping needs the wheel's
  plane along V_i: angle θ_i = atan2(V_iy, V_ix), speed v_i = |V_i|.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from server.models.core.errors import ModelInputError, require_positive
from server.models.core.limits import MAX_MAGNITUDE

#: Below this speed (m/s) a wheel of the steerable robot is taken as standing at the instantaneous centre.
STANDSTILL_SPEED = 1e-12
#: Smallest length (m) of a reference path's size, radius, look-ahead or body-point offset: below it the path's
#: samples (and H(X)⁻¹, det H = p) lose their meaning in floating point.
MIN_LENGTH = 1e-6
#: Largest length or coordinate (m) of a reference path, goal, arc length s0 or body point.
MAX_LENGTH = MAX_MAGNITUDE
#: Largest controller speed (m/s).
MAX_SPEED = 1e3
#: Largest controller gain (1/s, 1/m or 1/m², by gain).
MAX_GAIN = 1e6


def wrap_angle(angle: float) -> float:
    """The angle brought into [−π, π[ (rad)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def check_positive(value: float, field: str, what: str = "the value", low: float = 0.0,
                   high: float = math.inf) -> float:
    """value as a float, or ModelInputError(field) unless finite, > 0 and within [low, high]."""
    value = require_positive(value, field, what)
    if value < low:
        raise ModelInputError(field, f"{what} must be at least {low:g}, got {value:g} (degenerate)")
    if value > high:
        raise ModelInputError(field, f"{what} must be at most {high:g}, got {value:g}")
    return value


def check_magnitude(values, field: str, what: str, high: float) -> None:
    """ModelInputError(field) unless every value (a number or a sequence) is finite with |value| ≤ high."""
    array = np.atleast_1d(np.asarray(values, dtype=float))
    if not np.isfinite(array).all() or (np.abs(array) > high).any():
        raise ModelInputError(field, f"{what} must be finite with magnitude at most {high:g}")


# --- input vector fields, written once for numbers (math) and symbols (sympy) ------------------------------

def unicycle_fields(theta, cos: Callable = math.cos, sin: Callable = math.sin) -> tuple:
    """Columns g (for v) and h (for ω) of B(X) of the unicycle, as rows of B: ((ẋ), (ẏ), (θ̇))."""
    return ((cos(theta), 0), (sin(theta), 0), (0, 1))


def car_fields(theta, phi, L, cos: Callable = math.cos, sin: Callable = math.sin,
               tan: Callable = math.tan) -> tuple:
    """Rows of B(X) of the car-like robot: columns g_1 (for u_1 = v) and g_2 (for u_2 = φ̇)."""
    return ((cos(theta), 0), (sin(theta), 0), (tan(phi) / L, 0), (0, 1))


def wheel_fields(theta, r, cos: Callable = math.cos, sin: Callable = math.sin) -> tuple:
    """Rows of B(q) of a single wheel rolling on the plane, q = (x, y, θ, ψ) with ψ the rolling angle about the
    wheel's axis (sin θ, −cos θ, 0), as the course takes it (ẋ + r·cos θ·ψ̇ = 0: rolling forward turns ψ down):
    b_1 for the forward speed v (ψ̇ = −v / r), b_2 for the steering rate θ̇."""
    return ((cos(theta), 0), (sin(theta), 0), (0, 1), (-1 / r, 0))


def _times(rows: tuple, u1: float, u2: float) -> tuple[float, ...]:
    return tuple(a * u1 + b * u2 for a, b in rows)


# --- the vehicles ---------------------------------------------------------------------------------------------

def drive_wheel_speeds(r: float, l: float, v: float, omega: float) -> tuple[float, float]:
    """(ω_right, ω_left) = ((v + l·ω)/r, (v − l·ω)/r), rad/s: two wheels of radius r (m) at ±l (m) from the
    axle midpoint, which moves at v (m/s) and turns at ω (rad/s)."""
    return (v + l * omega) / r, (v - l * omega) / r


@dataclass(frozen=True)
class Unicycle:
    """Differential-drive robot: wheel radius r (m), half-track l (m) — wheels at ±l from the axle midpoint C."""

    r: float
    l: float

    model = "unicycle"
    state_names = ("x", "y", "theta")
    input_names = ("v", "omega")

    def __post_init__(self) -> None:
        check_positive(self.r, "params.r", "the wheel radius r")
        check_positive(self.l, "params.l", "the half-track l")

    def B(self, X: Sequence[float] | np.ndarray) -> np.ndarray:
        """B(X), 3×2: Ẋ = B(X)·(v, ω)."""
        return np.array(unicycle_fields(X[2]), dtype=float)

    def state_dot(self, X: Sequence[float] | np.ndarray, U: Sequence[float]) -> tuple[float, ...]:
        """Ẋ = (ẋ, ẏ, θ̇) for U = (v [m/s], ω [rad/s])."""
        return _times(unicycle_fields(X[2]), U[0], U[1])

    def wheel_speeds(self, v: float, omega: float) -> tuple[float, float]:
        """(ω_right, ω_left), rad/s, of the wheels for the body speeds v (m/s), ω (rad/s)."""
        return drive_wheel_speeds(self.r, self.l, v, omega)

    def body_speeds(self, omega_right: float, omega_left: float) -> tuple[float, float]:
        """(v, ω) of the body for the wheel speeds ω_right, ω_left (rad/s)."""
        return (self.r * (omega_right + omega_left) / 2.0,
                self.r * (omega_right - omega_left) / (2.0 * self.l))

    def body_rates(self, X, U) -> tuple:
        """(v, ω) of the body for the input U = (v, ω) (one row, or arrays of rows)."""
        U = np.asarray(U, dtype=float)
        return U[..., 0], U[..., 1]


@dataclass(frozen=True)
class Car:
    """Car-like robot: wheelbase L (m), steering bound φ_max (rad, in ]0, π/2[), optional bound on |φ̇| (rad/s).

    Optional r (rear wheel radius, m) and l (rear half-track, m) give the rear wheel speeds (rad/s)."""

    L: float
    phi_max: float
    phi_dot_max: float | None = None
    r: float | None = None
    l: float | None = None

    model = "car"
    state_names = ("x", "y", "theta", "phi")
    input_names = ("v", "phi_dot")

    def __post_init__(self) -> None:
        check_positive(self.L, "params.L", "the wheelbase L")
        if not (math.isfinite(self.phi_max) and 0.0 < self.phi_max < math.pi / 2):
            raise ModelInputError("params.phi_max", f"φ_max must lie in ]0, π/2[ rad, got {self.phi_max}")
        if self.phi_dot_max is not None:
            check_positive(self.phi_dot_max, "params.phi_dot_max", "the steering-rate bound φ̇_max")
        if self.r is not None:
            check_positive(self.r, "params.r", "the wheel radius r")
        if self.l is not None:
            check_positive(self.l, "params.l", "the half-track l")

    @property
    def r_min(self) -> float:
        """Minimum turning radius of the rear-axle midpoint, r_min = L / tan φ_max (m)."""
        return self.L / math.tan(self.phi_max)

    def B(self, X: Sequence[float] | np.ndarray) -> np.ndarray:
        """B(X), 4×2: Ẋ = B(X)·(u_1, u_2)."""
        return np.array(car_fields(X[2], X[3], self.L), dtype=float)

    def steering_rate(self, phi: float, phi_dot: float) -> float:
        """The φ̇ the steering actually achieves: |φ̇| ≤ φ̇_max, and 0 when pushing past ±φ_max."""
        if self.phi_dot_max is not None:
            phi_dot = min(max(phi_dot, -self.phi_dot_max), self.phi_dot_max)
        if (phi >= self.phi_max and phi_dot > 0.0) or (phi <= -self.phi_max and phi_dot < 0.0):
            return 0.0
        return phi_dot

    def clamp_steering(self, phi):
        """φ (a number or an array) brought into [−φ_max, φ_max]."""
        if isinstance(phi, np.ndarray):
            return np.clip(phi, -self.phi_max, self.phi_max)
        return min(max(phi, -self.phi_max), self.phi_max)

    def state_dot(self, X: Sequence[float] | np.ndarray, U: Sequence[float]) -> tuple[float, ...]:
        """Ẋ = (ẋ, ẏ, θ̇, φ̇) for U = (v [m/s], φ̇ [rad/s]), φ taken within ±φ_max. The caller bounds φ̇ with
        ``steering_rate`` (``kinematics`` and ``simulate`` do) and keeps the integrated φ in bounds."""
        return _times(car_fields(X[2], self.clamp_steering(X[3]), self.L), U[0], U[1])

    def body_rates(self, X, U) -> tuple:
        """(v, ω) of the body for the input U = (v, φ̇): ω = θ̇ = v tan φ / L (rad/s); rows or arrays of rows."""
        X, U = np.asarray(X, dtype=float), np.asarray(U, dtype=float)
        v = U[..., 0]
        return v, v * car_fields(0.0, self.clamp_steering(X[..., 3]), self.L, tan=np.tan)[2][0]

    def wheel_speeds(self, v: float, omega: float) -> tuple[float, float] | None:
        """(ω_rear_right, ω_rear_left), rad/s, when r and l are known; None otherwise."""
        if self.r is None or self.l is None:
            return None
        return drive_wheel_speeds(self.r, self.l, v, omega)      # the rear axle turns as a differential drive


Vehicle = Unicycle | Car


def make_vehicle(model: str, params: dict) -> Vehicle:
    """The vehicle named ``model`` ("unicycle" or "car") with its parameters (raises ModelInputError)."""
    cls: type[Unicycle] | type[Car]
    if model == "unicycle":
        allowed, required = {"r", "l"}, ("r", "l")
        cls = Unicycle
    elif model == "car":
        allowed, required = {"L", "phi_max", "phi_dot_max", "r", "l"}, ("L", "phi_max")
        cls = Car
    else:
        raise ModelInputError("model", f"unknown model {model!r}: use 'unicycle' or 'car'")
    for name in params:
        if name not in allowed:
            raise ModelInputError(f"params.{name}", f"not a parameter of the {model} (use {sorted(allowed)})")
    for name in required:
        if params.get(name) is None:
            raise ModelInputError(f"params.{name}", f"the {model} needs {name}")
    values: dict[str, Any] = {k: (None if v is None else float(v)) for k, v in params.items()}
    return cls(**values)


def check_state(vehicle: Vehicle, X: Sequence[float] | np.ndarray, field: str = "state") -> np.ndarray:
    """X as a float array of the vehicle's dimension, finite, with |φ| ≤ φ_max for the car."""
    X = np.asarray(X, dtype=float)
    n = len(vehicle.state_names)
    if X.shape != (n,):
        raise ModelInputError(field, f"the {vehicle.model} state is [{', '.join(vehicle.state_names)}] ({n} values)")
    if not np.all(np.isfinite(X)):
        raise ModelInputError(field, "the state must be finite")
    if isinstance(vehicle, Car) and abs(X[3]) > vehicle.phi_max + 1e-12:
        raise ModelInputError(f"{field}[3]", f"|φ| = {abs(X[3]):.6g} rad exceeds φ_max = {vehicle.phi_max:.6g} rad")
    return X


# --- a body point and H(X) ----------------------------------------------------------------------------------

def point_position(X: Sequence[float] | np.ndarray, p: float, q: float) -> np.ndarray:
    """World position of the body point P = (p, q) given in the robot frame (m)."""
    c, s = math.cos(X[2]), math.sin(X[2])
    return np.array([X[0] + p * c - q * s, X[1] + p * s + q * c])


def H_matrix(theta: float, p: float, q: float) -> np.ndarray:
    """H(X), 2×2: (ẋ_P, ẏ_P) = H(X)·(v, ω) for the body point P = (p, q); det H = p."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -(p * s + q * c)], [s, p * c - q * s]])


def H_inverse(theta: float, p: float, q: float) -> np.ndarray:
    """H(X)⁻¹ (exists iff p ≠ 0; raises ModelInputError otherwise)."""
    if p == 0.0:
        raise ModelInputError("point", "p = 0: H(X) is singular (det H = p), choose a point off the wheel axle")
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[p * c - q * s, p * s + q * c], [-s, c]]) / p


# --- steerable-wheel robot ------------------------------------------------------------------------------------

@dataclass(frozen=True)
class WheelCommands:
    """Per wheel (robot frame): speed v_i ≥ 0 (m/s), steering angle θ_i ∈ [0, 2π[ (rad), the wheel velocity
    V_i (m/s), the spin rate v_i / radius (rad/s) when a radius is given, the lateral (slip) velocity of the
    command (m/s, zero when rolling without slipping); the instantaneous centre of rotation (None for a
    translation: ω = 0, or |v / ω| beyond the finite numbers)."""

    speeds: np.ndarray
    angles: np.ndarray
    velocities: np.ndarray
    spin_rates: np.ndarray | None
    slip: np.ndarray
    at_icr: np.ndarray
    icr: np.ndarray | None


def steerable_wheel_commands(wheels: Sequence[Sequence[float]], theta: float, v: float, omega: float,
                             radius: float | None = None) -> WheelCommands:
    """Wheel speeds and angles (v_i, θ_i) for the body command (θ, v, ω) of a robot whose wheels all steer.

    wheels: positions ρ_i = (a_i, b_i) of the wheels' contact points in the robot frame (m), centre at the origin;
    theta: direction of the centre's velocity in the robot frame (rad); v: its speed (m/s); omega: rad/s.
    A wheel standing at the instantaneous centre of rotation has speed 0 and keeps the angle θ (any angle rolls)."""
    rho = np.asarray(wheels, dtype=float)
    if rho.ndim != 2 or rho.shape[1] != 2 or len(rho) == 0:
        raise ModelInputError("wheels", "give each wheel's position [a_i, b_i] in the robot frame (m)")
    if radius is not None:
        check_positive(radius, "wheel_radius", "the wheel radius")
    with np.errstate(over="ignore", invalid="ignore"):
        vc = v * np.array([math.cos(theta), math.sin(theta)])
        spin = omega * np.column_stack([-rho[:, 1], rho[:, 0]])
        V = vc + spin
        speeds = np.hypot(V[:, 0], V[:, 1])
        at_icr = speeds <= STANDSTILL_SPEED
        angles = np.where(at_icr, theta, np.arctan2(V[:, 1], V[:, 0])) % (2.0 * math.pi)
        slip = -V[:, 0] * np.sin(angles) + V[:, 1] * np.cos(angles)
        # the centre is at distance |v / ω|; when that overflows (ω → 0) it is at infinity: a translation
        icr = None if omega == 0.0 else np.array([-vc[1] / omega, vc[0] / omega])
        spin_rates = None if radius is None else speeds / radius
    if icr is not None and not np.isfinite(icr).all():
        icr = None
    if not np.isfinite(spin).all():
        raise ModelInputError("omega", "ω·ρ_i is too large for finite wheel speeds")
    if not (np.isfinite(speeds).all() and np.isfinite(slip).all()):
        raise ModelInputError("v", "v and ω·ρ_i together are too large for finite wheel speeds")
    if spin_rates is not None and not np.isfinite(spin_rates).all():
        raise ModelInputError("wheel_radius", "the wheel radius is too small for finite spin rates")
    return WheelCommands(speeds=speeds, angles=angles, velocities=V,
                         spin_rates=spin_rates,
                         slip=slip, at_icr=at_icr, icr=icr)


# --- one question of the kinematic model --------------------------------------------------------------------

def body_input(vehicle: Vehicle, inputs: dict) -> tuple[float, float]:
    """U from {"wheel_speeds": [ω_right, ω_left]} or {"v", "omega"} (unicycle) or {"v", "phi_dot"} (car)."""
    given = {k for k, v in inputs.items() if v is not None}
    if isinstance(vehicle, Unicycle):
        if given == {"wheel_speeds"}:
            speeds = inputs["wheel_speeds"]
            if len(speeds) != 2:
                raise ModelInputError("inputs.wheel_speeds", "give [ω_right, ω_left] (rad/s)")
            return vehicle.body_speeds(float(speeds[0]), float(speeds[1]))
        if given == {"v", "omega"}:
            return float(inputs["v"]), float(inputs["omega"])
        raise ModelInputError("inputs", "the unicycle takes {wheel_speeds: [ω_right, ω_left]} or {v, omega}")
    if given == {"v", "phi_dot"}:
        return float(inputs["v"]), float(inputs["phi_dot"])
    raise ModelInputError("inputs", "the car takes {v, phi_dot} (u_1 = v in m/s, u_2 = φ̇ in rad/s)")


@dataclass(frozen=True)
class Kinematics:
    """Ẋ for a state and an input: U applied (φ̇ after the steering bounds for the car), (v, ω) of the body,
    the wheel speeds (rad/s) and B(X); with a body point, its position, velocity, H(X) and det H = p."""

    state_dot: np.ndarray
    U: tuple[float, float]
    v: float
    omega: float
    wheel_speeds: tuple[float, float] | None
    B: np.ndarray
    point_position: np.ndarray | None = None
    point_velocity: np.ndarray | None = None
    H: np.ndarray | None = None
    det_H: float | None = None

    @property
    def H_invertible(self) -> bool | None:
        """H(X) is invertible iff det H = p ≠ 0 (None without a point)."""
        return None if self.det_H is None else self.det_H != 0.0


def kinematics(vehicle: Vehicle, X: Sequence[float] | np.ndarray, inputs: dict,
               point: Sequence[float] | None = None) -> Kinematics:
    """The kinematic model Ẋ = B(X)·U at X for the given inputs, and optionally the velocity of P = (p, q).

    Examples:
        The unicycle of chapter 10 (wheels of r = 0.05 m at ±l = ±0.2 m) heading along y (θ = π/2), its wheels
        turning at ω_right = 12 and ω_left = 8 rad/s: v = r·(12 + 8)/2 = 0.5 m/s, ω = r·(12 − 8)/(2·l) = 0.5 rad/s,
        Ẋ = (v·cos θ, v·sin θ, ω). The point P = (p, q) = (0.1, 0) ahead of the axle moves at H(X)·(v, ω) with
        H = [[cos θ, −(p·sin θ + q·cos θ)], [sin θ, p·cos θ − q·sin θ]], det H = p:

        >>> robot = make_vehicle("unicycle", {"r": 0.05, "l": 0.2})
        >>> model = kinematics(robot, [0.0, 0.0, math.pi / 2], {"wheel_speeds": [12.0, 8.0]}, point=[0.1, 0.0])
        >>> round(model.v, 4), round(model.omega, 4), np.round(model.state_dot, 4) + 0.0
        (0.5, 0.5, array([0. , 0.5, 0.5]))
        >>> np.round(model.point_velocity, 4) + 0.0, model.det_H
        (array([-0.05,  0.5 ]), 0.1)
    """
    X = check_state(vehicle, X)
    U = body_input(vehicle, inputs)
    if isinstance(vehicle, Car):
        U = (U[0], vehicle.steering_rate(X[3], U[1]))
    v, omega = (float(x) for x in vehicle.body_rates(X, U))
    wheel_speeds = vehicle.wheel_speeds(v, omega)
    if not all(math.isfinite(x) for x in (*U, v, omega, *(wheel_speeds or ()))):
        raise ModelInputError("inputs", "the inputs are too large for finite speeds")
    extra = {}
    if point is not None:
        if len(point) != 2:
            raise ModelInputError("point", "the point P is [p, q] in the robot frame (m)")
        with np.errstate(over="ignore", invalid="ignore"):
            H = H_matrix(X[2], point[0], point[1])
            position = point_position(X, point[0], point[1])
            velocity = H @ np.array([v, omega])
        if not (np.isfinite(H).all() and np.isfinite(position).all()):
            raise ModelInputError("point", "the point P is too far from the robot for finite numbers")
        if not np.isfinite(velocity).all():
            raise ModelInputError("inputs", "the inputs are too large for a finite velocity of the point P")
        extra = {"point_position": position, "H": H, "det_H": float(point[0]), "point_velocity": velocity}
    return Kinematics(state_dot=np.array(vehicle.state_dot(X, U)), U=U, v=v, omega=omega,
                      wheel_speeds=wheel_speeds, B=vehicle.B(X), **extra)
