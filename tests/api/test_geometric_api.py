"""REST API of the foundation: health, robots, /v1/fk, /v1/fk/batch, /v1/rotations/convert, bad input."""
import math

import numpy as np
import pytest

from server.models.arm.geometric import tool_transform
from server.models.presets import load_preset


def test_health(client):
    assert client.get("/health").json()["status"] == "ok"


def test_robot_list_and_description(client):
    robots = {r["id"]: r for r in client.get("/v1/robots").json()}
    assert robots["rrprrr"]["joints"] == "RRPRRR" and robots["rrprrr"]["dof"] == 6
    assert robots["ur5"]["source"] == "urdf"
    puma = client.get("/v1/robots/puma560").json()
    assert len(puma["joints"]) == 6 and puma["joints"][2]["a"] == pytest.approx(0.4318)
    # the description is accepted back inline and gives the same answer
    q = [0.1, -0.5, 0.4, 0.2, 0.3, -0.1]
    by_id = client.post("/v1/fk", json={"robot": "puma560", "q": q}).json()
    inline = client.post("/v1/fk", json={"robot": {k: puma[k] for k in ("name", "joints", "base", "tool")}, "q": q}).json()
    assert np.allclose(by_id["T"], inline["T"])
    assert client.get("/v1/robots/nope").status_code == 404


def test_urdf_export(client):
    response = client.get("/v1/robots/scara/urdf")
    assert response.status_code == 200 and response.headers["content-type"].startswith("application/xml")
    assert response.text.count('type="revolute"') == 3 and response.text.count('type="prismatic"') == 1


def test_fk_answers_the_forward_model(client):
    q = [0.3, -0.7]
    body = client.post("/v1/fk", json={"robot": "planar_2r", "q": q, "orientation": "quaternion"}).json()
    x = 0.4 * math.cos(0.3) + 0.3 * math.cos(-0.4)
    y = 0.4 * math.sin(0.3) + 0.3 * math.sin(-0.4)
    assert np.allclose(body["position"], [x, y, 0]) and np.allclose(np.array(body["T"])[:3, 3], [x, y, 0])
    assert len(body["frames"]) == 2 and len(body["transforms"]) == 2
    assert np.allclose(np.array(body["transforms"])[1][:3, 3], [0.4, 0, 0])
    assert body["orientation"]["representation"] == "quaternion"
    assert np.allclose(body["orientation"]["value"], [math.cos(-0.2), 0, 0, math.sin(-0.2)])


def test_fk_reports_a_singular_representation(client):
    body = client.post("/v1/fk", json={"robot": "planar_2r", "q": [0, 0], "orientation": "euler_zxz"}).json()
    assert body["orientation"]["singular"] is True and "t33" in body["orientation"]["note"]


def test_fk_batch_equals_single(client):
    robot = load_preset("tx2_60")
    Q = np.random.default_rng(0).uniform(robot.q_lower, robot.q_upper, size=(1000, 6))
    body = client.post("/v1/fk/batch", json={"robot": "tx2_60", "q": Q.tolist()}).json()
    assert len(body["T"]) == 1000
    for k in (0, 500, 999):
        assert np.allclose(body["T"][k], tool_transform(robot, Q[k]))
        assert np.allclose(body["positions"][k], tool_transform(robot, Q[k])[:3, 3])


def test_rotation_conversion(client):
    body = client.post("/v1/rotations/convert", json={"from": "axis_angle", "value": [0, 0, 1, math.pi / 2],
                                                       "to": "matrix"}).json()
    assert np.allclose(body["value"], [[0, -1, 0], [1, 0, 0], [0, 0, 1]]) and body["singular"] is False
    body = client.post("/v1/rotations/convert", json={"from": "matrix", "value": np.eye(3).tolist(),
                                                       "to": "axis_angle"}).json()
    assert body["singular"] is True and body["value"][3] == 0.0


BAD = [
    ("/v1/fk", {"robot": "planar_2r", "q": [0.0]}, ["body", "q"], "2 joints"),
    ("/v1/fk", {"robot": "planar_2r", "q": [0.0, 0.0], "orientation": "gibbs"}, ["body", "orientation"], "rpy"),
    ("/v1/fk", {"robot": {"joints": [{"sigma": 2}]}, "q": [0.0]}, ["body", "robot", "inline", "joints", 0, "sigma"], "0 or 1"),
    ("/v1/fk", {"robot": {"joints": [{"sigma": 0}] * 33}, "q": [0.0] * 33}, ["body", "robot", "inline", "joints"], "32"),
    ("/v1/fk", {"robot": {"joints": [{"sigma": 0, "q_min": 1, "q_max": 0}]}, "q": [0.0]},
     ["body", "robot", "joints", 0, "q_min"], "smaller"),
    ("/v1/fk", {"robot": "planar_2r"}, ["body", "q"], "required"),
    ("/v1/fk/batch", {"robot": "planar_2r", "q": [[0.0, 0.0]] * 100_001}, ["body", "q"], "100000"),
    ("/v1/rotations/convert", {"from": "rpy", "value": [0, 0], "to": "matrix"}, ["body", "value"], "3 numbers"),
    ("/v1/rotations/convert", {"from": "quaternion", "value": [0, 0, 0, 0], "to": "rpy"}, ["body", "value"], "non-zero"),
]


@pytest.mark.parametrize("path,payload,loc,reason", BAD)
def test_bad_input_is_a_422_naming_the_field(client, path, payload, loc, reason):
    response = client.post(path, json=payload)
    assert response.status_code == 422
    detail = response.json()["detail"]
    assert any(d["loc"][:len(loc)] == loc and reason in d["msg"] for d in detail), detail
    assert client.get("/health").status_code == 200


