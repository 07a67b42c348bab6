"""The equation types of the inverse geometric model (chapter 4, "principaux types d'équations").

Each solver returns **every** solution of its equation as a list (empty when there is none), so that
a closed-form MGI built from them enumerates all the configurations reaching a target. Angles are in
radians in ]-π, π]; prismatic unknowns in metres. A tolerance ``EPS`` decides "= 0" and clamps a
discriminant that rounding made slightly negative; an equation true for every angle (0 = 0) returns
the caller's ``free`` value, flagged by the caller as a singular case.

Types (i: revolute unknown q_i, j: second unknown q_j):

1. X·cos q_i + Y·sin q_i = Z                                  → 0, 1 or 2 values of q_i
2. X1·sin q_i + Y1·cos q_i = Z1 and X2·sin q_i + Y2·cos q_i = Z2 → 0 or 1 value of q_i
3. X1·q_j·sin q_i = Y1 and X2·q_j·cos q_i = Y2 (q_j prismatic)  → pairs (q_i, q_j)
4. X1·sin q_i = Y1 + Z1·q_j and X2·cos q_i = Y2 + Z2·q_j (q_j prismatic) → pairs (q_i, q_j)
5. W·sin q_j = X·cos q_i + Y·sin q_i + Z1 and W·cos q_j = X·sin q_i − Y·cos q_i + Z2 → pairs
6. X·cos q_i + Y·cos(q_i + q_j) = Z1 and X·sin q_i + Y·sin(q_i + q_j) = Z2 → pairs (q_i, q_j)
7. W1·cos q_j + W2·sin q_j = X·cos q_i + Y·sin q_i + Z1 and
   W1·sin q_j − W2·cos q_j = X·sin q_i − Y·cos q_i + Z2          → pairs (q_i, q_j)

(The notes print type 3 with sin q_i twice; the solvable form, used here, has cos q_i in the second
equation. Types 5 and 7 are solved by squaring and adding, which gives a type 1 in q_i, then q_j
from a type 2.)
"""
from __future__ import annotations

import math

import numba

from server.models.core.spatial import angle_remainder

#: |value| below which a coefficient or a discriminant counts as zero.
EPS = 1e-10

#: The solvers are compiled by numba at their first call (the closed-form MGI calls them from compiled
#: code); they stay plain Python: loops rather than generators, empty lists typed by ``_none``.
_jit = numba.njit(cache=True)


_remainder = _jit(angle_remainder)


@_jit
def _wrap(angle: float) -> float:
    """Angle in ]-π, π]."""
    wrapped = _remainder(angle)
    return math.pi if wrapped <= -math.pi else wrapped


@_jit
def _none() -> list[float]:
    """No angle: an empty list of floats."""
    return [0.0 for _ in range(0)]


@_jit
def _no_pair() -> list[tuple[float, float]]:
    """No pair (q_i, q_j): an empty list of pairs."""
    return [(0.0, 0.0) for _ in range(0)]


@_jit
def _unique(values: list[float]) -> list[float]:
    """The values that differ by more than 1e-9 rad (modulo 2π), in their order."""
    out = _none()
    for v in values:
        new = True
        for u in out:
            if abs(_remainder(v - u)) <= 1e-9:
                new = False
        if new:
            out.append(v)
    return out


@_jit
def type1_roots(X: float, Y: float, Z: float, free: float = 0.0) -> tuple[int, float, float]:
    """:func:`type1` without a list, for the compiled solvers' inner loops: (k, q_a, q_b), its k ∈ {0, 1, 2}
    solutions q_a then q_b (the unused ones 0.0)."""
    r2 = X * X + Y * Y
    if r2 < EPS * EPS:
        if abs(Z) < EPS:
            return 1, free, 0.0
        return 0, 0.0, 0.0
    disc = r2 - Z * Z
    if disc < -EPS * max(1.0, r2):
        return 0, 0.0, 0.0
    root = math.sqrt(max(disc, 0.0))
    q_a = _wrap(math.atan2((Y * Z + X * root) / r2, (X * Z - Y * root) / r2))
    q_b = _wrap(math.atan2((Y * Z - X * root) / r2, (X * Z + Y * root) / r2))
    if abs(_remainder(q_b - q_a)) <= 1e-9:       # a double root counts once (``_unique``)
        return 1, q_a, 0.0
    return 2, q_a, q_b


