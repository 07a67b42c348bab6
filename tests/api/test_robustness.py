"""Issue 12's seed corpus: every bad input found by hand is a fast, clear 4xx (never a 500), errors echo a short
prefix of the input at most, and saved robots go through the durable store (owner token, quota, size bound)."""
from __future__ import annotations

import time

import pytest
from fastapi.routing import APIRoute

from server.api.routing import OrjsonRoute
from server.storage import RobotStore, use_store
from server.storage import robots as robot_store
from server.storage.database import SQLiteDatabase

FAST_S = 1.0                       # s: a refusal is answered at once
JSON = {"content-type": "application/json"}
XML = {"content-type": "application/xml"}


def _refused(response, status: int = 422) -> dict:
    assert response.status_code == status, response.text[:500]
    return response.json()


def test_a_ragged_matrix_value_is_a_422_naming_value(client):
    body = {"from": "matrix", "value": [[1.0, 0.0, 0.0], [0.0, 1.0], [0.0, 0.0, 1.0]], "to": "rpy"}
    detail = _refused(client.post("/v1/rotations/convert", json=body))["detail"]
    assert detail[0]["loc"] == ["body", "value"] and "same length" in detail[0]["msg"]


@pytest.mark.parametrize("depth", [500, 1000, 1023, 1024, 1025, 100_000])
@pytest.mark.parametrize("path", ["/v1/fk", "/v1/rotations/convert", "/v1/robots"])
def test_deeply_nested_json_is_a_fast_422(client, path, depth):
    body = '{"robot": "planar_2r", "q": ' + "[" * depth + "]" * depth + "}"
    start = time.perf_counter()
    response = client.post(path, content=body, headers=JSON)
    assert time.perf_counter() - start < FAST_S
    _refused(response)
    assert len(response.content) < 2000


@pytest.mark.parametrize("body", [
    {"robot": "planar_2r", "q": [True, 0.1]},
    {"robot": "planar_2r", "q": [0.1, False]},
    {"robot": {"joints": [{"sigma": True}]}, "q": [0.1]},
    {"robot": {"joints": [{"sigma": 0, "a": True}]}, "q": [0.1]},
    {"robot": {"joints": [{"sigma": 0, "inertia": [[1, 0, 0], [0, True, 0], [0, 0, 1]]}]}, "q": [0.1]},
    {"robot": {"joints": [{"sigma": 0}], "tool": {"xyz": [0, 0, True]}}, "q": [0.1]},
])
def test_a_boolean_where_a_number_is_expected_is_a_422(client, body):
    detail = _refused(client.post("/v1/fk", json=body))["detail"]
    assert isinstance(detail[0]["input"], bool)


def test_booleans_are_refused_in_batches_rotations_and_saves_too(client):
    _refused(client.post("/v1/fk/batch", json={"robot": "planar_2r", "q": [[0.0, 0.0], [0.1, True]]}))
    _refused(client.post("/v1/rotations/convert", json={"from": "rpy", "value": [True, 0.0, 0.0], "to": "matrix"}))
    _refused(client.post("/v1/robots", json={"robot": {"joints": [{"sigma": False}]}}))


def test_integers_still_count_as_numbers(client):
    assert client.post("/v1/fk", json={"robot": "planar_2r", "q": [0, 1]}).status_code == 200
    assert client.post("/v1/fk", json={"robot": {"joints": [{"sigma": 1, "a": 1}]}, "q": [0]}).status_code == 200


def test_every_operation_with_a_json_body_is_validated_by_the_strict_route(app, contract):
    loose = [route.path for route in contract.operations(app)
             if isinstance(route, APIRoute) and route.dependant.body_params and not isinstance(route, OrjsonRoute)]
    assert loose == []


_FK = '{"robot": "planar_2r", "q": [0.1, 0.2]}'


@pytest.mark.parametrize("raw", [_FK.encode("utf-16"), _FK.encode("utf-16-le"), _FK.encode("utf-16-be"),
                                 _FK.replace("planar_2r", "plan\xe9r").encode("latin-1"), b"\xff\xfe\xfd", b"{\x80}"])
def test_a_json_body_that_is_not_utf8_is_a_422_saying_so(client, raw):
    detail = _refused(client.post("/v1/fk", content=raw, headers=JSON))["detail"]
    assert "UTF-8" in detail[0]["msg"]


