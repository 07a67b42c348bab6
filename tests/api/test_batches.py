"""The batch operations (issue 15): /v1/fk/batch, /v1/jacobian/batch and /v1/ik/batch, in JSON and in .npy, run
in the batch worker processes (issue 12), each answer checked against the single-configuration operation or the
forward model, and each refusal as precise as the element-wise validation it replaces."""
from __future__ import annotations

import io
import os
import signal
from collections.abc import Callable

import numpy as np
import orjson
import pytest

from server.api import offload

NPY = "application/x-npy"
RNG = np.random.default_rng(7)


def npy_bytes(array: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, array)
    return buffer.getvalue()


def from_npy(content: bytes) -> np.ndarray:
    return np.load(io.BytesIO(content), allow_pickle=False)


@pytest.fixture(scope="module")
def puma(client):
    robot = client.get("/v1/robots/puma560").json()
    lower = np.array([j["q_min"] for j in robot["joints"]])
    upper = np.array([j["q_max"] for j in robot["joints"]])
    return lower + (upper - lower) * RNG.random((50, 6))


def test_each_pose_of_a_batch_is_the_single_forward_model(client, puma):
    batch = client.post("/v1/fk/batch", json={"robot": "puma560", "q": puma.tolist()})
    assert batch.status_code == 200
    T = np.array(batch.json()["T"])
    for k in (0, 17, 49):
        single = client.post("/v1/fk", json={"robot": "puma560", "q": puma[k].tolist()}).json()
        np.testing.assert_allclose(T[k], single["T"], atol=1e-12)
    np.testing.assert_allclose(batch.json()["positions"], T[:, :3, 3], atol=0)


def test_npy_in_and_out_is_the_json_answer(client, puma):
    as_json = np.array(client.post("/v1/fk/batch", json={"robot": "puma560", "q": puma.tolist()}).json()["T"])
    binary = client.post("/v1/fk/batch?robot=puma560", content=npy_bytes(puma),
                         headers={"content-type": NPY, "accept": NPY})
    assert binary.status_code == 200 and binary.headers["content-type"] == NPY
    T = from_npy(binary.content)
    assert T.dtype == np.float64 and T.shape == (50, 4, 4)
    np.testing.assert_array_equal(T, as_json)
    json_in = client.post("/v1/fk/batch", json={"robot": "puma560", "q": puma.tolist()}, headers={"accept": NPY})
    np.testing.assert_array_equal(from_npy(json_in.content), as_json)
    for layout in (puma.astype(">f8"), np.asfortranarray(puma)):          # big-endian, column-major
        other = client.post("/v1/fk/batch?robot=puma560", content=npy_bytes(layout), headers={"content-type": NPY})
        np.testing.assert_array_equal(other.json()["T"], as_json)
    float32 = client.post("/v1/fk/batch?robot=puma560", content=npy_bytes(puma.astype(np.float32)),
                          headers={"content-type": NPY})
    np.testing.assert_allclose(float32.json()["T"], as_json, atol=1e-5)


@pytest.mark.parametrize("body,loc,words", [
    (b"not numpy at all", ["body"], "not a .npy file"),
    (npy_bytes(np.array([["a", "b"]])), ["body"], "array of numbers"),
    (npy_bytes(np.array([[None, 1.0]], dtype=object)), ["body"], "not of dtype object"),
    (npy_bytes(np.zeros((3, 5))), ["body", "q"], "6 joint values"),
    (npy_bytes(np.full((2, 6), np.nan)), ["body", "q"], "finite"),
    (npy_bytes(np.zeros(6)), ["body", "q"], "one row of 6"),
    (npy_bytes(np.zeros((2, 6))).replace(b"(2, 6)", b"(9999999999, 6)"), ["body"], "needs 479999999952 bytes"),
    (npy_bytes(np.zeros((2, 6)))[:-8], ["body"], "needs 96 bytes of data; the body holds 88"),
])
@pytest.mark.parametrize("accept", ["application/json", NPY])      # in a batch worker, in a thread
def test_a_bad_npy_body_is_a_named_422(client, body, loc, words, accept):
    response = client.post("/v1/fk/batch?robot=puma560", content=body, headers={"content-type": NPY, "accept": accept})
    assert response.status_code == 422
    (error,) = response.json()["detail"]
    assert error["loc"] == loc and words in error["msg"]


