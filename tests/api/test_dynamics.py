"""REST: POST /v1/dynamics/inverse, /forward, /christoffel, /simulate."""
from __future__ import annotations

import math

import numpy as np
import pytest

from server.models.core.limits import MAX_SIMULATION_WORK
from server.models.presets import load_preset

IN_PLANE = [0.0, -9.81, 0.0]


def planar_2r_tau(q, qd, qdd, g=9.81):
    """The hand-derived planar 2R (see tests/models/test_dynamics.py), gravity −g along y."""
    m1, lc1, i1, l1, m2, lc2, i2 = 2.0, 0.2, 0.02712, 0.4, 1.5, 0.15, 0.0115875
    c2, s2 = math.cos(q[1]), math.sin(q[1])
    A = np.array([[m1 * lc1**2 + i1 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + i2, m2 * (lc2**2 + l1 * lc2 * c2) + i2],
                  [m2 * (lc2**2 + l1 * lc2 * c2) + i2, m2 * lc2**2 + i2]])
    h = -m2 * l1 * lc2 * s2
    C = np.array([[h * qd[1], h * (qd[0] + qd[1])], [-h * qd[0], 0.0]])
    gq = g * np.array([m1 * lc1 * math.cos(q[0]) + m2 * (l1 * math.cos(q[0]) + lc2 * math.cos(q[0] + q[1])),
                       m2 * lc2 * math.cos(q[0] + q[1])])
    return A, C, gq, A @ qdd + C @ qd + gq


def test_inverse_planar_2r_known_answer(client):
    q, qd, qdd = [0.3, -0.5], [1.0, 0.5], [2.0, -1.0]
    r = client.post("/v1/dynamics/inverse", json={"robot": "planar_2r", "q": q, "qd": qd, "qdd": qdd,
                                                  "gravity": IN_PLANE})
    assert r.status_code == 200, r.text
    body = r.json()
    assert set(body) >= {"tau", "A", "C", "g", "friction"}
    A, C, g, tau = planar_2r_tau(q, qd, qdd)
    np.testing.assert_allclose(body["A"], A, atol=1e-12)
    np.testing.assert_allclose(body["C"], C, atol=1e-12)
    np.testing.assert_allclose(body["g"], g, atol=1e-12)
    np.testing.assert_allclose(body["tau"], tau, atol=1e-12)
    np.testing.assert_allclose(body["friction"], [0.0, 0.0])
    parts = np.sum([body[k] for k in ("inertial", "coriolis", "g", "friction", "external")], axis=0)
    np.testing.assert_allclose(parts, body["tau"], atol=1e-12)


def test_inverse_default_gravity_and_wrench(client):
    """Default gravity is [0, 0, −9.81]: parallel to the planar 2R's axes, so g = 0; the stretched arm (q = 0,
    reach 0.7 m) pushing F_e = (0, −f) on the environment needs τ = Jᵀ F_e = (−0.7 f, −0.3 f)."""
    r = client.post("/v1/dynamics/inverse", json={"robot": "planar_2r", "q": [0, 0], "qd": [0, 0], "qdd": [0, 0],
                                                  "wrench": [0, -10.0, 0, 0, 0, 0]})
    assert r.status_code == 200, r.text
    np.testing.assert_allclose(r.json()["g"], [0, 0], atol=1e-12)
    np.testing.assert_allclose(r.json()["tau"], [-7.0, -3.0], atol=1e-12)


def test_forward_inverts_inverse(client):
    robot = {"robot": "puma560", "q": [0.1, -0.4, 0.3, 0.2, 0.5, -0.1], "qd": [0.5, -0.2, 0.3, 1.0, -0.4, 0.2]}
    qdd = [1.0, -0.5, 0.2, 0.0, 2.0, -1.0]
    tau = client.post("/v1/dynamics/inverse", json={**robot, "qdd": qdd}).json()["tau"]
    r = client.post("/v1/dynamics/forward", json={**robot, "tau": tau})
    assert r.status_code == 200, r.text
    np.testing.assert_allclose(r.json()["qdd"], qdd, atol=1e-9)


def test_christoffel_planar_2r(client):
    r = client.post("/v1/dynamics/christoffel", json={"robot": "planar_2r", "q": [0.0, 0.7]})
    assert r.status_code == 200, r.text
    c = np.array(r.json()["c"])
    h = -1.5 * 0.4 * 0.15 * math.sin(0.7)
    expected = np.zeros((2, 2, 2))
    expected[0, 1, 0] = expected[1, 0, 0] = expected[1, 1, 0] = h
    expected[0, 0, 1] = -h
    np.testing.assert_allclose(c, expected, atol=1e-12)


