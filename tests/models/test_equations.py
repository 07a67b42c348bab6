"""The equation types of chapter 4: each solver finds the angle that generated its coefficients,
and every value it returns satisfies the equation (no spurious root)."""
import math

import numpy as np
import pytest

from server.models.engine import equations as eq

rng = np.random.default_rng(7)
CASES = [tuple(rng.uniform(-3, 3, 2)) for _ in range(25)]


def _same_angle(a: float, b: float) -> bool:
    return abs(math.remainder(a - b, 2 * math.pi)) < 1e-8


@pytest.mark.parametrize("qi,qj", CASES)
def test_type1_finds_generating_angle_and_only_roots(qi, qj):
    X, Y = 1.3 * qj, -0.7 + qi
    Z = X * math.cos(qi) + Y * math.sin(qi)
    sols = eq.type1(X, Y, Z)
    assert any(_same_angle(s, qi) for s in sols)
    assert 1 <= len(sols) <= 2
    for s in sols:
        assert X * math.cos(s) + Y * math.sin(s) == pytest.approx(Z, abs=1e-9)


def test_type1_special_cases():
    assert eq.type1(1.0, 1.0, 2.0) == []                    # X² + Y² < Z²: no solution
    assert sorted(eq.type1(0.0, 2.0, 2.0)) == [pytest.approx(math.pi / 2)]   # double root
    sols = sorted(eq.type1(1.0, 1.0, 0.0))                  # Z = 0: q and q + π
    assert sols == [pytest.approx(-math.pi / 4), pytest.approx(3 * math.pi / 4)]
    assert eq.type1(0.0, 0.0, 0.0, free=0.4) == [0.4]       # 0 = 0: every q, the free one returned
    assert eq.type1(0.0, 0.0, 1.0) == []


@pytest.mark.parametrize("qi,qj", CASES[:10])
def test_type2(qi, qj):
    X1, Y1, X2, Y2 = 1.0, qj, -0.5, 2.0
    sols = eq.type2(X1, Y1, X1 * math.sin(qi) + Y1 * math.cos(qi), X2, Y2, X2 * math.sin(qi) + Y2 * math.cos(qi))
    assert len(sols) == 1 and _same_angle(sols[0], qi)


def test_type2_dependent_equations_fall_back_to_type1():
    q = 0.3
    sols = eq.type2(1.0, 2.0, math.sin(q) + 2 * math.cos(q), 2.0, 4.0, 2 * math.sin(q) + 4 * math.cos(q))
    assert any(_same_angle(s, q) for s in sols) and len(sols) == 2


@pytest.mark.parametrize("qi,qj", CASES[:10])
def test_type3_prismatic_pairs(qi, qj):
    X1, X2 = 2.0, -1.5
    sols = eq.type3(X1, X1 * qj * math.sin(qi), X2, X2 * qj * math.cos(qi))
    assert len(sols) == 2
    assert any(_same_angle(a, qi) and b == pytest.approx(qj) for a, b in sols)
    for a, b in sols:
        assert X1 * b * math.sin(a) == pytest.approx(X1 * qj * math.sin(qi))
        assert X2 * b * math.cos(a) == pytest.approx(X2 * qj * math.cos(qi))


@pytest.mark.parametrize("qi,qj", CASES[:10])
def test_type4(qi, qj):
    X1, Z1, X2, Z2 = 1.2, 0.8, 0.9, -0.3
    Y1, Y2 = X1 * math.sin(qi) - Z1 * qj, X2 * math.cos(qi) - Z2 * qj
    sols = eq.type4(X1, Y1, Z1, X2, Y2, Z2)
    assert any(_same_angle(a, qi) and b == pytest.approx(qj) for a, b in sols)
    for a, b in sols:
        assert X1 * math.sin(a) == pytest.approx(Y1 + Z1 * b, abs=1e-9)
        assert X2 * math.cos(a) == pytest.approx(Y2 + Z2 * b, abs=1e-9)


@pytest.mark.parametrize("qi,qj", CASES[:10])
def test_type5_and_type7(qi, qj):
    X, Y, W = 0.7, -0.4, 1.1
    # type 5: choose Z1, Z2 from the generating pair
    Z1 = W * math.sin(qj) - X * math.cos(qi) - Y * math.sin(qi)
    Z2 = W * math.cos(qj) - X * math.sin(qi) + Y * math.cos(qi)
    sols = eq.type5(W, X, Y, Z1, Z2)
    assert any(_same_angle(a, qi) and _same_angle(b, qj) for a, b in sols)
    # type 7
    W1, W2 = 0.6, 0.9
    Z1 = W1 * math.cos(qj) + W2 * math.sin(qj) - X * math.cos(qi) - Y * math.sin(qi)
    Z2 = W1 * math.sin(qj) - W2 * math.cos(qj) - X * math.sin(qi) + Y * math.cos(qi)
    sols = eq.type7(W1, W2, X, Y, Z1, Z2)
    assert any(_same_angle(a, qi) and _same_angle(b, qj) for a, b in sols)
    for a, b in sols:
        assert W1 * math.cos(b) + W2 * math.sin(b) == pytest.approx(X * math.cos(a) + Y * math.sin(a) + Z1, abs=1e-9)
        assert W1 * math.sin(b) - W2 * math.cos(b) == pytest.approx(X * math.sin(a) - Y * math.cos(a) + Z2, abs=1e-9)


@pytest.mark.parametrize("qi,qj", CASES)
def test_type6_two_link_arm(qi, qj):
    X, Y = 0.5, 0.3
    Z1 = X * math.cos(qi) + Y * math.cos(qi + qj)
    Z2 = X * math.sin(qi) + Y * math.sin(qi + qj)
    sols = eq.type6(X, Y, Z1, Z2)
    assert any(_same_angle(a, qi) and _same_angle(b, qj) for a, b in sols)
    for a, b in sols:
        assert X * math.cos(a) + Y * math.cos(a + b) == pytest.approx(Z1, abs=1e-9)
        assert X * math.sin(a) + Y * math.sin(a + b) == pytest.approx(Z2, abs=1e-9)
    assert eq.type6(X, Y, 0.9, 0.0) == []       # beyond X + Y: out of reach
