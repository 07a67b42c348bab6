"""Feedback laws for wheeled robots (chapter 10, "Exemples de contrôle"). Each law computes the body command
(v, ω) of the unicycle; the car turns it into a steering command (``car_input``).

- Path following (``PathFollowing``): robot point C on a path at a given speed v. With d the signed lateral
  distance (> 0 on the left), θ_e = θ − ψ the heading error and κ the path's curvature:
  ḋ = v sin θ_e,  θ̇_e = ω − v κ cos θ_e / (1 − κ d).  The law
  ω = v κ cos θ_e / (1 − κ d) − k_d v d sin θ_e / θ_e − k_θ |v| θ_e
  gives V = k_d d²/2 + θ_e²/2 the derivative V̇ = −k_θ |v| θ_e² ≤ 0 (k_d in 1/m², k_θ in 1/m).
- Trajectory tracking (``Tracking``) of a reference vehicle moving along a path at speed v_r, through a body point
  P = (p, q), p ≠ 0: Ṗ = H(X)·U, so U = H(X)⁻¹·(Ṗ_r + k (P_r − P)) gives ė = −k e for e = P_r − P.
- Posture stabilisation (``Posture``), unicycle: no continuous static feedback exists (Brockett's condition fails,
  m = 2 < n = 3), so the law is discontinuous at the goal. In the goal frame, ρ = distance to the goal,
  ψ = direction from the robot to the goal, α = ψ − θ:  ρ̇ = −v cos α,  α̇ = −ω + v sin α / ρ,  ψ̇ = v sin α / ρ.
  v = γ ρ cos α,  ω = k α + γ (cos α sin α / α)(α + h ψ)  give V = (ρ² + α² + h ψ²)/2 the derivative
  V̇ = −γ ρ² cos² α − k α² ≤ 0 (γ, k in 1/s, h > 0); scaling (v, ω) by one factor ≤ 1 (speed bound) keeps V̇ ≤ 0.
  Near the goal ρ̇ ≈ −γ ρ while (α, ψ) obey s² + k s + γ² h = 0: the defaults γ = 1, k = h = 4 give a double
  root −2, so the heading settles faster than the distance.
- The car realises (v, ω) with φ = atan(L ω / v) within ±φ_max: the laws hold while the reference's curvature
  stays under 1 / r_min and the start is not too far; otherwise the run reports ``converged: false``.
- Pure pursuit (``PurePursuit``) along waypoints: aim at the path point a look-ahead arc length L_d beyond the
  projection; the circle through the robot tangent to its heading and through that point (at distance ℓ, seen at
  angle α in the robot frame) has curvature κ = 2 sin α / ℓ, so ω = v κ (car: φ = atan(L κ)).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from server.models.core.errors import ModelInputError
from server.models.mobile.kinematics import (
    MAX_GAIN,
    MAX_LENGTH,
    MAX_SPEED,
    MIN_LENGTH,
    Car,
    H_inverse,
    Vehicle,
    check_magnitude,
    check_positive,
    point_position,
    wrap_angle,
)
from server.models.mobile.paths import Line, Path, PathPoint, sample_path

#: Speed (m/s) under which the car keeps its steering angle (φ = atan(L ω / v) is undefined at v = 0).
CAR_STANDSTILL = 1e-6
#: Distance to the goal (m) under which the posture law stops (the law is undefined at ρ = 0).
POSTURE_STOP = 1e-4


def sinc(x: float) -> float:
    """sin x / x, with its limit 1 at 0."""
    return 1.0 - x * x / 6.0 if abs(x) < 1e-4 else math.sin(x) / x


def car_input(car: Car, X: Sequence[float], v: float, omega: float, steering_gain: float, dt: float) -> tuple[float, float]:
    """(u_1, u_2) = (v, φ̇) of the car realising the body command (v, ω) as well as its steering allows:
    φ_d = atan(L ω / v) clamped to ±φ_max, reached by φ̇ = k_s (φ_d − φ) with k_s ≤ 1/dt (no overshoot)."""
    phi = X[3]
    phi_d = phi if abs(v) < CAR_STANDSTILL else car.clamp_steering(math.atan(car.L * omega / v))
    return v, min(steering_gain, 1.0 / dt) * (phi_d - phi)


Command = tuple[float, float]


def check_gain(value: float, name: str) -> None:
    """ModelInputError(controller.<name>) unless the gain is finite, > 0 and ≤ MAX_GAIN."""
    check_positive(value, f"controller.{name}", f"the gain {name}", high=MAX_GAIN)


def check_speed(value: float, name: str = "speed") -> None:
    """ModelInputError(controller.<name>) unless the speed (m/s, signed) is finite with |v| ≤ MAX_SPEED."""
    check_magnitude(value, f"controller.{name}", f"the {name} (m/s)", MAX_SPEED)


@dataclass
class PathFollowing:
    """Follow ``path`` with the axle midpoint at speed v (m/s); errors (d [m], θ_e [rad])."""

    path: Path
    speed: float
    k_d: float = 1.0
    k_theta: float = 2.0
    kind = "path_following"
    error_names = ("lateral", "heading")
    tolerance = {"lateral": 0.01, "heading": 0.02}
    _s: float | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        check_speed(self.speed)
        check_gain(self.k_d, "k_d")
        check_gain(self.k_theta, "k_theta")

    def evaluate(self, t: float, X: Sequence[float]) -> tuple[Command, tuple[float, ...]]:
        """The command (v, ω) at time t (s) and state X, and the errors (d, θ_e)."""
        proj = self.path.project(X[:2], self._s)
        self._s = proj.point.s
        d, th, kappa = proj.lateral, wrap_angle(X[2] - proj.point.heading), proj.point.curvature
        v = self.speed
        ratio = kappa * math.cos(th) / max(1.0 - kappa * d, 0.1)
        return (v, v * ratio - self.k_d * v * d * sinc(th) - self.k_theta * abs(v) * th), (d, th)

    def reference_point(self, t: float) -> None:
        return None


@dataclass
class Tracking:
    """Track a reference vehicle running along ``path`` at speed v_r (m/s) from arc length s0, through the body
    point P = (p, q) (m, p ≠ 0) with gain k (1/s); errors e = P_r − P (m) and |e|."""

    path: Path
    speed: float
    point: tuple[float, float] = (0.2, 0.0)
    k: float = 1.0
    s0: float = 0.0
    kind = "tracking"
    error_names = ("e_x", "e_y", "distance")
    tolerance = {"distance": 0.01}

    def __post_init__(self) -> None:
        check_speed(self.speed)
        check_magnitude(self.point, "controller.point", "the point P = (p, q) (m)", MAX_LENGTH)
        if self.point[0] == 0.0:
            raise ModelInputError("controller.point", "p = 0: H(X) is singular (det H = p); take p ≠ 0")
        if abs(self.point[0]) < MIN_LENGTH:
            raise ModelInputError("controller.point", f"|p| = {abs(self.point[0]):g} m < {MIN_LENGTH:g} m: H(X) is "
                                                      "nearly singular (det H = p)")
        check_gain(self.k, "k")
        check_magnitude(self.s0, "controller.s0", "the start arc length s0 (m)", MAX_LENGTH)

    def reference_point(self, t: float) -> tuple[float, float]:
        """Position (m) of the reference vehicle's point P_r at time t (s)."""
        ref = self.path.at(self.s0 + self.speed * t)
        return ref.x, ref.y

    def evaluate(self, t: float, X: Sequence[float]) -> tuple[Command, tuple[float, ...]]:
        """U = H(X)⁻¹·(Ṗ_r + k e) and the errors (e_x, e_y, |e|)."""
        ref = self.path.at(self.s0 + self.speed * t)
        e = np.array([ref.x, ref.y]) - point_position(X, *self.point)
        velocity = self.speed * np.array([math.cos(ref.heading), math.sin(ref.heading)])
        v, omega = H_inverse(X[2], *self.point) @ (velocity + self.k * e)
        return (float(v), float(omega)), (float(e[0]), float(e[1]), math.hypot(e[0], e[1]))


