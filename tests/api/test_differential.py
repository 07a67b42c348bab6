"""REST: /v1/jacobian, /v1/ik, /v1/mdi, /v1/statics — field names, known values, stated failures, 422s."""
import math

import numpy as np
import pytest

from server.models.arm.geometric import tool_transform
from server.models.presets import load_preset


def _finite(obj):
    if isinstance(obj, dict):
        return all(_finite(v) for v in obj.values())
    if isinstance(obj, list):
        return all(_finite(v) for v in obj)
    return not isinstance(obj, float) or math.isfinite(obj)


def test_jacobian_planar_2r_known_values(client):
    r = client.post("/v1/jacobian", json={"robot": "planar_2r", "q": [0.0, math.pi / 2]})
    assert r.status_code == 200
    body = r.json()
    assert set(body) == {"J", "singular_values", "rank", "condition_number", "manipulability", "singular", "ellipsoid",
                         "det", "note", "kind", "task", "rows"}   # the names, and what the lab also shows
    np.testing.assert_allclose(body["J"], [[-0.3, -0.3], [0.4, 0.0]], atol=1e-12)
    assert body["manipulability"] == pytest.approx(0.12) and body["rank"] == 2 and not body["singular"]
    assert set(body["ellipsoid"]) == {"center", "axes", "radii"}
    np.testing.assert_allclose(body["ellipsoid"]["center"], [0.4, 0.3, 0.0], atol=1e-12)


def test_jacobian_at_a_singularity_is_finite_and_flagged(client):
    r = client.post("/v1/jacobian", json={"robot": "puma560", "q": [0, 0, 0, 0, 0, 0]})
    body = r.json()
    assert r.status_code == 200 and body["singular"] and _finite(body)
    r = client.post("/v1/jacobian", json={"robot": "planar_2r", "q": [0.3, 0.2], "kind": "analytic",
                                          "representation": "euler_zxz"})
    assert r.status_code == 200 and r.json()["singular"] and len(r.json()["J"]) == 6


def test_jacobian_projected_in_the_tool_frame(client):
    world = client.post("/v1/jacobian", json={"robot": "ur5", "q": [0.1] * 6}).json()["J"]
    tool = client.post("/v1/jacobian", json={"robot": "ur5", "q": [0.1] * 6, "frame": "tool"}).json()["J"]
    R = tool_transform(load_preset("ur5"), [0.1] * 6)[:3, :3]
    np.testing.assert_allclose(np.array(tool)[:3], R.T @ np.array(world)[:3], atol=1e-12)


def test_ik_analytic_all_solutions_and_numeric(client):
    robot = load_preset("puma560")
    q = [0.3, -0.8, 0.5, 0.4, 0.9, -0.2]
    T = tool_transform(robot, q).tolist()
    body = client.post("/v1/ik", json={"robot": "puma560", "target": {"T": T}}).json()
    assert set(body) == {"converged", "q", "solutions", "iterations", "error", "reason", "history", "method", "task",
                         "rows", "left_out", "residual", "all_solutions", "within_limits"}
    assert body["converged"] and len(body["solutions"]) >= 2
    for s in body["solutions"]:
        np.testing.assert_allclose(tool_transform(robot, s), T, atol=1e-9)
    body = client.post("/v1/ik", json={"robot": "puma560", "target": {"T": T}, "method": "dls"}).json()
    assert body["converged"] and len(body["solutions"]) == 1 and len(body["history"]) == body["iterations"]
    np.testing.assert_allclose(tool_transform(robot, body["q"]), T, atol=1e-8)


def test_ik_position_and_orientation_target(client):
    body = client.post("/v1/ik", json={"robot": "tx2_60", "target": {
        "position": [0.3, 0.1, 0.4], "orientation": {"representation": "rpy", "value": [math.pi, 0.0, 0.0]}}}).json()
    assert body["converged"]
    T = tool_transform(load_preset("tx2_60"), body["q"])
    np.testing.assert_allclose(T[:3, 3], [0.3, 0.1, 0.4], atol=1e-9)
    np.testing.assert_allclose(T[:3, :3], np.diag([1.0, -1.0, -1.0]), atol=1e-9)    # rpy (π, 0, 0) = Rot(x, π)


