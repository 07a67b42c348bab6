"""A live API under load, for tests/api/test_live_admission.py and bench/bench_admission.py: uvicorn on
127.0.0.1, 40 symbolic derivations and 4 batches of 100 000 configurations in flight while ``/health`` is timed."""
from __future__ import annotations

import http.client
import json
import os
import random
import socket
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from dataclasses import dataclass, field
from pathlib import Path

import orjson

ROOT = Path(__file__).resolve().parents[2]
START_TIMEOUT_S = 600.0          # the server loads its kernels, and its batch workers theirs, before it listens
SYMBOLIC_REQUESTS = 40
BATCHES = 4
BATCH_CONFIGURATIONS = 100_000
HEALTH_PROBES = 200
PROBE_INTERVAL_S = 0.02
REQUEST_TIMEOUT_S = 120.0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_api() -> tuple[subprocess.Popen, int]:
    """uvicorn serving server.api.app:app on a free port of 127.0.0.1, its own data directory, warmed up as
    ``robolab serve`` starts it; waits for /health."""
    port = free_port()
    env = {**os.environ, "ROBOLAB_DATA": tempfile.mkdtemp(prefix="robolab-live-")}
    env.pop("ROBOLAB_DATABASE_URL", None)
    env.pop("ROBOLAB_SKIP_WARMUP", None)        # started as in production: kernels and batch workers warm
    proc = subprocess.Popen([sys.executable, "-m", "uvicorn", "server.api.app:app", "--host", "127.0.0.1",
                             "--port", str(port), "--log-level", "warning"], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + START_TIMEOUT_S
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/health", timeout=2) as r:
                if r.status == 200:
                    return proc, port
        except OSError:
            time.sleep(0.5)
    proc.kill()
    raise AssertionError("the API did not answer /health")


def post(port: int, path: str, body: bytes, timeout: float = REQUEST_TIMEOUT_S) -> tuple[int, dict[str, str]]:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout)
    try:
        conn.request("POST", path, body, {"Content-Type": "application/json"})
        response = conn.getresponse()
        response.read()
        return response.status, {k.lower(): v for k, v in response.getheaders()}
    finally:
        conn.close()


def batch_body(n: int = BATCH_CONFIGURATIONS) -> bytes:
    rng = random.Random(12)
    q = [[round(rng.uniform(-3, 3), 6) for _ in range(6)] for _ in range(n)]
    return orjson.dumps({"robot": "puma560", "q": q})


def children(pid: int) -> list[int]:
    """The processes ``pid`` started (its batch and symbolic workers), from /proc."""
    found: list[int] = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        found += [int(c) for c in (task / "children").read_text().split()]
    return found


def peak_rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return float("nan")


@dataclass
class LoadResult:
    health_ms: list[float] = field(default_factory=list)
    statuses: dict[str, list[int]] = field(default_factory=lambda: {"symbolic": [], "batch": []})
    refusals_without_retry_after: int = 0
    batch_body_mb: float = 0.0
    wall_s: float = 0.0

    def p(self, q: float) -> float:
        ordered = sorted(self.health_ms)
        return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def run_load(port: int) -> LoadResult:
    """Send the symbolic derivations and the batches from threads, time /health meanwhile (bounded: a fixed number
    of probes, every request with a timeout)."""
    result = LoadResult()
    body = batch_body()
    result.batch_body_mb = len(body) / 1e6
    post(port, "/v1/fk/batch", orjson.dumps({"robot": "puma560", "q": [[0.0] * 6]}))     # kernels compiled
    symbolic = json.dumps({"robot": "puma560"}).encode()
    lock = threading.Lock()

    def send(kind: str, path: str, payload: bytes) -> None:
        try:
            status, headers = post(port, path, payload)
        except OSError:
            status, headers = 599, {}
        with lock:
            result.statuses[kind].append(status)
            if status == 503 and "retry-after" not in headers:
                result.refusals_without_retry_after += 1

    threads = [threading.Thread(target=send, args=("symbolic", "/v1/symbolic/jacobian", symbolic))
               for _ in range(SYMBOLIC_REQUESTS)]
    threads += [threading.Thread(target=send, args=("batch", "/v1/fk/batch", body)) for _ in range(BATCHES)]
    start = time.perf_counter()
    for thread in threads:
        thread.start()
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    for _ in range(HEALTH_PROBES):
        t0 = time.perf_counter()
        conn.request("GET", "/health")
        response = conn.getresponse()
        response.read()
        result.health_ms.append((time.perf_counter() - t0) * 1000)
        assert response.status == 200
        time.sleep(PROBE_INTERVAL_S)
    conn.close()
    for thread in threads:
        thread.join(REQUEST_TIMEOUT_S)
    result.wall_s = time.perf_counter() - start
    return result