def test_christoffel_is_bounded(client):
    row = {"sigma": 0, "a": 0.1, "mass": 1.0, "com": [0.05, 0, 0], "inertia": np.eye(3).tolist()}
    r = client.post("/v1/dynamics/christoffel", json={"robot": {"joints": [row] * 13}, "q": [0.0] * 13})
    assert r.status_code == 422 and "at most 12 joints" in r.text


def test_missing_inertia_is_422_naming_the_links(client):
    robot = load_preset("planar_2r").to_dict()
    del robot["joints"][1]["inertia"]
    for path, body in [("inverse", {"q": [0, 0], "qd": [0, 0], "qdd": [0, 0]}),
                       ("forward", {"q": [0, 0], "qd": [0, 0], "tau": [0, 0]}),
                       ("christoffel", {"q": [0, 0]}),
                       ("simulate", {"q0": [0, 0], "qd0": [0, 0], "duration": 1.0, "dt": 0.01})]:
        r = client.post(f"/v1/dynamics/{path}", json={"robot": robot, **body})
        assert r.status_code == 422, (path, r.text)
        detail = r.json()["detail"][0]
        assert detail["loc"] == ["body", "robot"] and "q2 (joints[1])" in detail["msg"] and "joints[0]" not in detail["msg"]


@pytest.mark.parametrize("body, loc", [
    ({"q": [0, 0, 0], "qd": [0, 0], "qdd": [0, 0]}, ["body", "q"]),
    ({"q": [0, 0], "qd": [0, "x"], "qdd": [0, 0]}, ["body", "qd", 1]),
    ({"q": [0, 0], "qd": [0, 0], "qdd": [0, 0], "gravity": [0, 0]}, ["body", "gravity"]),
    ({"q": [0, 0], "qd": [0, 0], "qdd": [0, 0], "wrench": [1, 2, 3]}, ["body", "wrench"]),
])
def test_inverse_bad_input_is_422_with_field(client, body, loc):
    r = client.post("/v1/dynamics/inverse", json={"robot": "planar_2r", **body})
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"][:len(loc)] == loc


def test_inverse_nan_refused(client):
    r = client.post("/v1/dynamics/inverse", content=b'{"robot": "planar_2r", "q": [NaN, 0], "qd": [0, 0], "qdd": [0, 0]}',
                    headers={"content-type": "application/json"})
    assert r.status_code == 422


def test_overflowing_inputs_are_422_not_inf(client):
    r = client.post("/v1/dynamics/inverse", json={"robot": "planar_2r", "q": [0, 0], "qd": [1e200, 1e200],
                                                  "qdd": [0, 0]})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "qd"]
    r = client.post("/v1/dynamics/forward", json={"robot": "planar_2r", "q": [0, 0], "qd": [1e200, 0],
                                                  "tau": [0, 0]})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "qd"]


def test_simulate_free_fall_conserves_energy(client):
    r = client.post("/v1/dynamics/simulate", json={"robot": "planar_2r", "q0": [0.5, 0.0], "qd0": [0, 0],
                                                   "duration": 2.0, "dt": 0.001, "gravity": IN_PLANE,
                                                   "control": {"kind": "zero"}})
    assert r.status_code == 200, r.text
    body = r.json()
    assert len(body["t"]) == 2001 and len(body["q"]) == 2001 and len(body["q"][0]) == 2
    assert not body["diverged"] and body["q_ref"] is None
    assert len(body["kinetic"]) == 2001 and max(body["kinetic"]) > 1.0      # K and V exchange
    E = np.array(body["energy"])
    assert len(body["potential"]) == 2001
    np.testing.assert_allclose(E, np.array(body["kinetic"]) + np.array(body["potential"]), rtol=0, atol=1e-9)
    assert E.max() - E.min() < 1e-6 * 12.0                # 1e-6 of the 12 J the fall can turn into K
    assert abs(body["q"][-1][0] - 0.5) > 0.1               # it fell
    np.testing.assert_allclose(body["tau"], 0.0)