def test_a_batch_of_compiled_passes_runs_in_a_thread_of_the_api_any_other_in_a_worker(client, puma, monkeypatch):
    """.npy in and out, or a JSON answer whose body the compiled reader reads: a thread; a JSON body the reader
    does not take (its key spelt with an escape: valid JSON all the same), or a JSON body answered in .npy: a
    batch worker. The answers are alike."""
    from server.api.routers import fk
    from server.models.arm.geometric import forward_batch
    from server.models.presets import load_preset

    sent = []

    async def counted(work, *args):
        sent.append(work.__name__)
        return await offload.in_worker(work, *args)

    monkeypatch.setattr(fk, "in_worker", counted)
    binary = client.post("/v1/fk/batch?robot=puma560", content=npy_bytes(puma), headers={"content-type": NPY, "accept": NPY})
    assert binary.status_code == 200 and sent == []
    np.testing.assert_array_equal(from_npy(binary.content), forward_batch(load_preset("puma560"), puma))
    assert client.post("/v1/fk/batch?robot=puma560", content=npy_bytes(puma), headers={"content-type": NPY}).status_code == 200
    read = client.post("/v1/fk/batch", json={"robot": "puma560", "q": puma.tolist()})
    assert read.status_code == 200 and sent == []
    assert client.post("/v1/fk/batch", json={"robot": "puma560", "q": puma.tolist()}, headers={"accept": NPY}).status_code == 200
    assert sent == ["fk_batch_reply"]
    escaped = orjson.dumps({"robot": "puma560", "q": puma.tolist()}).replace(b'"q"', b'"\\u0071"')
    worker = client.post("/v1/fk/batch", content=escaped, headers={"content-type": "application/json"})
    assert worker.status_code == 200 and sent == ["fk_batch_reply", "fk_batch_reply"]
    assert worker.content == read.content
    assert read.headers["content-length"] == str(len(read.content)) and "transfer-encoding" not in read.headers


def test_a_batch_read_in_a_thread_refuses_as_precisely_as_in_a_worker(client, puma):
    """An FK batch the compiled passes take is refused in its thread with the 422 a worker gives: an unknown field,
    a row of the wrong width, an unknown robot; a body whose rest is no JSON goes to a worker, which names it."""
    rows = puma.tolist()
    extra = client.post("/v1/fk/batch", json={"robot": "puma560", "q": rows, "speed": 1})
    assert extra.status_code == 422 and extra.json()["detail"][0]["loc"] == ["body", "speed"]
    narrow = client.post("/v1/fk/batch", json={"robot": "puma560", "q": [row[:5] for row in rows]})
    assert narrow.status_code == 422 and narrow.json()["detail"][0]["loc"][:2] == ["body", "q"]
    unknown = client.post("/v1/fk/batch", json={"robot": "no-such-robot", "q": rows})
    assert unknown.status_code == 404
    broken = orjson.dumps({"robot": "puma560", "q": rows})[:-1] + b', "x": }'
    malformed = client.post("/v1/fk/batch", content=broken, headers={"content-type": "application/json"})
    assert malformed.status_code == 422 and "malformed JSON" in malformed.json()["detail"][0]["msg"]


def test_the_batched_forward_model_leaves_the_gil_to_other_threads():
    """While one compiled loop over a large batch runs in a thread, this thread keeps running Python at a good
    part of its own pace (holding the GIL, the loop would leave it one switch interval, 5 ms, of ~60 ms)."""
    import threading
    import time

    from server.models.arm.geometric import forward_batch
    from server.models.engine import kernels
    from server.models.presets import load_preset

    robot = load_preset("puma560")
    ch = kernels.chain(robot)
    Q = RNG.uniform(-3, 3, (200_000, 6))
    out = np.empty((Q.shape[0], 4, 4))
    kernels.tool_poses(ch.C, ch.base, ch.tool, Q[:2], out[:2])        # compiled (or loaded) before the clock
    spans: list[float] = []

    def batch() -> None:
        start = time.perf_counter()
        kernels.tool_poses(ch.C, ch.base, ch.tool, Q, out)
        spans.append(time.perf_counter() - start)

    def pace(work: Callable[[], None]) -> float:
        """Steps per second of this thread's loop while ``work`` runs in another thread."""
        other = threading.Thread(target=work)
        steps, start = 0, time.perf_counter()
        other.start()
        while other.is_alive():
            steps += 1
        return steps / (time.perf_counter() - start)

    alone = pace(lambda: time.sleep(0.06))
    beside = pace(batch)
    np.testing.assert_array_equal(out[-1], forward_batch(robot, Q[-1:])[0])      # the batch ran to its end
    assert spans and beside > 0.3 * alone, (beside / alone, spans)



def test_where_the_robot_of_a_batch_goes(client):
    body = npy_bytes(np.zeros((2, 6)))
    missing = client.post("/v1/fk/batch", content=body, headers={"content-type": NPY})
    assert missing.status_code == 422 and missing.json()["detail"][0]["loc"] == ["query", "robot"]
    unknown = client.post("/v1/fk/batch?robot=no-such", content=body, headers={"content-type": NPY})
    assert unknown.status_code == 404 and "GET /v1/robots" in unknown.json()["detail"]
    both = client.post("/v1/fk/batch?robot=puma560", json={"robot": "puma560", "q": [[0.0] * 6]})
    assert both.status_code == 422 and both.json()["detail"][0]["loc"] == ["query", "robot"]
    text = client.post("/v1/fk/batch", content=b"q", headers={"content-type": "text/plain"})
    assert text.status_code == 422 and text.json()["detail"][0]["loc"] == ["header", "content-type"]


