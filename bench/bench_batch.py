"""The REST batch path end to end (issue 15): POST /v1/fk/batch of 100 000 Puma 560 configurations to a live
uvicorn (warm: kernels and batch workers started), in JSON and in .npy, beside the in-process batch
(``forward_batch`` on the same array) measured in the same run. Writes its section of bench/RESULTS.md.
Run by hand: .venv/bin/python bench/bench_batch.py"""
from __future__ import annotations

import http.client
import io
import os
import sys
from pathlib import Path

import numpy as np
import orjson

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_http import serve  # noqa: E402
from common import interleaved_medians, load_average, median_seconds, write_section  # noqa: E402

from server.api.responses import JSONPieces  # noqa: E402
from server.models.arm.geometric import forward_batch  # noqa: E402
from server.models.presets import load_preset  # noqa: E402
from tests.api.live_load import free_port, start_api  # noqa: E402

CONFIGURATIONS = 100_000
REPEAT = 9
NPY = "application/x-npy"
NUMPY = orjson.OPT_SERIALIZE_NUMPY


def _post(port: int, path: str, body: bytes, headers: dict[str, str]) -> bytes:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=120)
    conn.request("POST", path, body, headers)
    response = conn.getresponse()
    content = response.read()
    conn.close()
    if response.status != 200:
        raise SystemExit(f"{path}: {response.status} {content[:200]!r}")
    return content


def main() -> None:
    robot = load_preset("puma560")
    Q = np.random.default_rng(0).uniform(-3, 3, (CONFIGURATIONS, 6)).round(6)
    json_body = orjson.dumps({"robot": "puma560", "q": Q.tolist()})
    buffer = io.BytesIO()
    np.save(buffer, Q)
    npy_body = buffer.getvalue()
    forward_batch(robot, Q[:2])
    T = forward_batch(robot, Q)
    orjson_answer = orjson.dumps({"positions": T[:, :3, 3].copy(), "T": T}, option=NUMPY)
    answer_sizes = {"json": len(orjson_answer), "npy": len(npy_body) - Q.nbytes + T.nbytes}
    proc, port = start_api()
    floor_port = free_port()
    floor = serve("bench.floor_app:app", floor_port)
    try:
        _post(port, "/v1/fk/batch", json_body, {"content-type": "application/json"})     # untimed
        in_process, json_s, npy_s, json_floor, npy_floor = interleaved_medians([
            lambda: forward_batch(robot, Q),
            lambda: _post(port, "/v1/fk/batch", json_body, {"content-type": "application/json"}),
            lambda: np.load(io.BytesIO(_post(port, "/v1/fk/batch?robot=puma560", npy_body,
                                             {"content-type": NPY, "accept": NPY}))),
            lambda: _post(floor_port, f"/bytes?n={answer_sizes['json']}", json_body, {}),
            lambda: _post(floor_port, f"/bytes?n={answer_sizes['npy']}", npy_body, {}),
        ], repeat=REPEAT)
        answer = _post(port, "/v1/fk/batch", json_body, {"content-type": "application/json"})
        check = np.load(io.BytesIO(_post(port, "/v1/fk/batch?robot=puma560", npy_body,
                                         {"content-type": NPY, "accept": NPY})))
    finally:
        for process in (proc, floor):
            process.terminate()
            process.wait(30)
    assert answer == orjson_answer, "the JSON answer is not orjson's text of the in-process batch"
    client_parse = median_seconds(lambda: orjson.loads(answer), repeat=REPEAT)
    encoding, by_orjson = interleaved_medians([
        lambda: JSONPieces.of({"positions": T[:, :3, 3], "T": T}),
        lambda: orjson.dumps({"positions": T[:, :3, 3].copy(), "T": T}, option=NUMPY),
    ], repeat=REPEAT)
    agree = float(np.abs(check - forward_batch(robot, Q)).max())
    rows = [
        ("in-process `forward_batch` (the baseline)", in_process, None, ""),
        (f"JSON in and out ({len(json_body) / 1e6:.1f} MB up, {len(answer) / 1e6:.0f} MB down)", json_s, 5, ""),
        (f".npy in and out ({len(npy_body) / 1e6:.1f} MB up, {check.nbytes / 1e6:.1f} MB down)", npy_s, 2, ""),
        ("floor: the JSON answer's encoding alone (server.api.json_text, a thread per core, in process)", encoding,
         None, ""),
        ("the same encoding by orjson (numpy arrays, one thread), for comparison", by_orjson, None, ""),
        ("floor: the JSON exchange's bytes alone (bench/floor_app.py /bytes, same uvicorn, no work)", json_floor,
         None, ""),
        ("floor: the .npy exchange's bytes alone (the same)", npy_floor, None, ""),
    ]
    lines = [
        f"POST /v1/fk/batch of {CONFIGURATIONS} Puma 560 configurations to a live uvicorn on 127.0.0.1 (kernels and "
        f"batch workers warm), one client (http.client), medians of {REPEAT} interleaved with the baseline's runs, "
        f"after one untimed: from the request to the answer's last byte (a JSON client then parses the answer: "
        f"orjson, {client_parse * 1e3:.0f} ms more; np.load of the .npy answer is inside). {os.cpu_count()} cores, "
        f"load average {load_average():.1f}. The JSON answer is byte for byte orjson's text of the in-process "
        f"batch; the .npy answer agrees with it to {agree:.1e}. The model runs once, on one thread, as in process: "
        f"the batch runs in a thread of the API process, its JSON body read and its answer written by compiled "
        f"passes that share the cores and leave the GIL (a body they do not take goes to a batch worker).",
        "",
        "| path | median | ratio to the in-process batch | goal | verdict |",
        "|---|---|---|---|---|",
    ]
    for label, seconds, goal, _ in rows:
        ratio = seconds / in_process
        verdict = "" if goal is None else ("met" if ratio <= goal else "missed")
        lines.append(f"| {label} | {seconds * 1e3:.0f} ms | {ratio:.1f} | {'' if goal is None else f'≤ {goal}'} | "
                     f"{verdict} |")
    least = in_process + encoding + json_floor
    lines += ["", f"What JSON costs whatever the server does: the model, the answer's encoding and the bytes' exchange "
                  f"add up to {least * 1e3:.0f} ms, {least / in_process:.1f}× the in-process batch, before the request "
                  f"is read or the answer is sent."]
    body = "## REST batch path, end to end (`bench/bench_batch.py`)\n\n" + "\n".join(lines)
    write_section("batch", body)
    print(body)


if __name__ == "__main__":
    main()
