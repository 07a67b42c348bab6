"""Benchmark of the forward geometric model (issue 2), run by hand:

    .venv/bin/python bench/bench_geometric.py

Each figure stands beside its baseline measured in the same run: pinocchio's own forward kinematics for
the single and batched FK, a constant FastAPI endpoint (the HTTP floor) for POST /v1/fk. Medians over
repeated runs; the results replace the "geometric" section of bench/RESULTS.md.
"""
from __future__ import annotations

import http.client
import socket
import sys
import threading
import time
from pathlib import Path

import numpy as np
import orjson
import pinocchio as pin
import uvicorn

from server.api.app import create_app
from server.models.arm.geometric import forward, forward_batch, tool_transform
from server.models.engine import pinocchio_model
from server.models.presets import load_preset

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import call_seconds, interleaved_medians, load_average, median_seconds, write_section  # noqa: E402

REPEAT = 15


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def http_medians(requests: dict[str, tuple[str, bytes]], count: int = 400) -> dict[str, float]:
    app = create_app()

    @app.post("/bench/floor")
    def floor() -> dict:
        return {"status": "ok"}

    port = free_port()
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    while not server.started:
        time.sleep(0.05)
    out = {}
    connection = http.client.HTTPConnection("127.0.0.1", port)  # one keep-alive connection, a lean client

    def post(path: str, body: bytes) -> None:
        connection.request("POST", path, body=body, headers={"content-type": "application/json"})
        response = connection.getresponse()
        response.read()
        if response.status != 200:
            raise RuntimeError(f"{path}: HTTP {response.status}")

    for name, (path, body) in requests.items():
        for _ in range(20):
            post(path, body)
        out[name] = float(np.median(call_seconds(lambda: post(path, body), [()] * count)))
    connection.close()
    server.should_exit = True
    thread.join(timeout=5)
    return out


def main() -> None:
    robot = load_preset("puma560")
    rng = np.random.default_rng(0)
    q = rng.uniform(robot.q_lower, robot.q_upper)
    pr = pinocchio_model(robot)

    def pinocchio_fk():
        pin.forwardKinematics(pr.model, pr.data, q)
        return pin.updateFramePlacement(pr.model, pr.data, pr.tool_frame_id).homogeneous

    single, single_pin = interleaved_medians([lambda: tool_transform(robot, q), pinocchio_fk], 2000, 3 * REPEAT)
    load = load_average()
    full = median_seconds(lambda: forward(robot, q), 200, REPEAT)

    Q = rng.uniform(robot.q_lower, robot.q_upper, size=(10_000, 6))
    batch = median_seconds(lambda: forward_batch(robot, Q), 5, repeat=9)

    def pinocchio_loop():
        for row in Q:
            pin.forwardKinematics(pr.model, pr.data, row)
            pin.updateFramePlacement(pr.model, pr.data, pr.tool_frame_id)
    batch_pin = median_seconds(pinocchio_loop, 1, repeat=5)

    fk_body = orjson.dumps({"robot": "puma560", "q": q.tolist()})
    batch_body = orjson.dumps({"robot": "puma560", "q": Q[:1000].tolist()})
    http = http_medians({"floor": ("/bench/floor", fk_body), "fk": ("/v1/fk", fk_body),
                         "fk_batch": ("/v1/fk/batch", batch_body)})

    rows = [
        ("single FK, world → tool (Puma 560), validated", f"{single * 1e6:.2f} µs",
         f"pinocchio forwardKinematics + frame: {single_pin * 1e6:.2f} µs", f"{single / single_pin:.2f}×",
         f"≤ 2× (issue 15): {'met' if single / single_pin <= 2 else 'missed'}"),
        ("full forward model (all T_{i-1,i} and frames, the course's product)", f"{full * 1e6:.1f} µs", "—", "—", "—"),
        ("batched FK, 10 000 configurations", f"{10_000 / batch / 1e6:.2f} M configs/s ({batch * 1e3:.2f} ms)",
         f"pinocchio, Python loop: {10_000 / batch_pin / 1e6:.3f} M configs/s", f"{batch_pin / batch:.1f}× faster", "≥ 1.2 M/s"),
        ("POST /v1/fk round trip", f"{http['fk'] * 1e3:.3f} ms", f"constant endpoint: {http['floor'] * 1e3:.3f} ms",
         f"{http['fk'] / http['floor']:.2f}×", "≤ 1.5×"),
        ("POST /v1/fk/batch, 1000 configurations", f"{http['fk_batch'] * 1e3:.2f} ms", "—", "—", "≤ 5 ms"),
    ]
    table = ["| measure | this project | baseline (same run) | ratio | target |", "|---|---|---|---|---|"]
    table += [f"| {' | '.join(r)} |" for r in rows]
    section = "\n".join([
        "## Forward geometric model (issue 2)",
        f"Run: `.venv/bin/python bench/bench_geometric.py`, {time.strftime('%Y-%m-%d %H:%M')}, "
        f"2-core machine shared with other jobs (load average {load:.1f} during the single FK), medians: compare the "
        "ratios, not the absolute times. HTTP over loopback, one keep-alive connection of the standard library's "
        "http.client (the same client for the floor and the measures).",
        "",
        *table,
        "",
        "The single FK and its baseline are timed interleaved (the machine's load weighs on both alike). Ours is the",
        "public `tool_transform`, q validated: a float64 q is checked (size, finite, within ±MAX_MAGNITUDE) in the",
        "compiled pass that computes the pose (`server/models/engine/checked.py`), anything else by the Python check",
        "that names the fault. The full forward model and the batch run the course's DHM product, compiled",
        "(`server/models/engine/kernels.py`): the batch is one compiled loop over the configurations.",
    ])
    write_section("geometric", section)
    print(section)

if __name__ == "__main__":
    main()
