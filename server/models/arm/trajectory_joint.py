"""Motion generation in joint space (ch. 8, §2): polynomial laws and the trapezoidal velocity profile.

Every law moves axis j from q_{0,j} to q_{f,j} with zero boundary velocity; D_j = q_{f,j} − q_{0,j}.

Polynomial laws, q_j(t) = q_{0,j} + D_j·p(s), s = t / t_f ∈ [0, 1]:

* cubic    p = 3s² − 2s³           (q̇ = q̈-discontinuous at the ends)
  max |p'| = 3/2 at s = ½, max |p''| = 6 at s = 0, 1, so
  t_f ≥ 3|D| / (2 K_v)  and  t_f ≥ √(6|D| / K_a)   (the notes print 2D/(3K_v) for the first bound: a slip).
* quintic  p = 10s³ − 15s⁴ + 6s⁵    (zero boundary accelerations too)
  max |p'| = 15/8 at s = ½, max |p''| = 10/√3 at s = ½ ∓ 1/(2√3), so
  t_f ≥ 15|D| / (8 K_v)  and  t_f ≥ √(10|D| / (√3 K_a)).
  The minimum time of an axis is the larger of its two bounds.

Trapezoidal profile (bang–coast–bang) with peak speed V and acceleration A on |D|:
  τ = V / A and t_f = τ + |D| / V when |D| ≥ V² / A; otherwise the speed never reaches V
  (triangular case): τ = √(|D| / A), t_f = 2τ, peak speed A·τ.
  q = q_0 + sgn(D)·A t²/2 on [0, τ), q_0 + sgn(D)·V (t − τ/2) on [τ, t_f − τ),
  q_f − sgn(D)·A (t_f − t)²/2 on [t_f − τ, t_f].

Synchronisation (§3-2): all axes start and end together and share τ. Then axis j moves as
q_j = q_{0,j} + D_j·s(t) with one normalised trapezoid s: [0, t_f] → [0, 1] whose speed and acceleration
bounds are v_s = min_j K_{v,j}/|D_j| and a_s = min_j K_{a,j}/|D_j|; λ_j = |D_j| ṡ_max / K_{v,j} and
γ_j = |D_j| a_s / K_{a,j}. With two axes this is the course's λ_1 = min(1, K_{v2} D_1 / (K_{v1} D_2)),
γ_1 = min(1, K_{a2} D_1 / (K_{a1} D_2)), λ_2 = λ_1 (K_{v1} D_2)/(K_{v2} D_1), γ_2 = γ_1 (K_{a1} D_2)/(K_{a2} D_1).
When every axis has the same τ_j = K_{v,j}/K_{a,j} ("equal τ" case) the slowest axis keeps its own
profile and t_f = max_j t_{f,j}; otherwise ("general" case) the speed-limiting and the acceleration-limiting
axes may differ and t_f ≥ max_j t_{f,j}. Axes with D_j = 0 stay still (λ_j = γ_j = 0).

Imposed final time t_f (§2-2 "Arbitraire ?"): every axis ends at t_f, which must be ≥ the minimum time t_f,min
above (a shorter one is refused, naming the axis and the bound that forbid it).
* polynomials: the same law on s = t/t_f; the peaks fall to λ_j = c_v|D_j|/(t_f K_{v,j}) ≤ 1 and
  γ_j = c_a|D_j|/(t_f² K_{a,j}) ≤ 1 (c_v, c_a the peaks of p' and p'' above).
* trapezoid: the shared normalised law keeps its acceleration a_s and lowers its cruise speed V so that it
  covers 1 in t_f: 1 = V (t_f − τ) with τ = V/a_s, i.e. V² − a_s t_f V + a_s = 0, the smaller root
  V = (a_s t_f − √(a_s² t_f² − 4 a_s)) / 2 (τ ≤ t_f/2); V ≤ v_s exactly when t_f ≥ t_f,min (V falls as t_f grows),
  and t_f = t_f,min gives back the minimum-time law. ``case`` is "imposed".

Via points (§1 "points de passage"): q_0 → q_1 → … → q_f passed without stopping, a C¹ piecewise cubic
(cubic Hermite per segment k on [t_k, t_{k+1}], T_k = t_{k+1} − t_k):
  q(t) = h00(u) q_k + h10(u) T_k v_k + h01(u) q_{k+1} + h11(u) T_k v_{k+1},  u = (t − t_k)/T_k,
  h00 = 2u³ − 3u² + 1, h10 = u³ − 2u² + u, h01 = −2u³ + 3u², h11 = u³ − u²,
so q and q̇ are continuous at every via point by construction. The velocities: v = 0 at q_0 and q_f; at a via
point v_k = (s_{k−1} + s_k)/2 with the slopes s_k = (q_{k+1} − q_k)/T_k, and v_k = 0 where the slopes change
sign or one is zero (the axis turns back, or stops, there). Nominal durations T_k: each segment's own
minimum time under the cubic law, max_j max(3|D_{k,j}|/(2K_{v,j}), √(6|D_{k,j}|/K_{a,j})). Then the whole
path is run at the one time scale c that respects the bounds: q(t) = Q(t/c) divides q̇ by c and q̈ by c², so
c_min = max(max|Q̇_j|/K_{v,j}, √(max|Q̈_j|/K_{a,j})); per segment Q̈ is linear in t (its extremes at the
ends) and Q̇ quadratic (its extremes at the ends or at the vertex u = −b/(2a)), so both maxima are exact.
Without via points this is the cubic law itself at its minimum time (c_min = 1). An imposed t_f sets
c = t_f / ΣT_k, refused below c_min.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

from server.models.arm.geometric import check_within_limits
from server.models.core.errors import ModelInputError, require_positive
from server.models.core.limits import MAX_JOINT_VIA_POINTS, MAX_JOINTS, MAX_SAMPLES, MAX_TRAJECTORY_VALUES
from server.models.robot import Robot

Profile = Literal["cubic", "quintic", "trapezoid"]
PROFILES: tuple[str, ...] = ("cubic", "quintic", "trapezoid")

# max |p'(s)| and max |p''(s)| of the normalised polynomial laws (derived in the module docstring)
_POLY_PEAKS = {"cubic": (1.5, 6.0), "quintic": (15.0 / 8.0, 10.0 / math.sqrt(3.0))}
_TAU_RTOL = 1e-9


@dataclass(frozen=True)
class AxisMotion:
    """What one axis does: displacement D (rad or m), bounds K_v, K_a, its own end time t_f (s), its switching
    time τ (s, None for polynomials), the minimum time it would need alone, and the used fractions
    λ = peak |q̇| / K_v, γ = peak |q̈| / K_a."""

    delta: float
    kv: float
    ka: float
    tf: float
    tau: float | None
    tf_min: float
    lam: float
    gamma: float
    triangular: bool


@dataclass(frozen=True)
class TrajectorySamples:
    """Sampled motion: t (m,) in s; q, qd, qdd (m, n), one row per sample."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


