"""REST: /v1/jacobian, /v1/ik, /v1/mdi, /v1/statics — field names, known values, stated failures, 422s."""
import math

import numpy as np
import pytest
from fastapi.testclient import TestClient

from server.api.app import create_app
from server.models.geometric import tool_transform
from server.models.robot import load_robot

client = TestClient(create_app())


def _finite(obj):
    if isinstance(obj, dict):
        return all(_finite(v) for v in obj.values())
    if isinstance(obj, list):
        return all(_finite(v) for v in obj)
    return not isinstance(obj, float) or math.isfinite(obj)


def test_jacobian_planar_2r_known_values():
    r = client.post("/v1/jacobian", json={"robot": "planar_2r", "q": [0.0, math.pi / 2]})
    assert r.status_code == 200
    body = r.json()
    assert set(body) == {"J", "singular_values", "rank", "condition_number", "manipulability", "singular", "ellipsoid"}
    np.testing.assert_allclose(body["J"], [[-0.3, -0.3], [0.4, 0.0]], atol=1e-12)
    assert body["manipulability"] == pytest.approx(0.12) and body["rank"] == 2 and not body["singular"]
    assert set(body["ellipsoid"]) == {"center", "axes", "radii"}
    np.testing.assert_allclose(body["ellipsoid"]["center"], [0.4, 0.3, 0.0], atol=1e-12)


def test_jacobian_at_a_singularity_is_finite_and_flagged():
    r = client.post("/v1/jacobian", json={"robot": "puma560", "q": [0, 0, 0, 0, 0, 0]})
    body = r.json()
    assert r.status_code == 200 and body["singular"] and _finite(body)
    r = client.post("/v1/jacobian", json={"robot": "planar_2r", "q": [0.3, 0.2], "kind": "analytic",
                                          "representation": "euler_zxz"})
    assert r.status_code == 200 and r.json()["singular"] and len(r.json()["J"]) == 6


def test_jacobian_projected_in_the_tool_frame():
    world = client.post("/v1/jacobian", json={"robot": "ur5", "q": [0.1] * 6}).json()["J"]
    tool = client.post("/v1/jacobian", json={"robot": "ur5", "q": [0.1] * 6, "frame": "tool"}).json()["J"]
    R = tool_transform(load_robot("ur5"), [0.1] * 6)[:3, :3]
    np.testing.assert_allclose(np.array(tool)[:3], R.T @ np.array(world)[:3], atol=1e-12)


def test_ik_analytic_all_solutions_and_numeric():
    robot = load_robot("puma560")
    q = [0.3, -0.8, 0.5, 0.4, 0.9, -0.2]
    T = tool_transform(robot, q).tolist()
    body = client.post("/v1/ik", json={"robot": "puma560", "target": {"T": T}}).json()
    assert set(body) == {"converged", "q", "solutions", "iterations", "error", "reason", "history"}
    assert body["converged"] and len(body["solutions"]) >= 2
    for s in body["solutions"]:
        np.testing.assert_allclose(tool_transform(robot, s), T, atol=1e-9)
    body = client.post("/v1/ik", json={"robot": "puma560", "target": {"T": T}, "method": "dls"}).json()
    assert body["converged"] and len(body["solutions"]) == 1 and len(body["history"]) == body["iterations"]


def test_ik_position_and_orientation_target():
    body = client.post("/v1/ik", json={"robot": "tx2_60", "target": {
        "position": [0.3, 0.1, 0.4], "orientation": {"representation": "rpy", "value": [math.pi, 0.0, 0.0]}}}).json()
    assert body["converged"]
    T = tool_transform(load_robot("tx2_60"), body["q"])
    np.testing.assert_allclose(T[:3, 3], [0.3, 0.1, 0.4], atol=1e-9)


@pytest.mark.parametrize("method", ["analytic", "dls"])
def test_ik_unreachable_is_a_200_with_a_reason(method):
    r = client.post("/v1/ik", json={"robot": "puma560", "target": {"position": [5.0, 0.0, 0.0]}, "method": method,
                                    "max_iterations": 30, "restarts": 2})
    body = r.json()
    assert r.status_code == 200 and not body["converged"] and "out of reach" in body["reason"] and _finite(body)


def test_ik_bad_requests_are_422():
    bad_T = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 2, 0], [0, 0, 0, 1]]
    r = client.post("/v1/ik", json={"robot": "puma560", "target": {"T": bad_T}})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"][:3] == ["body", "target", "T"]
    r = client.post("/v1/ik", json={"robot": "puma560", "target": {"position": [0, 0, 0]}, "max_iterations": 10**9})
    assert r.status_code == 422
    r = client.post("/v1/ik", json={"robot": "puma560", "target": {"position": [0, 0, 0]}, "method": "magic"})
    assert r.status_code == 422


def test_mdi_pinv_null_space_and_dls():
    body = client.post("/v1/mdi", json={"robot": "planar_3r", "q": [0.3, 0.5, 0.2], "xdot": [0.1, 0.0],
                                        "method": "pinv", "qdot0": [1.0, -1.0, 0.5]}).json()
    assert set(body) == {"qdot", "residual", "compatible"} and body["compatible"]
    np.testing.assert_allclose(body["residual"], [0, 0], atol=1e-12)
    body = client.post("/v1/mdi", json={"robot": "planar_2r", "q": [0.0, 0.0], "xdot": [0.1, 0.0],
                                        "method": "dls", "damping": 0.1}).json()
    assert not body["compatible"] and np.linalg.norm(body["qdot"]) <= 0.1 / 0.2 + 1e-12
    r = client.post("/v1/mdi", json={"robot": "planar_2r", "q": [0.0, 0.0], "xdot": [0.1, 0.0], "method": "inverse",
                                     "task": "full"})
    assert r.status_code == 422


def test_statics():
    body = client.post("/v1/statics", json={"robot": "planar_2r", "q": [0.0, 0.0], "wrench": [0, 1, 0, 0, 0, 0]}).json()
    np.testing.assert_allclose(body["tau"], [0.7, 0.3])
    r = client.post("/v1/statics", json={"robot": "planar_2r", "q": [0.0, 0.0], "wrench": [0, 1, 0]})
    assert r.status_code == 422