@pytest.mark.parametrize("method", ["analytic", "dls"])
def test_ik_unreachable_is_a_200_with_a_reason(client, method):
    r = client.post("/v1/ik", json={"robot": "puma560", "target": {"position": [5.0, 0.0, 0.0]}, "method": method,
                                    "max_iterations": 30, "restarts": 2})
    body = r.json()
    assert r.status_code == 200 and not body["converged"] and "out of reach" in body["reason"] and _finite(body)


def test_ik_bad_requests_are_422(client):
    bad_T = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 2, 0], [0, 0, 0, 1]]
    r = client.post("/v1/ik", json={"robot": "puma560", "target": {"T": bad_T}})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"][:3] == ["body", "target", "T"]
    r = client.post("/v1/ik", json={"robot": "puma560", "target": {"position": [0, 0, 0]}, "max_iterations": 10**9})
    assert r.status_code == 422
    r = client.post("/v1/ik", json={"robot": "puma560", "target": {"position": [0, 0, 0]}, "method": "magic"})
    assert r.status_code == 422


def test_mdi_pinv_null_space_and_dls(client):
    body = client.post("/v1/mdi", json={"robot": "planar_3r", "q": [0.3, 0.5, 0.2], "xdot": [0.1, 0.0],
                                        "method": "pinv", "qdot0": [1.0, -1.0, 0.5]}).json()
    assert set(body) == {"qdot", "residual", "compatible", "method", "note", "task", "rows"} and body["compatible"]
    np.testing.assert_allclose(body["residual"], [0, 0], atol=1e-12)
    body = client.post("/v1/mdi", json={"robot": "planar_2r", "q": [0.0, 0.0], "xdot": [0.1, 0.0],
                                        "method": "dls", "damping": 0.1}).json()
    assert not body["compatible"] and np.linalg.norm(body["qdot"]) <= 0.1 / 0.2 + 1e-12
    r = client.post("/v1/mdi", json={"robot": "planar_2r", "q": [0.0, 0.0], "xdot": [0.1, 0.0], "method": "inverse",
                                     "task": "full"})
    assert r.status_code == 422


def test_statics(client):
    body = client.post("/v1/statics", json={"robot": "planar_2r", "q": [0.0, 0.0], "wrench": [0, 1, 0, 0, 0, 0]}).json()
    np.testing.assert_allclose(body["tau"], [0.7, 0.3])
    r = client.post("/v1/statics", json={"robot": "planar_2r", "q": [0.0, 0.0], "wrench": [0, 1, 0]})
    assert r.status_code == 422


# --- regressions of the code review ---------------------------------------------------------------

def _loc(r):
    return r.json()["detail"][0]["loc"]


def test_ragged_weight_matrix_is_a_422_naming_weights(client):
    r = client.post("/v1/mdi", json={"robot": "panda", "q": [0.1] * 7, "xdot": [1, 0, 0, 0, 0, 0],
                                     "method": "weighted", "weights": [[1, 2], [3]]})
    assert r.status_code == 422 and _loc(r) == ["body", "weights"]


@pytest.mark.parametrize("method", ["analytic", "newton", "gradient", "pinv", "dls"])
def test_absurd_ik_target_is_refused_and_a_far_one_answers_finite_numbers(client, method):
    r = client.post("/v1/ik", json={"robot": "puma560", "target": {"position": [1e300, 0, 0]}, "method": method})
    assert r.status_code == 422 and _loc(r) == ["body", "target", "position"]
    r = client.post("/v1/ik", json={"robot": "planar_2r", "target": {"position": [1e300, 1e300, 0]}, "method": method})
    assert r.status_code == 422 and _loc(r) == ["body", "target", "position"]
    r = client.post("/v1/ik", json={"robot": "puma560", "target": {"position": [9e5, -9e4, 3e5]}, "method": method,
                                    "max_iterations": 20, "restarts": 1})
    body = r.json()
    assert r.status_code == 200 and not body["converged"] and _finite(body) and body["error"] > 9e5


def test_mdi_overflowing_velocity_is_a_422_naming_xdot(client):
    r = client.post("/v1/mdi", json={"robot": "puma560", "q": [0.1] * 6, "xdot": [1e308] * 6})
    assert r.status_code == 422 and _loc(r) == ["body", "xdot"]
    r = client.post("/v1/mdi", json={"robot": "puma560", "q": [0.1] * 6, "xdot": [1e300] * 6})
    assert r.status_code == 200 and _finite(r.json())


