"""The cheap models answer on the event loop (issue 18): a request to FK, J, a rotation, statics, the MDI or a
single IK attempt takes no hop to a worker thread (each hop costs tens of µs, and under load far more); a saved
robot (read from the database) and a large body take one hop; expensive work stays off the loop (a numeric IK
with restarts in a thread, a batch in a thread when compiled passes do all its work, else in a worker process). The answers and their 422s are the same on either path."""
from __future__ import annotations

from typing import Any

import anyio.to_thread
import numpy as np
import orjson
import pytest

from server.api.routing import INLINE_BODY_BYTES

Q6 = [0.1, -0.4, 0.3, 0.2, 0.5, -0.1]
T_REACHABLE = [[1.0, 0.0, 0.0, 0.4], [0.0, 1.0, 0.0, 0.2], [0.0, 0.0, 1.0, 0.3], [0.0, 0.0, 0.0, 1.0]]

CHEAP: list[tuple[str, dict[str, Any]]] = [
    ("/v1/fk", {"robot": "puma560", "q": Q6}),
    ("/v1/jacobian", {"robot": "puma560", "q": Q6}),
    ("/v1/rotations/convert", {"from": "rpy", "value": [0.1, 0.2, 0.3], "to": "quaternion"}),
    ("/v1/statics", {"robot": "puma560", "q": Q6, "wrench": [0, 0, -10, 0, 0, 0]}),
    ("/v1/mdi", {"robot": "puma560", "q": Q6, "xdot": [0.1, 0, 0, 0, 0, 0]}),
    ("/v1/ik", {"robot": "puma560", "target": {"position": [0.4, 0.2, 0.3]}, "method": "dls", "restarts": 0}),
    ("/v1/ik", {"robot": "puma560", "target": {"T": T_REACHABLE}, "method": "analytic"}),
]


@pytest.fixture
def hops(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """The names of the functions sent to a worker thread while the test runs (starlette's run_in_threadpool
    and FastAPI's sync endpoints both go through anyio.to_thread.run_sync)."""
    sent: list[str] = []
    run_sync = anyio.to_thread.run_sync

    async def counting(func, *args, **kwargs):
        inner = getattr(func, "func", func)                 # run_in_threadpool sends a functools.partial
        sent.append(getattr(inner, "__name__", repr(inner)))
        return await run_sync(func, *args, **kwargs)

    monkeypatch.setattr(anyio.to_thread, "run_sync", counting)
    return sent


@pytest.mark.parametrize("path,body", CHEAP, ids=[f"{p}:{b.get('method', '')}" for p, b in CHEAP])
def test_a_cheap_model_answers_without_a_thread_hop(client, hops, path, body):
    response = client.post(path, json=body)
    assert response.status_code == 200, response.text
    assert hops == []


def test_its_422_is_as_precise_on_the_loop(client, hops):
    response = client.post("/v1/fk", json={"robot": "puma560", "q": [0.1, 0.2, "x", 0.4, 0.5, 0.6]})
    assert response.status_code == 422 and hops == []
    (error,) = response.json()["detail"]
    assert error["loc"] == ["body", "q", 2] and error["input"] == "x"
    boolean = client.post("/v1/fk", json={"robot": "puma560", "q": [0.1, 0.2, True, 0.4, 0.5, 0.6]})
    assert boolean.status_code == 422 and boolean.json()["detail"][0]["loc"] == ["body", "q", 2]
    wrong_size = client.post("/v1/fk", json={"robot": "puma560", "q": [0.1, 0.2]})
    assert wrong_size.status_code == 422 and wrong_size.json()["detail"][0]["loc"] == ["body", "q"]
    unknown = client.post("/v1/fk", json={"robot": "no-such-robot", "q": [0.1]})
    assert unknown.status_code == 404 and "GET /v1/robots" in unknown.json()["detail"]


def test_a_saved_robot_is_read_in_one_hop(client, hops):
    planar = client.get("/v1/robots/planar_2r").json()
    saved = client.post("/v1/robots", json={"robot": planar})
    assert saved.status_code == 201, saved.text
    hops.clear()
    response = client.post("/v1/fk", json={"robot": saved.json()["id"], "q": [0.3, -0.5]})
    assert hops == ["resolve_robot"]
    inline = client.post("/v1/fk", json={"robot": planar, "q": [0.3, -0.5]})
    assert response.status_code == 200 and response.json() == inline.json()


def test_a_large_body_is_checked_off_the_loop_and_answered_alike(client, hops):
    body = {"robot": "puma560", "q": Q6, "orientation": "quaternion"}
    small = client.post("/v1/fk", json=body)
    padded = orjson.dumps(body).replace(b"{", b"{" + b" " * INLINE_BODY_BYTES, 1)
    large = client.post("/v1/fk", content=padded, headers={"content-type": "application/json"})
    assert len(padded) > INLINE_BODY_BYTES
    assert large.status_code == 200 and large.json() == small.json()
    assert hops == ["check"]


def test_restarts_and_batches_stay_off_the_loop(client, hops):
    ik = client.post("/v1/ik", json={"robot": "puma560", "target": {"position": [0.4, 0.2, 0.3]}, "method": "dls"})
    assert ik.status_code == 200 and ik.json()["converged"]
    assert hops == ["solve_ik"]
    hops.clear()
    batch = client.post("/v1/fk/batch", json={"robot": "puma560", "q": [Q6, [0.0] * 6]})
    assert batch.status_code == 200 and hops == ["fk_batch_compiled_reply"]       # compiled passes: a thread
    hops.clear()
    jacobians = client.post("/v1/jacobian/batch", json={"robot": "puma560", "q": [Q6, [0.0] * 6]})
    assert jacobians.status_code == 200 and hops == []      # a batch worker process (server.api.offload)
    single = client.post("/v1/fk", json={"robot": "puma560", "q": Q6}).json()
    np.testing.assert_allclose(batch.json()["T"][0], single["T"], atol=1e-12)


def test_a_body_without_content_type_takes_fastapis_own_path(client):
    response = client.post("/v1/fk", content=orjson.dumps({"robot": "puma560", "q": Q6}))
    assert response.status_code == 422          # FastAPI (strict content type) reads it as bytes, not JSON