@pytest.mark.parametrize("q,loc,words", [
    ([[0.0, 0.0], [0.3, "x"]], ["body", "q", 1, 1], "valid number"),
    ([[0.0, 0.0], [0.3, True]], ["body", "q", 1, 1], "not a boolean"),
    ([[0.0, 0.0], [0.3]], ["body", "q", 1], "expected 2 joint values"),
    ([[0.0, 0.0], [0.3, 2e6]], ["body", "q"], "within ±1e+06"),
    ([[[0.0, 0.0]]], ["body", "q", 0, 0], "valid number"),
    ([], ["body", "q"], "at least 1"),
])
def test_a_json_batch_is_refused_element_by_element_as_before(client, q, loc, words):
    response = client.post("/v1/fk/batch", json={"robot": "planar_2r", "q": q})
    assert response.status_code == 422
    error = response.json()["detail"][0]
    assert error["loc"] == loc and words in error["msg"]


def test_each_jacobian_of_a_batch_is_the_single_one(client, puma):
    batch = client.post("/v1/jacobian/batch", json={"robot": "puma560", "q": puma[:5].tolist()})
    assert batch.status_code == 200
    J = np.array(batch.json()["J"])
    assert J.shape == (5, 6, 6)
    for k in range(5):
        single = client.post("/v1/jacobian", json={"robot": "puma560", "q": puma[k].tolist()}).json()
        np.testing.assert_allclose(J[k], single["J"], atol=1e-12)
    binary = client.post("/v1/jacobian/batch?robot=puma560", content=npy_bytes(puma[:5]),
                         headers={"content-type": NPY, "accept": NPY})
    np.testing.assert_array_equal(from_npy(binary.content), J)


def test_the_planar_2r_jacobians_by_hand(client):
    """v_y = (l_1 + l_2)·q̇_1 + l_2·q̇_2 stretched; at q_2 = π/2, v_x = −l_2·(q̇_1 + q̇_2), v_y = l_1·q̇_1."""
    J = np.array(client.post("/v1/jacobian/batch", json={"robot": "planar_2r",
                                                          "q": [[0.0, 0.0], [0.0, np.pi / 2]]}).json()["J"])
    np.testing.assert_allclose(J[0][[1, 5]], [[0.7, 0.3], [1.0, 1.0]], atol=1e-12)
    np.testing.assert_allclose(J[1][:2], [[-0.3, -0.3], [0.4, 0.0]], atol=1e-12)


def test_each_target_of_an_ik_batch_is_reached(client, puma):
    targets = np.array(client.post("/v1/fk/batch", json={"robot": "puma560", "q": puma[:20].tolist()}).json()["T"])
    far = np.eye(4)
    far[:3, 3] = [5.0, 0.0, 0.0]                                   # beyond the Puma's reach
    answer = client.post("/v1/ik/batch", json={"robot": "puma560", "targets": [*targets.tolist(), far.tolist()]})
    assert answer.status_code == 200
    result = answer.json()
    assert result["method"] == "analytic" and result["converged"] == [True] * 20 + [False]
    reached = np.array(client.post("/v1/fk/batch", json={"robot": "puma560", "q": result["q"][:20]}).json()["T"])
    np.testing.assert_allclose(reached, targets, atol=1e-7)
    numeric = client.post("/v1/ik/batch", json={"robot": "puma560", "targets": targets[:5].tolist(), "method": "dls",
                                                 "q0": puma[0].tolist(), "restarts": 5}).json()
    assert numeric["method"] == "dls" and all(numeric["converged"]) and numeric["iterations"][0] >= 0
    assert max(numeric["error"]) < 1e-8


def test_an_ik_batch_is_bounded_in_all(client):
    target = np.eye(4)
    target[:3, 3] = [0.4, 0.1, 0.3]
    heavy = client.post("/v1/ik/batch", json={"robot": "puma560", "targets": [target.tolist()] * 2000,
                                               "method": "dls", "restarts": 20})
    assert heavy.status_code == 422
    assert heavy.json()["detail"][0]["loc"] == ["body", "targets"] and "iterations in all" in heavy.json()["detail"][0]["msg"]
    not_a_frame = client.post("/v1/ik/batch", json={"robot": "puma560", "targets": [[[1.0, 0.0, 0.0]] * 4]})
    assert not_a_frame.status_code == 422 and not_a_frame.json()["detail"][0]["loc"][:3] == ["body", "targets", 0]


def test_a_worker_that_dies_is_a_503_and_then_replaced(client):
    client.post("/v1/jacobian/batch", json={"robot": "planar_2r", "q": [[0.0, 0.0]]})
    pool = offload._pool
    assert pool is not None
    for process in list(pool._processes.values()):
        os.kill(process.pid, signal.SIGKILL)
    refused = client.post("/v1/jacobian/batch", json={"robot": "planar_2r", "q": [[0.0, 0.0]]})
    assert refused.status_code == 503 and refused.headers["retry-after"]
    again = client.post("/v1/jacobian/batch", json={"robot": "planar_2r", "q": [[0.0, 0.0]]})
    assert again.status_code == 200 and np.allclose(again.json()["J"][0][1], [0.7, 0.3])