@dataclass
class Posture:
    """Bring the unicycle to the goal posture (x_g, y_g, θ_g) (m, rad); gains γ, k (1/s), h; optional speed bound
    v_max (m/s). Errors: distance ρ (m), heading error θ − θ_g (rad)."""

    goal: tuple[float, float, float]
    gamma: float = 1.0
    k: float = 4.0
    h: float = 4.0
    v_max: float | None = None
    kind = "posture"
    error_names = ("distance", "heading")
    tolerance = {"distance": 0.01, "heading": 0.02}

    def __post_init__(self) -> None:
        check_magnitude(self.goal[:2], "controller.goal", "the goal's position (m)", MAX_LENGTH)
        check_magnitude(self.goal[2], "controller.goal", "the goal's heading (rad)", math.inf)
        for name in ("gamma", "k", "h"):
            check_gain(getattr(self, name), name)
        if self.v_max is not None:
            check_positive(self.v_max, "controller.v_max", "the speed bound v_max (m/s)", high=MAX_SPEED)

    def evaluate(self, t: float, X: Sequence[float]) -> tuple[Command, tuple[float, ...]]:
        """The polar-coordinate law in the goal frame, and the errors (ρ, θ − θ_g)."""
        xg, yg, thg = self.goal
        c, s = math.cos(thg), math.sin(thg)
        dx, dy = X[0] - xg, X[1] - yg
        x, y = c * dx + s * dy, -s * dx + c * dy
        th = wrap_angle(X[2] - thg)
        rho = math.hypot(x, y)
        if rho < POSTURE_STOP:
            return (0.0, 0.0), (rho, th)
        psi = math.atan2(-y, -x)
        alpha = wrap_angle(psi - th)
        v = self.gamma * rho * math.cos(alpha)
        omega = self.k * alpha + self.gamma * math.cos(alpha) * sinc(alpha) * (alpha + self.h * psi)
        if self.v_max is not None and abs(v) > self.v_max:
            scale = self.v_max / abs(v)
            v, omega = v * scale, omega * scale
        return (v, omega), (rho, th)

    def reference_point(self, t: float) -> None:
        return None


