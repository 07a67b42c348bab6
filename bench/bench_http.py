"""REST cost per request against the HTTP floor (issue 18): the API and a bare FastAPI app (bench/floor_app.py),
each served by the same uvicorn (uvloop, httptools) on 127.0.0.1 and asked by the same clients: one keep-alive
http.client connection (medians), then 16 concurrent keep-alive clients, one process each (requests per second),
and the API again with ``--workers 2``. Writes its section of bench/RESULTS.md.
Run by hand: .venv/bin/python bench/bench_http.py"""
from __future__ import annotations

import http.client
import multiprocessing
import os
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import orjson

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import load_average, write_section  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
REQUESTS = 3000                  # per single-client median
CLIENTS = 16
CONCURRENT_S = 6.0               # each concurrent client's run
FK_BODY = orjson.dumps({"robot": "puma560", "q": [0.1, -0.4, 0.3, 0.2, 0.5, -0.1]})
HEADERS = {"Content-Type": "application/json"}


def serve(app: str, port: int, workers: int = 1) -> subprocess.Popen:
    """uvicorn serving ``app`` on 127.0.0.1:``port``, waiting until it answers."""
    env = {**os.environ, "ROBOLAB_DATA": tempfile.mkdtemp(prefix="robolab-bench-")}
    env.pop("ROBOLAB_DATABASE_URL", None)
    proc = subprocess.Popen([sys.executable, "-m", "uvicorn", app, "--host", "127.0.0.1", "--port", str(port),
                             "--log-level", "warning", "--workers", str(workers)],
                            cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    probe = "/floor" if "floor" in app else "/health"
    for _ in range(600):
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}{probe}", timeout=2):
                return proc
        except OSError:
            time.sleep(0.5)
    proc.kill()
    raise SystemExit(f"{app} did not start")


def _ask(conn: http.client.HTTPConnection, method: str, path: str, body: bytes | None) -> None:
    conn.request(method, path, body, HEADERS if body else {})
    response = conn.getresponse()
    response.read()
    if response.status != 200:
        raise SystemExit(f"{method} {path}: {response.status}")


def median_us(port: int, method: str, path: str, body: bytes | None = None) -> float:
    """Median latency of ``REQUESTS`` requests on one keep-alive connection, µs (after 200 untimed)."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    for _ in range(200):
        _ask(conn, method, path, body)
    samples = []
    for _ in range(REQUESTS):
        start = time.perf_counter()
        _ask(conn, method, path, body)
        samples.append(time.perf_counter() - start)
    conn.close()
    return statistics.median(samples) * 1e6


def _client(args: tuple[int, str, str, bytes | None, float]) -> int:
    port, method, path, body, start_at = args
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    _ask(conn, method, path, body)                  # connected before the clock starts
    time.sleep(max(0.0, start_at - time.monotonic()))
    until, done = start_at + CONCURRENT_S, 0
    while time.monotonic() < until:
        _ask(conn, method, path, body)
        done += 1
    conn.close()
    return done


def requests_per_s(port: int, method: str, path: str, body: bytes | None = None) -> float:
    """Requests per second answered to ``CLIENTS`` keep-alive clients (one process each) asking at once."""
    with multiprocessing.Pool(CLIENTS) as pool:
        start_at = time.monotonic() + 2.0           # CLOCK_MONOTONIC is one clock for every process
        counts = pool.map(_client, [(port, method, path, body, start_at)] * CLIENTS)
    return sum(counts) / CONCURRENT_S


def main() -> None:
    floor_port, api_port, api2_port = 8791, 8792, 8793
    floor, api = serve("bench.floor_app:app", floor_port), serve("server.api.app:app", api_port)
    try:
        rows = {
            "health": (median_us(api_port, "GET", "/health"), median_us(floor_port, "GET", "/floor")),
            "fk": (median_us(api_port, "POST", "/v1/fk", FK_BODY), median_us(floor_port, "POST", "/floor", FK_BODY)),
        }
        fk_rps = requests_per_s(api_port, "POST", "/v1/fk", FK_BODY)
        floor_rps = requests_per_s(floor_port, "POST", "/floor", FK_BODY)
        rows["health_again"] = (median_us(api_port, "GET", "/health"), median_us(floor_port, "GET", "/floor"))
    finally:
        for proc in (floor, api):
            proc.terminate()
            proc.wait(30)
    api2 = serve("server.api.app:app", api2_port, workers=2)
    try:
        fk_rps_2 = requests_per_s(api2_port, "POST", "/v1/fk", FK_BODY)
    finally:
        api2.terminate()
        api2.wait(30)
    report(rows, fk_rps, floor_rps, fk_rps_2)


def _verdict(met: bool) -> str:
    return "met" if met else "missed"


def report(rows: dict[str, tuple[float, float]], fk_rps: float, floor_rps: float, fk_rps_2: float) -> None:
    health, health_floor = (statistics.median(v) for v in zip(rows["health"], rows["health_again"]))
    fk, fk_floor = rows["fk"]
    lines = [
        f"One keep-alive client (http.client), {REQUESTS} requests per figure after 200 untimed, medians; then "
        f"{CLIENTS} keep-alive clients (one process each) for {CONCURRENT_S:.0f} s. uvicorn 0.54 (uvloop, httptools), "
        f"127.0.0.1, {os.cpu_count()} cores shared by server and clients, load average {load_average():.1f}. "
        "The floor is bench/floor_app.py: a bare FastAPI app, one `async def` endpoint returning a constant.",
        "",
        "| measure | this API | bare FastAPI async floor | ratio | goal | verdict |",
        "|---|---|---|---|---|---|",
        f"| GET /health median | {health:.0f} µs | {health_floor:.0f} µs | {health / health_floor:.2f} | ≤ 1.2 | "
        f"{_verdict(health / health_floor <= 1.2)} |",
        f"| POST /v1/fk (Puma 560, 6 joints) median | {fk:.0f} µs | {fk_floor:.0f} µs | {fk / fk_floor:.2f} | ≤ 1.5 | "
        f"{_verdict(fk / fk_floor <= 1.5)} |",
        f"| POST /v1/fk, {CLIENTS} clients, req/s | {fk_rps:.0f} | {floor_rps:.0f} | {fk_rps / floor_rps:.2f} | ≥ 0.6 | "
        f"{_verdict(fk_rps / floor_rps >= 0.6)} |",
        f"| POST /v1/fk, {CLIENTS} clients, req/s, `--workers 2` | {fk_rps_2:.0f} | (one process: {fk_rps:.0f}) | "
        f"{fk_rps_2 / fk_rps:.2f} | | |",
        "",
        "The /health row is the median of two passes (before and after the concurrent runs), each beside its floor.",
    ]
    body = "## REST cost per request (`bench/bench_http.py`)\n\n" + "\n".join(lines)
    write_section("http", body)
    print(body)


if __name__ == "__main__":
    main()