@_jit
def type1(X: float, Y: float, Z: float, free: float = 0.0) -> list[float]:
    """X·cos q + Y·sin q = Z: all q. Solvable iff X² + Y² ≥ Z²; 0 = 0 gives ``[free]``."""
    k, q_a, q_b = type1_roots(X, Y, Z, free)
    out = _none()
    if k > 0:
        out.append(q_a)
    if k > 1:
        out.append(q_b)
    return out


@_jit
def type2_independent(X1: float, Y1: float, X2: float, Y2: float) -> bool:
    """True when the two equations of a type 2 are independent (|X1·Y2 − X2·Y1| > EPS): then q is unique,
    :func:`type2_root`."""
    return abs(X1 * Y2 - X2 * Y1) > EPS


@_jit
def type2_root(X1: float, Y1: float, Z1: float, X2: float, Y2: float, Z2: float) -> float:
    """The one q of an independent type 2 (:func:`type2_independent`), by Cramer's rule: no list, for the
    wrist solver that needs it for every candidate."""
    det = X1 * Y2 - X2 * Y1
    s = (Z1 * Y2 - Z2 * Y1) / det
    c = (Z2 * X1 - Z1 * X2) / det
    return _wrap(math.atan2(s, c))


@_jit
def type2(X1: float, Y1: float, Z1: float, X2: float, Y2: float, Z2: float,
          free: float = 0.0) -> list[float]:
    """X1·sin q + Y1·cos q = Z1 and X2·sin q + Y2·cos q = Z2: the q satisfying both."""
    if type2_independent(X1, Y1, X2, Y2):
        out = _none()
        out.append(type2_root(X1, Y1, Z1, X2, Y2, Z2))
        return out
    # Dependent equations: solve the better-conditioned one as a type 1, keep roots of both.
    if X1 * X1 + Y1 * Y1 >= X2 * X2 + Y2 * Y2:
        candidates, a, b, z = type1(Y1, X1, Z1, free), X2, Y2, Z2
    else:
        candidates, a, b, z = type1(Y2, X2, Z2, free), X1, Y1, Z1
    return [q for q in candidates if abs(a * math.sin(q) + b * math.cos(q) - z) < 1e-8 * max(1.0, abs(z))]


@_jit
def type3(X1: float, Y1: float, X2: float, Y2: float) -> list[tuple[float, float]]:
    """X1·q_j·sin q_i = Y1 and X2·q_j·cos q_i = Y2 (X1, X2 ≠ 0): pairs (q_i, q_j), q_j = ±√(…)."""
    if abs(X1) < EPS or abs(X2) < EPS:
        return _no_pair()
    u, v = Y1 / X1, Y2 / X2               # q_j·sin q_i, q_j·cos q_i
    rho = math.hypot(u, v)
    if rho < EPS:
        return _no_pair()                  # q_j = 0 and q_i arbitrary: singular, left to the caller
    return [(_wrap(math.atan2(u / qj, v / qj)), qj) for qj in (rho, -rho)]


@_jit
def type4(X1: float, Y1: float, Z1: float, X2: float, Y2: float, Z2: float) -> list[tuple[float, float]]:
    """X1·sin q_i = Y1 + Z1·q_j and X2·cos q_i = Y2 + Z2·q_j: pairs (q_i, q_j).

    Normalised ((Y1 + Z1 q_j)/X1)² + ((Y2 + Z2 q_j)/X2)² = 1 is a second-degree equation in q_j.
    """
    if abs(X1) < EPS or abs(X2) < EPS:
        return _no_pair()
    a1, b1, a2, b2 = Y1 / X1, Z1 / X1, Y2 / X2, Z2 / X2
    A, B, C = b1 * b1 + b2 * b2, 2.0 * (a1 * b1 + a2 * b2), a1 * a1 + a2 * a2 - 1.0
    roots = _none()
    if abs(A) < EPS:
        if abs(B) >= EPS:
            roots.append(-C / B)
    else:
        disc = B * B - 4.0 * A * C
        if disc < -EPS:
            return _no_pair()
        root = math.sqrt(max(disc, 0.0))
        low, high = (-B - root) / (2 * A), (-B + root) / (2 * A)
        roots.append(min(low, high))
        if high != low:
            roots.append(max(low, high))
    return [(_wrap(math.atan2(a1 + b1 * qj, a2 + b2 * qj)), qj) for qj in roots]