@dataclass
class PurePursuit:
    """Pure pursuit along ``path`` at speed v (m/s) with look-ahead L_d (m); on an open path it slows down near the
    last point and stops within ``goal_tolerance`` (m). Errors: cross-track distance (m), distance to the end (m,
    open paths only)."""

    path: Path
    speed: float
    lookahead: float = 0.5
    goal_tolerance: float = 0.05
    kind = "pure_pursuit"
    _s: float | None = field(default=None, repr=False)
    _arrived: bool = field(default=False, repr=False)
    _end: PathPoint | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        check_speed(self.speed)
        check_positive(self.lookahead, "controller.lookahead", "the look-ahead L_d (m)", MIN_LENGTH, MAX_LENGTH)
        check_positive(self.goal_tolerance, "controller.goal_tolerance", "the goal tolerance (m)", high=MAX_LENGTH)
        if isinstance(self.path, Line):
            raise ModelInputError("controller.reference", "pure pursuit follows waypoints, a circle or a figure-eight")

    @property
    def error_names(self) -> tuple[str, ...]:
        return ("cross_track",) if self.path.closed else ("cross_track", "distance_to_goal")

    @property
    def tolerance(self) -> dict[str, float]:
        return {"cross_track": 2 * self.goal_tolerance} if self.path.closed else {"distance_to_goal": self.goal_tolerance}

    def evaluate(self, t: float, X: Sequence[float]) -> tuple[Command, tuple[float, ...]]:
        """(v, ω = v·2 sin α / ℓ) toward the look-ahead point, and the errors."""
        proj = self.path.project(X[:2], self._s)
        self._s = proj.point.s
        if self.path.closed:
            errors: tuple[float, ...] = (abs(proj.lateral),)
            remaining = math.inf
        else:
            end = self._end or self.path.at(self.path.length)
            self._end = end
            remaining = math.hypot(end.x - X[0], end.y - X[1])
            errors = (abs(proj.lateral), remaining)
            self._arrived = self._arrived or remaining <= self.goal_tolerance
        if self._arrived:
            return (0.0, 0.0), errors
        s_goal = proj.point.s + self.lookahead
        if not self.path.closed:
            s_goal = min(s_goal, self.path.length)
        target = self.path.at(s_goal)
        dx, dy = target.x - X[0], target.y - X[1]
        ell = math.hypot(dx, dy)
        if ell < 1e-12:                      # path shorter than the look-ahead: nothing ahead to aim at
            return (0.0, 0.0), errors
        alpha = wrap_angle(math.atan2(dy, dx) - X[2])
        v = self.speed
        if not self.path.closed and self.path.length - proj.point.s < self.lookahead:
            v *= min(1.0, remaining / self.lookahead)
        return (v, v * 2.0 * math.sin(alpha) / ell), errors

    def reference_point(self, t: float) -> None:
        return None