@dataclass(frozen=True)
class JointTrajectory:
    """A joint-space motion q(t), t ∈ [0, t_f]; evaluate it anywhere with :meth:`evaluate`, sample it with
    :meth:`sample`. ``case`` is "equal_tau" / "general" for a synchronised trapezoid, None otherwise.

    Internally q_j(t) = q_{0,j} + D_j·u_k(t) with a normalised law u_k: [0, t_{f,k}] → [0, 1]; k runs over one
    shared law (synchronised) or over the axes (each its own law)."""

    profile: str
    q0: np.ndarray
    qf: np.ndarray
    tf: float
    tau: float | None
    synchronized: bool
    case: str | None
    axes: tuple[AxisMotion, ...]
    _law: tuple[np.ndarray, ...] = field(repr=False)  # (t_f, τ, ṡ_max, s̈) of each normalised law, shape (k,)
    tf_min: float = float("nan")  # the shortest t_f the bounds allow for this motion, s (= tf unless imposed)

    @property
    def via_times(self) -> list[float]:
        """Times (s) the motion passes its via points: none for a point-to-point motion."""
        return []

    @property
    def dof(self) -> int:
        return int(self.q0.shape[0])

    @property
    def switching_times(self) -> list[float]:
        """Times (s) where some axis changes phase: τ_j and t_{f,j} − τ_j (trapezoid) and each axis's end."""
        tf = np.array([a.tf for a in self.axes])
        moving = tf > 0
        times = set(tf[moving].tolist())
        if self.profile == "trapezoid":
            tau = np.array([a.tau for a in self.axes])[moving]
            times.update(tau.tolist())
            times.update((tf[moving] - tau).tolist())
        return sorted(times)

    def evaluate(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, q̇, q̈ (m, n) at times t (m,) in s; before 0 the robot is at q_0, after an axis's t_f at q_f."""
        t = np.atleast_1d(np.clip(np.asarray(t, dtype=float), 0.0, None))
        d = self.qf - self.q0
        shared = self._law[0].shape[0] == 1
        # one shared law: evaluate it on a column (m, 1) and scale by D; one law per axis: rows (n, m)
        law = [x[None, :] if shared else x[:, None] for x in self._law]
        tcol = t[:, None] if shared else t[None, :]
        with np.errstate(over="ignore"):   # the branches np.where discards may overflow; the kept ones do not
            u, du, ddu = (trapezoid_law if self.profile == "trapezoid" else _polynomial_law[self.profile])(tcol, *law)
        done = tcol >= law[0]  # at rest at q_f: exactly q_f, not q_0 + D·1.0 rounded
        if shared:
            return np.where(done, self.qf, self.q0 + u * d), du * d, ddu * d
        q = np.ascontiguousarray(np.where(done.T, self.qf, self.q0 + (u * d[:, None]).T))
        return q, np.ascontiguousarray((du * d[:, None]).T), np.ascontiguousarray((ddu * d[:, None]).T)

    def sample(self, dt: float) -> TrajectorySamples:
        """Samples every dt seconds from 0, the last one exactly at t_f (at most MAX_SAMPLES samples and
        MAX_TRAJECTORY_VALUES values, samples × axes, in each of q, q̇, q̈); refused before any sampling."""
        t = sample_times(self.tf, dt, columns=self.dof)
        q, qd, qdd = self.evaluate(t)
        return TrajectorySamples(t, q, qd, qdd)


def trapezoid_law(t, tf, tau, v, a):
    """Normalised bang–coast–bang u(t) ∈ [0, 1], u̇, ü at times t (s), for a switching time τ, an end t_f,
    a peak speed v = a·τ and an acceleration a (per unit of distance); arrays broadcast together."""
    tt = np.minimum(t, tf)
    rem = tf - tt
    acc = tt < tau
    dec = ~acc & (rem <= tau)
    u = np.where(acc, 0.5 * a * tt * tt, np.where(dec, 1.0 - 0.5 * a * rem * rem, v * (tt - 0.5 * tau)))
    du = np.where(acc, a * tt, np.where(dec, a * rem, v))
    ddu = np.where(t >= tf, 0.0, np.where(acc, a, np.where(dec, -a, 0.0)))
    return u, du, ddu


def _cubic_law(t, tf, *_):
    """u = 3s² − 2s³, s = t/t_f, and its time derivatives."""
    safe = np.where(tf > 0, tf, 1.0)
    s = np.minimum(t, tf) / safe
    return s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s) / safe, np.where(t >= tf, 0.0, (6.0 - 12.0 * s) / safe**2)