@_jit
def _sum_of_squares_qi(W2sum: float, X: float, Y: float, Z1: float, Z2: float, free: float) -> list[float]:
    """q_i of A² + B² = W² with A = X·c_i + Y·s_i + Z1, B = X·s_i − Y·c_i + Z2 (types 5 and 7):
    (2X·Z1 − 2Y·Z2)·c_i + (2Y·Z1 + 2X·Z2)·s_i = W² − X² − Y² − Z1² − Z2², a type 1."""
    rhs = W2sum - X * X - Y * Y - Z1 * Z1 - Z2 * Z2
    return type1(2.0 * (X * Z1 - Y * Z2), 2.0 * (Y * Z1 + X * Z2), rhs, free)


@_jit
def type5(W: float, X: float, Y: float, Z1: float, Z2: float, free: float = 0.0) -> list[tuple[float, float]]:
    """W·sin q_j = X·cos q_i + Y·sin q_i + Z1 and W·cos q_j = X·sin q_i − Y·cos q_i + Z2: pairs (q_i, q_j)."""
    out = _no_pair()
    if abs(W) < EPS:
        return out
    for qi in _sum_of_squares_qi(W * W, X, Y, Z1, Z2, free):
        A = X * math.cos(qi) + Y * math.sin(qi) + Z1
        B = X * math.sin(qi) - Y * math.cos(qi) + Z2
        out.append((qi, _wrap(math.atan2(A / W, B / W))))
    return out


@_jit
def type6(X: float, Y: float, Z1: float, Z2: float, free: float = 0.0) -> list[tuple[float, float]]:
    """X·cos q_i + Y·cos(q_i + q_j) = Z1 and X·sin q_i + Y·sin(q_i + q_j) = Z2: pairs (q_i, q_j).

    Squaring and adding eliminates q_i: c_j = (Z1² + Z2² − X² − Y²) / (2XY); then with
    B1 = X + Y·c_j, B2 = Y·s_j: s_i = (B1·Z2 − B2·Z1)/(B1² + B2²), c_i = (B1·Z1 + B2·Z2)/(B1² + B2²).
    """
    out = _no_pair()
    if abs(X * Y) < EPS:
        return out
    k, qj_a, qj_b = type1_roots(2.0 * X * Y, 0.0, Z1 * Z1 + Z2 * Z2 - X * X - Y * Y)
    for m in range(k):
        qj = qj_a if m == 0 else qj_b
        b1, b2 = X + Y * math.cos(qj), Y * math.sin(qj)
        if b1 * b1 + b2 * b2 < EPS * EPS:
            out.append((free, qj))         # arm folded on the axis: q_i arbitrary
            continue
        out.append((_wrap(math.atan2(b1 * Z2 - b2 * Z1, b1 * Z1 + b2 * Z2)), qj))
    return out


@_jit
def type7(W1: float, W2: float, X: float, Y: float, Z1: float, Z2: float,
          free: float = 0.0) -> list[tuple[float, float]]:
    """W1·cos q_j + W2·sin q_j = X·cos q_i + Y·sin q_i + Z1 and
    W1·sin q_j − W2·cos q_j = X·sin q_i − Y·cos q_i + Z2: pairs (q_i, q_j).

    Sum of squares: W1² + W2² = X² + Y² + Z1² + Z2² + 2(X·Z1 − Y·Z2)·c_i + 2(Y·Z1 + X·Z2)·s_i,
    a type 1 in q_i; then q_j from the type 2 system W2·s_j + W1·c_j = A, W1·s_j − W2·c_j = B.
    """
    out = _no_pair()
    for qi in _sum_of_squares_qi(W1 * W1 + W2 * W2, X, Y, Z1, Z2, free):
        A = X * math.cos(qi) + Y * math.sin(qi) + Z1
        B = X * math.sin(qi) - Y * math.cos(qi) + Z2
        for qj in type2(W2, W1, A, W1, -W2, B, free):
            out.append((qi, qj))
    return out