def test_simulate_computed_torque_tracks(client):
    r = client.post("/v1/dynamics/simulate", json={
        "robot": "puma560", "q0": [0.0] * 6, "qd0": [0.0] * 6, "duration": 2.0, "dt": 0.002,
        "control": {"kind": "computed_torque", "q_ref": [0.5, -0.3, 0.2, 0.1, 0.4, 0.3], "profile": "quintic"}})
    assert r.status_code == 200, r.text
    body = r.json()
    err = np.abs(np.array(body["q"]) - np.array(body["q_ref"])).max()
    assert err < 1e-3
    np.testing.assert_allclose(body["q"][-1], [0.5, -0.3, 0.2, 0.1, 0.4, 0.3], atol=1e-3)


def test_simulate_constant_and_gravity(client):
    base = {"robot": "ppp", "q0": [0.1, 0.2, 0.0], "qd0": [0, 0, 0], "duration": 1.0, "dt": 0.01}
    r = client.post("/v1/dynamics/simulate", json={**base, "gravity": [0, 0, 0],
                                                   "control": {"kind": "constant", "tau": [0, 0, 1.0]}})
    assert r.status_code == 200, r.text
    np.testing.assert_allclose(np.array(r.json()["q"])[:, 2], 0.25 * np.array(r.json()["t"]) ** 2, atol=1e-12)
    r = client.post("/v1/dynamics/simulate", json={**base, "control": {"kind": "gravity"}})
    np.testing.assert_allclose(r.json()["q"][-1], [0.1, 0.2, 0.0], atol=1e-12)
    np.testing.assert_allclose(r.json()["tau"][0], [12 * 9.81, 0, 0], atol=1e-12)


def test_simulate_divergence_is_200_with_reason(client):
    r = client.post("/v1/dynamics/simulate", json={
        "robot": "puma560", "q0": [0.0] * 6, "qd0": [0.0] * 6, "duration": 1.0, "dt": 0.01,
        "control": {"kind": "pd", "q_ref": [0.5] * 6, "kp": 1e7, "kd": 0}})
    assert r.status_code == 200, r.text
    assert r.json()["diverged"] and "diverged" in r.json()["reason"]


@pytest.mark.parametrize("body, loc", [
    ({"duration": 100.0, "dt": 100.0 / MAX_SIMULATION_WORK}, ["body", "dt"]),    # over the work bound
    ({"duration": 0.0, "dt": 0.01}, ["body", "duration"]),
    ({"duration": 1.0, "dt": -0.01}, ["body", "dt"]),
    ({"duration": 1.0, "dt": 0.01, "control": {"kind": "pd"}}, ["body", "control", "q_ref"]),
    ({"duration": 1.0, "dt": 0.01, "control": {"kind": "fly"}}, ["body", "control", "kind"]),
    ({"duration": 1.0, "dt": 0.01, "control": {"kind": "constant", "tau": [1.0]}}, ["body", "control", "tau"]),
])
def test_simulate_bad_input_is_422(client, body, loc):
    r = client.post("/v1/dynamics/simulate", json={"robot": "planar_2r", "q0": [0, 0], "qd0": [0, 0], **body})
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"][:len(loc)] == loc


def test_christoffel_of_overflowing_q_is_422(client):
    r = client.post("/v1/dynamics/christoffel", json={"robot": "ppp", "q": [1e308, 1e308, 1e308]})
    assert r.status_code == 422, r.text                     # was a 200 of NaN (null) symbols
    assert r.json()["detail"][0]["loc"] == ["body", "q"]


def test_forward_with_singular_inertia_names_the_massless_link(client):
    massless = {"sigma": 0, "mass": 0, "com": [0, 0, 0], "inertia": [[0, 0, 0], [0, 0, 0], [0, 0, 0]]}
    heavy = {"sigma": 0, "a": 0.5, "mass": 2.0, "com": [0.25, 0, 0],
             "inertia": [[0.01, 0, 0], [0, 0.02, 0], [0, 0, 0.02]]}
    robot = {"name": "tip_massless", "joints": [heavy, dict(massless, a=0.5)]}
    r = client.post("/v1/dynamics/forward", json={"robot": robot, "q": [0.1, 0.2], "qd": [0, 0], "tau": [0, 0]})
    assert r.status_code == 422, r.text                     # was "q̈ overflows … joint values too large"
    detail = r.json()["detail"][0]
    assert detail["loc"] == ["body", "robot", "joints", 1, "mass"]
    assert "A(q) is singular" in detail["msg"]
    sim = client.post("/v1/dynamics/simulate", json={"robot": robot, "q0": [0.1, 0.2], "qd0": [0, 0],
                                                     "duration": 0.1, "dt": 0.01})
    assert sim.status_code == 422 and sim.json()["detail"][0]["loc"] == ["body", "robot", "joints", 1, "mass"]