def test_non_finite_numbers_and_malformed_json(client):
    raw = b'{"robot": "planar_2r", "q": [NaN, Infinity]}'
    response = client.post("/v1/fk", content=raw, headers={"content-type": "application/json"})
    assert response.status_code == 422 and "finite" in response.text
    response = client.post("/v1/fk", content=b'{"robot": "planar_2r", "q": [0, ', headers={"content-type": "application/json"})
    assert response.status_code == 422 and response.json()["detail"][0]["type"] == "json_invalid"


@pytest.mark.parametrize("path", ["/v1/fk", "/v1/fk/batch"])
def test_a_number_too_long_to_read_is_a_422_not_a_500(client, path):
    """orjson refuses a 5000-digit integer (beyond a double) and Python's parser refuses to convert it (its
    4300-digit limit): a ValueError that was a 500."""
    q = b"[" + b"1" * 5000 + b", 0]"
    body = b'{"robot": "planar_2r", "q": ' + (b"[" + q + b"]" if path.endswith("batch") else q) + b"}"
    response = client.post(path, content=body, headers={"content-type": "application/json"})
    assert response.status_code == 422
    (error,) = response.json()["detail"]
    assert error["type"] == "json_invalid" and "too long" in error["msg"]


def test_unknown_robot_is_404(client):
    response = client.post("/v1/fk", json={"robot": "r2d2", "q": [0.0]})
    assert response.status_code == 404 and "r2d2" in response.json()["detail"]


def test_oversized_body_is_413_declared_or_streamed(client):
    response = client.post("/v1/fk", content=b" " * 16_000_001, headers={"content-type": "application/json"})
    assert response.status_code == 413

    def chunks():
        for _ in range(17):
            yield b" " * 1_000_000
    response = client.post("/v1/fk", content=chunks(), headers={"content-type": "application/json"})
    assert response.status_code == 413
    assert client.get("/health").status_code == 200


def test_openapi_documents_the_endpoints(client):
    paths = client.get("/openapi.json").json()["paths"]
    for path in ("/health", "/v1/robots", "/v1/robots/{robot_id}", "/v1/robots/{robot_id}/urdf", "/v1/fk",
                 "/v1/fk/batch", "/v1/rotations/convert"):
        assert path in paths


def test_saved_robot_is_usable_by_id(client):
    robot = {"name": "RP", "joints": [{"sigma": 0, "r": 0.3}, {"sigma": 1, "a": 0.2, "alpha": math.pi / 2}]}
    saved = client.post("/v1/robots", json={"robot": robot})
    assert saved.status_code == 201 and saved.json()["joints"] == "RP"
    robot_id = saved.json()["id"]
    by_id = client.post("/v1/fk", json={"robot": robot_id, "q": [0.4, 0.1]}).json()
    inline = client.post("/v1/fk", json={"robot": robot, "q": [0.4, 0.1]}).json()
    assert np.allclose(by_id["T"], inline["T"])
    assert client.get(f"/v1/robots/{robot_id}").json()["joints"][1]["sigma"] == 1


def test_uploaded_urdf_is_converted_and_saved(client):
    urdf = client.get("/v1/robots/scara/urdf").text
    saved = client.post("/v1/robots/urdf", content=urdf, headers={"content-type": "application/xml"})
    assert saved.status_code == 201 and saved.json()["joints"] == "RRPR"
    q = [0.3, -0.4, 0.1, 0.7]
    a = client.post("/v1/fk", json={"robot": saved.json()["id"], "q": q}).json()["T"]
    b = client.post("/v1/fk", json={"robot": "scara", "q": q}).json()["T"]
    assert np.allclose(a, b)
    bad = client.post("/v1/robots/urdf", content="<robot", headers={"content-type": "application/xml"})
    assert bad.status_code == 422 and "XML" in bad.json()["detail"][0]["msg"]


def test_representation_names_match_the_models():
    from typing import get_args

    from server.api.schemas import Representation
    from server.models.core.spatial import REPRESENTATIONS
    assert set(get_args(Representation)) == set(REPRESENTATIONS)


@pytest.mark.parametrize("payload,loc", [
    ({"robot": "planar_2r", "q": [[0, 0], [0]]}, ["body", "q", 1]),
    ({"robot": "planar_2r", "q": [[0, 0], [1e300, 0]]}, ["body", "q"]),
])
def test_bad_batches(client, payload, loc):
    response = client.post("/v1/fk/batch", json=payload)
    assert response.status_code == 422
    assert any(d["loc"][:len(loc)] == loc for d in response.json()["detail"]), response.json()


def test_overflowing_robot_is_refused_not_answered_with_null(client):
    robot = {"joints": [{"sigma": 1, "a": 1e308}], "tool": {"xyz": [1e308, 0, 0]}}
    response = client.post("/v1/fk", json={"robot": robot, "q": [1e308]})
    assert response.status_code == 422 and "null" not in response.text


def test_fk_gives_T_0n_without_base_and_tool(client):
    from server.models.arm.geometric import tool_transform
    from server.models.core.spatial import inverse_transform
    from server.models.presets import load_preset

    robot = load_preset("prrrrp")                      # a tool offset: T_0n ≠ T
    q = [0.2, 0.3, -0.4, 0.5, 0.1, 0.05]
    body = client.post("/v1/fk", json={"robot": "prrrrp", "q": q}).json()
    expected = inverse_transform(robot.base) @ tool_transform(robot, q) @ inverse_transform(robot.tool)
    np.testing.assert_allclose(body["T_0n"], expected, atol=1e-12)