Controller = PathFollowing | Tracking | Posture | PurePursuit
KINDS = ("path_following", "tracking", "posture", "pure_pursuit")


def reference_drawing(controller: Controller, x0: Sequence[float]) -> np.ndarray:
    """Points (m, k×2) of the controller's reference path, or the goal's position for posture."""
    if isinstance(controller, Posture):
        return np.array([controller.goal[:2]], dtype=float)
    return sample_path(controller.path, x0[:2])


def make_controller(vehicle: Vehicle, spec: dict, path: Path | None) -> Controller:
    """A controller from its description {kind, speed, gains…} (path built by the caller from spec["reference"])."""
    kind = spec.get("kind")
    if kind not in KINDS:
        raise ModelInputError("controller.kind", f"unknown controller {kind!r}: use one of {list(KINDS)}")
    allowed = {"kind", "reference", "speed", "steering_gain"} | {
        "path_following": {"k_d", "k_theta"}, "tracking": {"point", "k", "s0"},
        "posture": {"goal", "gamma", "k", "h", "v_max"}, "pure_pursuit": {"lookahead", "goal_tolerance"}}[kind]
    extra = [name for name, value in spec.items() if name not in allowed and value is not None]
    if extra:
        raise ModelInputError(f"controller.{extra[0]}", f"not an option of the {kind} controller ({sorted(allowed)})")
    opts = {k: v for k, v in spec.items() if k not in ("kind", "reference", "steering_gain") and v is not None}
    if kind == "posture":
        if isinstance(vehicle, Car):
            raise ModelInputError("controller.kind", "posture stabilisation is implemented for the unicycle only "
                                  "(the car's bounded steering breaks the law's Lyapunov argument near the goal)")
        if "goal" not in opts or len(opts["goal"]) != 3:
            raise ModelInputError("controller.goal", "posture needs a goal [x, y, θ] (m, rad)")
        opts.pop("speed", None)
        x, y, theta = (float(g) for g in opts.pop("goal"))
        return Posture(goal=(x, y, theta), **opts)
    if path is None:
        raise ModelInputError("controller.reference", f"the {kind} controller needs a reference path")
    if "speed" not in opts:
        raise ModelInputError("controller.speed", f"the {kind} controller needs a speed (m/s)")
    if kind == "path_following":
        return PathFollowing(path=path, **opts)
    if kind == "tracking":
        if "point" in opts:
            if len(opts["point"]) != 2:
                raise ModelInputError("controller.point", "the point P is [p, q] in the robot frame (m)")
            opts["point"] = (float(opts["point"][0]), float(opts["point"][1]))
        return Tracking(path=path, **opts)
    return PurePursuit(path=path, **opts)