def test_ik_errors_name_the_target_fields_the_client_sent(client):
    T = [[1, 0, 0, 1e300], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    r = client.post("/v1/ik", json={"robot": "puma560", "target": {"T": T}})
    assert r.status_code == 422 and _loc(r) == ["body", "target", "T"]
    r = client.post("/v1/ik", json={"robot": "puma560", "target": {
        "position": [0.3, 0.0, 0.2], "orientation": {"representation": "rpy", "value": [1.0, 2.0]}}})
    assert r.status_code == 422 and _loc(r) == ["body", "target", "orientation", "value"]
    r = client.post("/v1/ik", json={"robot": "puma560", "target": {
        "position": [0.3, 0.0, 0.2], "orientation": {"representation": "quaternion", "value": [0, 0, 0, 0]}}})
    assert r.status_code == 422 and _loc(r) == ["body", "target", "orientation", "value"]


def test_a_wrong_q_is_refused_in_the_same_words_by_every_endpoint(client):
    answers = [client.post(path, json={"robot": "puma560", "q": [0.1] * 5, **extra}) for path, extra in (
        ("/v1/jacobian", {}), ("/v1/mdi", {"xdot": [0.1] * 6}), ("/v1/statics", {"wrench": [0.0] * 6}))]
    assert all(r.status_code == 422 and _loc(r) == ["body", "q"] for r in answers)
    assert len({r.json()["detail"][0]["msg"] for r in answers}) == 1


def test_jacobian_and_mdi_answers_come_from_the_model_functions(client):
    from server.models.arm import differential as d
    robot, q = load_preset("panda"), [0.1, -0.3, 0.2, -1.5, 0.1, 1.2, 0.4]
    body = client.post("/v1/jacobian", json={"robot": "panda", "q": q, "frame": 3, "task": "position"}).json()
    rep = d.jacobian_report(robot, q, "geometric", 3, "rpy", "position")
    np.testing.assert_allclose(body["J"], rep.J, atol=1e-12)
    np.testing.assert_allclose(body["ellipsoid"]["radii"], rep.velocity.radii, atol=1e-12)
    body = client.post("/v1/mdi", json={"robot": "panda", "q": q, "xdot": [0.1, 0.0, -0.1, 0.2]}).json()
    np.testing.assert_allclose(body["qdot"], d.solve_mdi(robot, q, [0.1, 0.0, -0.1, 0.2]).qdot, atol=1e-12)
    r = client.post("/v1/mdi", json={"robot": "panda", "q": q, "xdot": [0.1] * 5})
    assert r.status_code == 422 and _loc(r) == ["body", "xdot"]
    r = client.post("/v1/jacobian", json={"robot": "panda", "q": q, "frame": 9})
    assert r.status_code == 422 and _loc(r) == ["body", "frame"]


def test_statics_overflow_is_a_422_naming_the_wrench(client):
    r = client.post("/v1/statics", json={"robot": "planar_3r", "q": [0, 0, 0], "wrench": [1e308] * 6})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "wrench"]   # used to answer null


def test_weights_too_ill_conditioned_for_the_weighted_inverse_are_refused(client):
    body = {"robot": "planar_2r", "q": [0.3, 0.8], "xdot": [0.1, 0.1], "method": "weighted"}
    r = client.post("/v1/mdi", json={**body, "weights": [1e-17, 1]})     # used to miss ẋ, "compatible"
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "weights"]
    r = client.post("/v1/mdi", json={**body, "weights": [1e-12, 1]})     # ill-conditioned but exact
    assert r.status_code == 200 and np.abs(r.json()["residual"]).max() < 1e-12


def test_jacobian_reports_det_and_the_singularity_note_as_the_lab_does(client):
    body = client.post("/v1/jacobian", json={"robot": "planar_2r", "q": [0.3, 0.8], "task": "planar"}).json()
    # planar 2R (l1 = 0.4, l2 = 0.3): det J = l1·l2·sin q2
    assert body["det"] == pytest.approx(0.4 * 0.3 * math.sin(0.8), abs=1e-12)
    assert body["note"] == ""
    body = client.post("/v1/jacobian", json={"robot": "puma560", "q": [0] * 6, "kind": "analytic",
                                             "representation": "euler_zxz"}).json()
    assert body["singular"] and body["note"]
