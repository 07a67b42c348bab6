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
from common import interleaved_medians, load_average, median_seconds, write_section  # noqa: E402

from server.models.arm.geometric import forward_batch  # noqa: E402
from server.models.presets import load_preset  # noqa: E402
from tests.api.live_load import start_api  # noqa: E402

CONFIGURATIONS = 100_000
REPEAT = 5
NPY = "application/x-npy"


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
    proc, port = start_api()
    try:
        _post(port, "/v1/fk/batch", json_body, {"content-type": "application/json"})     # untimed
        in_process, json_s, npy_s = interleaved_medians([
            lambda: forward_batch(robot, Q),
            lambda: _post(port, "/v1/fk/batch", json_body, {"content-type": "application/json"}),
            lambda: np.load(io.BytesIO(_post(port, "/v1/fk/batch?robot=puma560", npy_body,
                                             {"content-type": NPY, "accept": NPY}))),
        ], repeat=REPEAT)
        answer = _post(port, "/v1/fk/batch", json_body, {"content-type": "application/json"})
        check = np.load(io.BytesIO(_post(port, "/v1/fk/batch?robot=puma560", npy_body,
                                         {"content-type": NPY, "accept": NPY})))
    finally:
        proc.terminate()
        proc.wait(30)
    client_parse = median_seconds(lambda: orjson.loads(answer), repeat=REPEAT)
    agree = float(np.abs(check - forward_batch(robot, Q)).max())
    rows = [
        ("in-process `forward_batch` (the baseline)", in_process, None, ""),
        (f"JSON in and out ({len(json_body) / 1e6:.1f} MB up, {len(answer) / 1e6:.0f} MB down)", json_s, 5, ""),
        (f".npy in and out ({len(npy_body) / 1e6:.1f} MB up, {check.nbytes / 1e6:.1f} MB down)", npy_s, 2, ""),
    ]
    lines = [
        f"POST /v1/fk/batch of {CONFIGURATIONS} Puma 560 configurations to a live uvicorn on 127.0.0.1 (kernels and "
        f"batch workers warm), one client (http.client), medians of {REPEAT} interleaved with the baseline's runs, "
        f"after one untimed: from the request to the answer's last byte (a JSON client then parses the answer: "
        f"orjson, {client_parse * 1e3:.0f} ms more; np.load of the .npy answer is inside). {os.cpu_count()} cores, "
        f"load average {load_average():.1f}. The .npy answer agrees with the in-process batch to {agree:.1e}.",
        "",
        "| path | median | ratio to the in-process batch | goal | verdict |",
        "|---|---|---|---|---|",
    ]
    for label, seconds, goal, _ in rows:
        ratio = seconds / in_process
        verdict = "" if goal is None else ("met" if ratio <= goal else "missed")
        lines.append(f"| {label} | {seconds * 1e3:.0f} ms | {ratio:.1f} | {'' if goal is None else f'≤ {goal}'} | "
                     f"{verdict} |")
    body = "## REST batch path, end to end (`bench/bench_batch.py`)\n\n" + "\n".join(lines)
    write_section("batch", body)
    print(body)


if __name__ == "__main__":
    main()