def _quintic_law(t, tf, *_):
    """u = 10s³ − 15s⁴ + 6s⁵, s = t/t_f, and its time derivatives."""
    safe = np.where(tf > 0, tf, 1.0)
    s = np.minimum(t, tf) / safe
    s2 = s * s
    return (s2 * s * (10.0 + s * (-15.0 + 6.0 * s)), 30.0 * s2 * (1.0 - s) ** 2 / safe,
            60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / safe**2)


_polynomial_law = {"cubic": _cubic_law, "quintic": _quintic_law}


def sample_limit(columns: int = 1, limit: int = MAX_SAMPLES) -> int:
    """Most samples allowed for arrays of ``columns`` values per sample (one per axis): ``limit``, and no
    more than MAX_TRAJECTORY_VALUES values per array."""
    return max(2, min(limit, MAX_TRAJECTORY_VALUES // max(int(columns), 1)))


def sample_count(tf: float, dt: float, field_name: str = "dt", limit: int = MAX_SAMPLES, columns: int = 1) -> int:
    """Number of samples of [0, t_f] at step dt (the end point t_f always included); refuses dt ≤ 0 and a
    count over :func:`sample_limit` (``limit`` samples, MAX_TRAJECTORY_VALUES values of ``columns`` per
    sample) with ModelInputError(field_name, ...) naming the step that would fit."""
    require_positive(dt, field_name, "the time step", "s")
    if not (math.isfinite(tf) and tf >= 0):
        raise ModelInputError(field_name, f"t_f = {tf:g} s cannot be sampled (a finite duration ≥ 0 s is needed)")
    bound = sample_limit(columns, limit)
    steps = float(tf) / float(dt)       # Python floats: a huge ratio is inf, no numpy overflow warning
    if not math.isfinite(steps) or steps + 2 > bound:
        values = (f" ({MAX_TRAJECTORY_VALUES} values of {columns} axes per array)"
                  if bound < limit else "")
        raise ModelInputError(
            field_name, f"a step of {dt:g} s over t_f = {tf:g} s gives more than {bound} samples{values}; use "
            f"dt ≥ {_round_up(tf / (bound - 2)):.3g} s")
    m = int(math.floor(steps + 1e-9)) + 1
    return m if abs((m - 1) * dt - tf) <= 1e-9 * max(1.0, tf) else m + 1


def _round_up(x: float) -> float:
    """x rounded up to 3 significant digits (a step that still fits once printed)."""
    if not (math.isfinite(x) and x > 0):
        return x
    unit = 10.0 ** (math.floor(math.log10(x)) - 2)
    return math.ceil(x / unit) * unit


def sample_times(tf: float, dt: float, field_name: str = "dt", limit: int = MAX_SAMPLES,
                 columns: int = 1) -> np.ndarray:
    """0, dt, 2dt, ... and t_f itself (s); bounded as :func:`sample_count`."""
    m = sample_count(tf, dt, field_name, limit, columns)
    t = np.arange(m, dtype=float) * dt
    t[-1] = tf
    return t


def default_step(tf: float, target: int = 1000) -> float:
    """A step (s) that samples [0, t_f] with about ``target`` points, never finer than 1 ms."""
    return max(tf / target, 1e-3) if tf > 0 else 1e-3


def _vector(name: str, value, n: int | None = None) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.ndim != 1:
        raise ModelInputError(name, "expected a list of numbers")
    if not np.all(np.isfinite(arr)):
        raise ModelInputError(name, "values must be finite")
    if n is not None:
        if arr.shape[0] == 1:
            arr = np.full(n, arr[0])
        elif arr.shape[0] != n:
            raise ModelInputError(name, f"expected one value or {n} values (one per axis), got {arr.shape[0]}")
    return arr


def _endpoints(q0, qf) -> tuple[np.ndarray, np.ndarray]:
    """q_0 and q_f checked: finite vectors of one length, at most MAX_JOINTS axes."""
    q0 = _vector("q0", q0)
    n = q0.shape[0]
    if n > MAX_JOINTS:
        raise ModelInputError("q0", f"at most {MAX_JOINTS} axes")
    qf = _vector("qf", qf)
    if qf.shape[0] != n:
        raise ModelInputError("qf", f"expected {n} values like q0, got {qf.shape[0]}")
    return q0, qf


def _bounds(name: str, value, n: int) -> np.ndarray:
    arr = _vector(name, value, n)
    if np.any(arr <= 0):
        raise ModelInputError(name, "bounds must be > 0 (K_v in rad/s or m/s, K_a in rad/s² or m/s²)")
    return arr


def _representable(value: float, field: str, what: str) -> None:
    """Refuse a derived time, speed or acceleration that double precision cannot hold (0, ±inf, NaN)."""
    if not (math.isfinite(value) and value > 0):
        raise ModelInputError(field, f"{what} = {value:g} is not a finite number > 0 in double precision: the "
                                     "bound and the displacement are too far apart in magnitude")


def trapezoid_times(distance: float, v: float, a: float) -> tuple[float, float, float, bool]:
    """Bang–coast–bang over a distance ≥ 0 with speed bound v and acceleration a:
    (τ, t_f, peak speed, triangular)."""
    if distance <= 0:
        return 0.0, 0.0, 0.0, False
    if distance / v >= v / a:   # |D| ≥ V²/A, written so that no product overflows
        tau = v / a
        return tau, tau + distance / v, v, False
    tau = math.sqrt(distance) / math.sqrt(a)
    return tau, 2.0 * tau, a * tau, True


def trapezoid_for_duration(distance: float, a: float, tf: float) -> tuple[float, float]:
    """The bang–coast–bang of acceleration a that covers a distance ≥ 0 in exactly t_f (≥ 2√(distance/a)):
    (τ, V) from distance = V (t_f − V/a), the smaller root V = (a t_f − √(a² t_f² − 4 a·distance)) / 2."""
    if distance <= 0:
        return 0.0, 0.0
    disc = max(a * a * tf * tf - 4.0 * a * distance, 0.0)
    v = 0.5 * (a * tf - math.sqrt(disc))
    return v / a, v


def polynomial_min_time(profile: str, distance: float, kv: float, ka: float) -> float:
    """Minimum t_f (s) of the cubic or quintic law over a distance ≥ 0 with bounds K_v, K_a."""
    cv, ca = _POLY_PEAKS[profile]
    return max(cv * (distance / kv), math.sqrt(ca) * math.sqrt(distance) / math.sqrt(ka))


def joint_trajectory(q0, qf, kv, ka, profile: Profile = "trapezoid", synchronize: bool = True,
                     tf: float | None = None) -> JointTrajectory:
    """The minimum-time motion q_0 → q_f of the given profile under K_v, K_a (scalars or one per axis), or the
    motion that ends at an imposed ``tf`` (s; every axis then ends at t_f, refused below the minimum time).

    Synchronised: every axis ends at the same t_f (the slowest sets it) and, for the trapezoid, shares τ.
    Not synchronised: each axis runs its own minimum-time law and then holds q_f.

    Examples:
        The two-axis example of chapter 8 §3-2, K_{a1} = K_{a2}, 2·K_{v1} = K_{v2}, Δ_2 = 4·Δ_1, with K_v = (1, 2),
        K_a = (2, 2), Δ = (1, 4): alone, t_{f1} = K_{v1}/K_{a1} + Δ_1/K_{v1} = 1.5 s and t_{f2} = 1 + 2 = 3 s, so
        axis 2 sets t_f = 3 s; λ_1 = min(1, K_{v2}·Δ_1 / (K_{v1}·Δ_2)) = 0.5, γ_1 = min(1, K_{a2}·Δ_1 / (K_{a1}·Δ_2))
        = 0.25, τ = λ_1·K_{v1} / (γ_1·K_{a1}) = 1 s, λ_2 = λ_1·(K_{v1}·Δ_2)/(K_{v2}·Δ_1) = 1, γ_2 = 1:

        >>> motion = joint_trajectory([0.0, 0.0], [1.0, 4.0], kv=[1.0, 2.0], ka=[2.0, 2.0])
        >>> round(motion.tf, 4), round(motion.tau, 4), motion.case
        (3.0, 1.0, 'general')
        >>> [(round(a.tf_min, 4), round(a.lam, 4), round(a.gamma, 4)) for a in motion.axes]
        [(1.5, 0.5, 0.25), (3.0, 1.0, 1.0)]

        Half-way (t = 1.5 s, on the constant-speed segment) each axis is half-way at its cruise speed λ_j·K_{vj}:

        >>> q, qd, qdd = motion.evaluate(1.5)
        >>> np.round(q, 4) + 0.0, np.round(qd, 4) + 0.0
        (array([[0.5, 2. ]]), array([[0.5, 2. ]]))

        Imposed t_f = 4 s on one axis, D = 4, K_v = 2, K_a = 2 (alone its minimum is 3 s): the acceleration stays
        K_a and the cruise speed falls to V = (K_a t_f − √(K_a² t_f² − 4 K_a D))/2 = (8 − √32)/2 = 1.1716,
        τ = V/K_a = 0.5858 s:

        >>> slow = joint_trajectory([0.0], [4.0], kv=2.0, ka=2.0, tf=4.0)
        >>> round(slow.tf, 4), round(slow.tau, 4), round(slow.axes[0].lam * 2.0, 4), slow.tf_min, slow.case
        (4.0, 0.5858, 1.1716, 3.0, 'imposed')
    """
    if profile not in PROFILES:
        raise ModelInputError("profile", f"unknown profile {profile!r}; choose one of {', '.join(PROFILES)}")
    q0, qf = _endpoints(q0, qf)
    n = q0.shape[0]
    kv = _bounds("kv", kv, n)
    ka = _bounds("ka", ka, n)
    with np.errstate(over="ignore"):
        d = qf - q0
    if not np.all(np.isfinite(d)):
        j = int(np.argmax(~np.isfinite(d)))
        raise ModelInputError(f"qf[{j}]", f"the displacement q_f − q_0 of axis {j + 1} overflows double precision")
    dist = np.abs(d)
    moving = dist > 0
    if tf is not None:
        tf = require_positive(tf, "tf", "the imposed final time t_f", "s")
        if not synchronize:
            raise ModelInputError("synchronize", "an imposed t_f ends every axis at t_f: leave synchronize true")
    if profile == "trapezoid":
        motion = _trapezoid(q0, qf, d, dist, moving, kv, ka, synchronize)
    else:
        motion = _polynomial(profile, q0, qf, d, dist, kv, ka, synchronize)
    motion = replace(motion, tf_min=motion.tf)
    return motion if tf is None else _imposed(motion, tf, dist, kv, ka)


def _too_short(motion: JointTrajectory, tf: float) -> ModelInputError:
    """The refusal of an imposed t_f under the minimum time, naming the axis and the bound that set it."""
    j = int(np.argmax([a.tf_min for a in motion.axes]))
    a = motion.axes[j]
    return ModelInputError("tf", f"t_f = {tf:.6g} s is shorter than the minimum time {motion.tf:.6g} s of this "
                                 f"{motion.profile} motion: axis {j + 1} (|D| = {abs(a.delta):.6g}) needs "
                                 f"{a.tf_min:.6g} s within K_v = {a.kv:g}, K_a = {a.ka:g}; choose t_f ≥ "
                                 f"{motion.tf:.6g} s or raise the bounds")


def _imposed(motion: JointTrajectory, tf: float, dist: np.ndarray, kv: np.ndarray, ka: np.ndarray) -> JointTrajectory:
    """The motion retimed to end at the imposed ``tf`` (derived in the module docstring)."""
    if tf < motion.tf * (1.0 - 1e-12):
        raise _too_short(motion, tf)
    moving = dist > 0
    if motion.profile == "trapezoid":
        a_s = float(motion._law[3][0]) if moving.any() else 0.0
        tau, v = trapezoid_for_duration(1.0, a_s, tf) if moving.any() else (0.0, 0.0)
        law = (np.array([tf]), np.array([tau]), np.array([v]), np.array([a_s]))
        lam, gam = dist * v / kv, dist * a_s / ka
        triangular = moving & (2.0 * tau >= tf * (1.0 - 1e-12))
    else:
        cv, ca = _POLY_PEAKS[motion.profile]
        tau, law = None, (np.array([tf]), np.zeros(1), np.zeros(1), np.zeros(1))
        lam, gam, triangular = cv * dist / tf / kv, ca * dist / tf / tf / ka, np.zeros_like(moving)
    axes = tuple(replace(a, tf=tf if moving[j] else 0.0, tau=None if tau is None else (tau if moving[j] else 0.0),
                         lam=float(lam[j]), gamma=float(gam[j]), triangular=bool(triangular[j]))
                 for j, a in enumerate(motion.axes))
    return replace(motion, tf=tf, tau=tau, synchronized=True, case="imposed", axes=axes, _law=law)


def robot_joint_trajectory(robot: Robot, q0, qf, kv=None, ka=None, profile: Profile = "trapezoid",
                           synchronize: bool = True, tf: float | None = None) -> JointTrajectory:
    """:func:`joint_trajectory` of ``robot``: q_0 and q_f within its joint limits, K_v and K_a its own
    (``robot.qd_max``, ``robot.qdd_max``) unless given."""
    q0, qf = check_within_limits(robot, q0, "q0"), check_within_limits(robot, qf, "qf")
    return joint_trajectory(q0, qf, robot.qd_max if kv is None else kv, robot.qdd_max if ka is None else ka,
                            profile, synchronize, tf)


def _polynomial(profile, q0, qf, d, dist, kv, ka, synchronize) -> JointTrajectory:
    n = q0.shape[0]
    cv, ca = _POLY_PEAKS[profile]
    tf_min = np.array([polynomial_min_time(profile, float(dist[j]), float(kv[j]), float(ka[j])) for j in range(n)])
    moving = np.flatnonzero(dist > 0)
    for j in moving:
        dj, kvj, kaj = float(dist[j]), float(kv[j]), float(ka[j])
        speed_bound = cv * (dj / kvj) >= math.sqrt(ca) * math.sqrt(dj) / math.sqrt(kaj)
        _representable(tf_min[j], f"kv[{j}]" if speed_bound else f"ka[{j}]", f"the minimum time of axis {j + 1} (s)")
    tf_all = float(tf_min.max(initial=0.0))
    tf = np.where(dist > 0, tf_all if synchronize else tf_min, 0.0)
    # the normalised law's peak acceleration ca/t_f² must exist in double precision too
    for j in moving if not synchronize else moving[tf_min[moving] == tf_all][:1]:
        _representable(ca / float(tf[j]) / float(tf[j]), f"ka[{j}]",
                       f"the normalised peak acceleration of axis {j + 1} (1/s²)")
    safe = np.where(tf > 0, tf, 1.0)
    lam = np.where(tf > 0, cv * (dist / safe / kv), 0.0)        # ordered so that no product overflows
    gam = np.where(tf > 0, ca * (dist / safe / safe / ka), 0.0)
    axes = tuple(AxisMotion(float(d[j]), float(kv[j]), float(ka[j]), float(tf[j]), None, float(tf_min[j]),
                            float(lam[j]), float(gam[j]), False) for j in range(n))
    law_tf = np.array([tf_all]) if synchronize else tf
    zero = np.zeros_like(law_tf)
    return JointTrajectory(profile, q0, qf, tf_all, None, synchronize, None, axes, (law_tf, zero, zero, zero))


def _trapezoid(q0, qf, d, dist, moving, kv, ka, synchronize) -> JointTrajectory:
    n = q0.shape[0]
    with np.errstate(over="ignore", under="ignore"):
        own = [trapezoid_times(float(dist[j]), float(kv[j]), float(ka[j])) for j in range(n)]
    tf_min = np.array([o[1] for o in own])
    case = None
    if synchronize and moving.any():
        # one normalised trapezoid s(t) ∈ [0, 1] shared by every moving axis
        axes_ = np.flatnonzero(moving)
        with np.errstate(over="ignore"):
            j_v = int(axes_[np.argmin(kv[moving] / dist[moving])])
            j_a = int(axes_[np.argmin(ka[moving] / dist[moving])])
        v_s, a_s = float(kv[j_v] / dist[j_v]), float(ka[j_a] / dist[j_a])
        _representable(v_s, f"kv[{j_v}]", f"the normalised speed bound K_v/|D| of axis {j_v + 1} (1/s)")
        _representable(a_s, f"ka[{j_a}]", f"the normalised acceleration bound K_a/|D| of axis {j_a + 1} (1/s²)")
        tau_s, tf_s, vpeak_s, tri_s = trapezoid_times(1.0, v_s, a_s)
        _representable(tf_s, f"ka[{j_a}]" if tri_s else f"kv[{j_v}]", "the final time t_f (s)")
        _representable(tau_s, f"ka[{j_a}]", "the switching time τ (s)")
        tau = np.where(moving, tau_s, 0.0)
        tf = np.where(moving, tf_s, 0.0)
        vpeak = dist * vpeak_s
        acc = dist * a_s
        triangular = moving & tri_s
        with np.errstate(over="ignore"):
            taus = (kv / ka)[moving]
        case = "equal_tau" if np.allclose(taus, taus[0], rtol=_TAU_RTOL, atol=0.0) else "general"
        tau_all = tau_s
        law = (np.array([tf_s]), np.array([tau_s]), np.array([vpeak_s]), np.array([a_s]))
    else:
        for j in np.flatnonzero(moving):
            tau_j, tf_j, v_j, tri_j = own[j]
            _representable(tf_j, f"ka[{j}]" if tri_j else f"kv[{j}]", f"the final time of axis {j + 1} (s)")
            _representable(tau_j, f"ka[{j}]", f"the switching time of axis {j + 1} (s)")
            _representable(v_j / dist[j], f"kv[{j}]", f"the normalised peak speed of axis {j + 1} (1/s)")
            _representable(ka[j] / dist[j], f"ka[{j}]", f"the normalised acceleration K_a/|D| of axis {j + 1} (1/s²)")
        tau = np.array([o[0] for o in own])
        tf = tf_min.copy()
        vpeak = np.array([o[2] for o in own])
        acc = np.where(moving, ka, 0.0)
        triangular = np.array([o[3] for o in own], dtype=bool)
        tau_all = float(tau[int(np.argmax(tf))]) if moving.any() else 0.0
        norm = np.where(moving, dist, 1.0)
        law = (tf, tau, vpeak / norm, acc / norm)
    lam = vpeak / kv
    gam = acc / ka
    axes = tuple(AxisMotion(float(d[j]), float(kv[j]), float(ka[j]), float(tf[j]), float(tau[j]),
                            float(tf_min[j]), float(lam[j]), float(gam[j]), bool(triangular[j])) for j in range(n))
    tf_all = float(tf.max(initial=0.0))
    return JointTrajectory("trapezoid", q0, qf, tf_all, tau_all, synchronize, case, axes, law)


# --- via points: a C¹ piecewise cubic, run at the time scale the bounds allow ------------------------------

@dataclass(frozen=True)
class ViaTrajectory:
    """q_0 → via… → q_f through every via point without stopping (derived in the module docstring).

    ``knots`` (k + 1, n) the points passed, ``times`` (k + 1,) when (s), ``velocities`` (k + 1, n) q̇ there;
    the same read-outs as :class:`JointTrajectory` (``profile`` "cubic", ``case`` "via", ``tau`` None)."""

    knots: np.ndarray
    times: np.ndarray
    velocities: np.ndarray
    tf: float
    tf_min: float
    axes: tuple[AxisMotion, ...]
    profile: str = "cubic"
    tau: float | None = None
    synchronized: bool = True
    case: str | None = "via"

    @property
    def q0(self) -> np.ndarray:
        return self.knots[0]

    @property
    def qf(self) -> np.ndarray:
        return self.knots[-1]

    @property
    def dof(self) -> int:
        return int(self.knots.shape[1])

    @property
    def via_times(self) -> list[float]:
        return self.times[1:-1].tolist()

    @property
    def switching_times(self) -> list[float]:
        return self.times[1:].tolist()

    def _coefficients(self) -> tuple[np.ndarray, ...]:
        """Per segment (k, n): q = c0 + c1·τ + c2·τ² + c3·τ³ with τ = t − t_k (the Hermite form expanded)."""
        T = np.diff(self.times)[:, None]
        p0, p1 = self.knots[:-1], self.knots[1:]
        v0, v1 = self.velocities[:-1], self.velocities[1:]
        c2 = (3.0 * (p1 - p0) / T - 2.0 * v0 - v1) / T
        c3 = (2.0 * (p0 - p1) / T + v0 + v1) / (T * T)
        return p0, v0, c2, c3

    def evaluate(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, q̇, q̈ (m, n) at times t (m,) in s; at rest at q_0 before 0 and at q_f after t_f."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        c0, c1, c2, c3 = self._coefficients()
        k = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, len(self.times) - 2)
        tau = (np.clip(t, 0.0, self.tf) - self.times[k])[:, None]
        q = c0[k] + tau * (c1[k] + tau * (c2[k] + tau * c3[k]))
        qd = c1[k] + tau * (2.0 * c2[k] + 3.0 * tau * c3[k])
        qdd = 2.0 * c2[k] + 6.0 * tau * c3[k]
        outside = (t < 0.0) | (t >= self.tf)
        q[t >= self.tf] = self.qf
        qd[outside] = 0.0
        qdd[outside] = 0.0
        return q, qd, qdd

    def sample(self, dt: float) -> TrajectorySamples:
        """Samples every dt seconds from 0, the last one exactly at t_f (bounded as JointTrajectory.sample)."""
        t = sample_times(self.tf, dt, columns=self.dof)
        q, qd, qdd = self.evaluate(t)
        return TrajectorySamples(t, q, qd, qdd)


def _spline_peaks(knots: np.ndarray, times: np.ndarray, velocities: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """max |q̇_j| and max |q̈_j| (n,) over the whole piecewise cubic, exactly: q̈ is linear on each segment (its
    extremes at the ends), q̇ quadratic (at the ends, or at its vertex when that falls inside)."""
    shape = ViaTrajectory(knots, times, velocities, float(times[-1]), float(times[-1]), ())
    _, c1, c2, c3 = shape._coefficients()
    T = np.diff(times)[:, None]
    acc = np.maximum(np.abs(2.0 * c2), np.abs(2.0 * c2 + 6.0 * c3 * T))
    speed = np.maximum(np.abs(c1), np.abs(c1 + 2.0 * c2 * T + 3.0 * c3 * T * T))
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = np.where(c3 != 0.0, -c2 / (3.0 * c3), -1.0)
    inside = (vertex > 0.0) & (vertex < T)
    speed = np.where(inside, np.maximum(speed, np.abs(c1 - c2 * c2 / np.where(c3 != 0, 3.0 * c3, 1.0))), speed)
    return speed.max(axis=0), acc.max(axis=0)


def via_trajectory(q0, via, qf, kv, ka, tf: float | None = None) -> ViaTrajectory:
    """q_0 → via[0] → … → q_f through every via point without stopping: the C¹ piecewise cubic of the module
    docstring at the fastest time scale K_v, K_a allow, or ending at an imposed ``tf`` (s, refused below it).

    Examples:
        Without via points it is the course's cubic law at its minimum time (D = 1, K_v = 1, K_a = 100:
        t_f = 3D/(2K_v) = 1.5 s). One axis 0 → 1 → 0 turns back at its via point (v_1 = 0, two cubics from rest
        to rest, each t = max(3/2, √(6/100)) = 1.5 s):

        >>> round(via_trajectory([0.0], [], [1.0], kv=1.0, ka=100.0).tf, 6)
        1.5
        >>> motion = via_trajectory([0.0], [[1.0]], [0.0], kv=1.0, ka=100.0)
        >>> round(motion.tf, 6), motion.via_times, motion.velocities.ravel().tolist()
        (3.0, [1.5], [0.0, 0.0, 0.0])
    """
    q0, qf = _endpoints(q0, qf)
    n = q0.shape[0]
    via = list(via)
    if len(via) > MAX_JOINT_VIA_POINTS:
        raise ModelInputError("via", f"at most {MAX_JOINT_VIA_POINTS} via points")
    points = [q0]
    for i, p in enumerate(via):
        p = _vector(f"via[{i}]", p)
        if p.shape[0] != n:
            raise ModelInputError(f"via[{i}]", f"expected {n} values like q0, got {p.shape[0]}")
        points.append(p)
    points.append(qf)
    knots = np.array(points)
    kv, ka = _bounds("kv", kv, n), _bounds("ka", ka, n)
    with np.errstate(over="ignore"):
        D = np.diff(knots, axis=0)
    if not np.all(np.isfinite(D)):
        raise ModelInputError("via", "a displacement between consecutive points overflows double precision")
    dist = np.abs(D)
    # nominal durations: each segment's own cubic minimum time; a segment where nothing moves is dropped
    T = np.max(np.maximum(1.5 * dist / kv, np.sqrt(6.0 * dist / ka)), axis=1)
    keep = np.concatenate([[True], T > 0])
    knots, T, D = knots[keep], T[T > 0], D[T > 0]
    if T.size == 0:                                       # nothing moves: rest at q_0 for t_f (or 0 s)
        zero = tuple(AxisMotion(0.0, float(kv[j]), float(ka[j]), 0.0, None, 0.0, 0.0, 0.0, False) for j in range(n))
        end = 0.0 if tf is None else require_positive(tf, "tf", "the imposed final time t_f", "s")
        return ViaTrajectory(np.array([q0, q0]), np.array([0.0, max(end, 1e-300)]), np.zeros((2, n)), end, 0.0, zero)
    times = np.concatenate([[0.0], np.cumsum(T)])
    slopes = D / T[:, None]
    v = np.zeros_like(knots)
    left, right = slopes[:-1], slopes[1:]
    v[1:-1] = np.where(left * right > 0, 0.5 * (left + right), 0.0)
    speed, acc = _spline_peaks(knots, times, v)
    c_min = float(np.max(np.maximum(speed / kv, np.sqrt(acc / ka))))
    tf_min = c_min * float(times[-1])
    _representable(tf_min, "kv", "the minimum time of the via-point motion (s)")
    if tf is not None:
        tf = require_positive(tf, "tf", "the imposed final time t_f", "s")
        if tf < tf_min * (1.0 - 1e-12):
            j = int(np.argmax(np.maximum(speed / kv, np.sqrt(acc / ka))))
            bound = "K_v" if speed[j] / kv[j] >= np.sqrt(acc[j] / ka[j]) else "K_a"
            raise ModelInputError("tf", f"t_f = {tf:.6g} s is shorter than the minimum time {tf_min:.6g} s of this "
                                        f"via-point motion: axis {j + 1} would exceed {bound} "
                                        f"(K_v = {kv[j]:g}, K_a = {ka[j]:g}); choose t_f ≥ {tf_min:.6g} s")
    c = (tf if tf is not None else tf_min) / float(times[-1])
    axes = tuple(AxisMotion(float(knots[-1, j] - knots[0, j]), float(kv[j]), float(ka[j]), float(times[-1] * c),
                            None, tf_min, float(speed[j] / c / kv[j]), float(acc[j] / c / c / ka[j]), False)
                 for j in range(n))
    return ViaTrajectory(knots, times * c, v / c, float(times[-1] * c), tf_min, axes)


def robot_via_trajectory(robot: Robot, q0, via, qf, kv=None, ka=None, tf: float | None = None) -> ViaTrajectory:
    """:func:`via_trajectory` of ``robot``: q_0, the via points and q_f within its joint limits, K_v and K_a its
    own unless given. (A cubic between points within the limits may still overshoot them: see the samples.)"""
    q0, qf = check_within_limits(robot, q0, "q0"), check_within_limits(robot, qf, "qf")
    via = [check_within_limits(robot, p, f"via[{i}]") for i, p in enumerate(via)]
    return via_trajectory(q0, via, qf, robot.qd_max if kv is None else kv, robot.qdd_max if ka is None else ka, tf)