@pytest.mark.parametrize("encoding", ["utf-16", "utf-16-le", "latin-1"])
def test_a_urdf_upload_that_is_not_utf8_is_a_422_saying_so(client, encoding):
    urdf = client.get("/v1/robots/scara/urdf").text.replace("<robot ", "<!-- \xe9t\xe9 --><robot ", 1)
    detail = _refused(client.post("/v1/robots/urdf", content=urdf.encode(encoding), headers=XML))["detail"]
    assert "UTF-8" in detail[0]["msg"]


def test_an_empty_urdf_upload_is_a_422(client):
    _refused(client.post("/v1/robots/urdf", content=b"", headers=XML))


def test_a_2mb_name_comes_back_as_a_short_prefix(client):
    response = client.post("/v1/robots", json={"robot": {"name": "x" * 2_000_000, "joints": [{"sigma": 0}]}})
    assert len(response.content) < 2000
    (error,) = _refused(response)["detail"]
    assert error["input"] == "x" * 100 + "…"


def test_a_huge_echoed_list_is_cut_too(client):
    response = client.post("/v1/fk", json={"robot": "planar_2r", "q": [0.5] * 100_000})
    assert len(_refused(response)["detail"][0]["input"]) <= 101 and len(response.content) < 2000


def test_non_finite_numbers_are_named_and_echoed_as_text(client):
    response = client.post("/v1/fk", content=b'{"robot": "planar_2r", "q": [NaN, 0.2]}', headers=JSON)
    assert _refused(response)["detail"][0]["input"] == "nan"


# saved robots, through the durable store


@pytest.fixture()
def store(tmp_path):
    own = RobotStore(SQLiteDatabase(tmp_path / "robots.sqlite3"))
    use_store(own)
    yield own
    use_store(None)


_ROBOT = {"name": "RP", "joints": [{"sigma": 0, "a": 0.5}, {"sigma": 1}]}


def test_a_save_answers_the_owner_token_once_and_the_token_deletes(client, store):
    saved = client.post("/v1/robots", json={"robot": _ROBOT})
    assert saved.status_code == 201
    robot_id, token = saved.json()["id"], saved.json()["token"]
    assert len(token) >= 20 and token not in client.get(f"/v1/robots/{robot_id}").text
    assert store.load(robot_id).structure == "RP"
    _refused(client.delete(f"/v1/robots/{robot_id}", headers={"X-Robot-Token": "not-" + token}), 403)
    assert client.get(f"/v1/robots/{robot_id}").status_code == 200          # still there
    assert client.delete(f"/v1/robots/{robot_id}", headers={"X-Robot-Token": token}).status_code == 204
    _refused(client.get(f"/v1/robots/{robot_id}"), 404)
    _refused(client.delete(f"/v1/robots/{robot_id}", headers={"X-Robot-Token": token}), 404)


def test_deleting_needs_the_token_header(client, store):
    robot_id = client.post("/v1/robots", json={"robot": _ROBOT}).json()["id"]
    _refused(client.delete(f"/v1/robots/{robot_id}"))


def test_a_urdf_save_answers_a_token_too(client, store):
    urdf = client.get("/v1/robots/scara/urdf").content
    saved = client.post("/v1/robots/urdf", content=urdf, headers=XML)
    assert saved.status_code == 201
    assert client.delete(f"/v1/robots/{saved.json()['id']}",
                         headers={"X-Robot-Token": saved.json()["token"]}).status_code == 204


def test_over_the_quota_is_a_429_with_retry_after(client, store, monkeypatch):
    monkeypatch.setattr(robot_store, "MAX_SAVES_PER_HOUR", 2)
    for _ in range(2):
        assert client.post("/v1/robots", json={"robot": _ROBOT}).status_code == 201
    refused = client.post("/v1/robots", json={"robot": _ROBOT})
    assert "per hour" in _refused(refused, 429)["detail"]
    assert int(refused.headers["retry-after"]) > 0


def test_a_robot_over_the_store_bound_is_a_413_naming_it(client, store, monkeypatch):
    monkeypatch.setattr(robot_store, "MAX_ROBOT_BYTES", 100)
    refused = client.post("/v1/robots", json={"robot": _ROBOT})
    assert "at most 100 bytes" in _refused(refused, 413)["detail"]
