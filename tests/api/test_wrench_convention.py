"""One wrench convention everywhere, the course's: F_e is exerted BY the tool on the environment, τ = Jᵀ F_e in
/v1/statics and the same share of τ in /v1/dynamics (A q̈ + B = τ − Jᵀ F_e)."""
from __future__ import annotations

import numpy as np
import pytest

_F = [3.0, -1.0, 2.0, 0.2, 0.1, -0.3]


@pytest.mark.parametrize("robot, q", [("planar_2r", [0.3, 0.8]), ("puma560", [0.1, -0.4, 0.3, 0.2, 0.5, -0.1])])
def test_the_same_wrench_gives_the_same_torque_through_statics_and_dynamics(client, robot, q):
    statics = client.post("/v1/statics", json={"robot": robot, "q": q, "wrench": _F}).json()["tau"]
    zero = [0.0] * len(q)
    state = {"robot": robot, "q": q, "qd": zero, "qdd": zero, "gravity": [0.0, 0.0, 0.0], "friction": False}
    loaded = client.post("/v1/dynamics/inverse", json={**state, "wrench": _F}).json()
    free = client.post("/v1/dynamics/inverse", json=state).json()
    np.testing.assert_allclose(loaded["external"], statics, atol=1e-10)
    np.testing.assert_allclose(np.subtract(loaded["tau"], free["tau"]), statics, atol=1e-10)


def test_planar_2r_holding_a_weight(client):
    """The stretched planar 2R (q = 0, l1 = 0.4, l2 = 0.3) in a vertical plane holds a 1 kg mass at its tool:
    the tool pushes the mass up, F_e = (0, +9.81) N, so τ = Jᵀ F_e = (0.7·9.81, 0.3·9.81) N·m on top of the
    arm's own g(q); the same τ through both endpoints."""
    weight = [0.0, 9.81, 0.0, 0.0, 0.0, 0.0]
    statics = client.post("/v1/statics", json={"robot": "planar_2r", "q": [0.0, 0.0], "wrench": weight}).json()
    np.testing.assert_allclose(statics["tau"], [0.7 * 9.81, 0.3 * 9.81], atol=1e-12)
    state = {"robot": "planar_2r", "q": [0.0, 0.0], "qd": [0.0, 0.0], "qdd": [0.0, 0.0],
             "gravity": [0.0, -9.81, 0.0]}
    held = client.post("/v1/dynamics/inverse", json={**state, "wrench": weight}).json()
    arm = client.post("/v1/dynamics/inverse", json=state).json()
    # the arm's own weight: links of 2 kg (G at 0.2 m) and 1.5 kg (G at 0.55 m, 0.15 m from joint 2)
    np.testing.assert_allclose(arm["tau"], [(2.0 * 0.2 + 1.5 * 0.55) * 9.81, 1.5 * 0.15 * 9.81], atol=1e-9)
    np.testing.assert_allclose(np.subtract(held["tau"], arm["tau"]), [0.7 * 9.81, 0.3 * 9.81], atol=1e-9)
