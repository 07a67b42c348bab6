"""`robolab serve`, the one command of the README: it compiles the kernels, then serves the REST API and the
lab from one process, and a solve answers at once."""
import json
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
START_TIMEOUT = 180.0           # s: a cold numba cache compiles for ~20 s on this machine


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _get(url: str) -> tuple[int, bytes]:
    with urllib.request.urlopen(url, timeout=5) as r:
        return r.status, r.read()


def _post(port: int, path: str, payload: dict) -> dict:
    request = urllib.request.Request(f"http://127.0.0.1:{port}{path}", json.dumps(payload).encode(),
                                     {"Content-Type": "application/json"})
    with urllib.request.urlopen(request, timeout=10) as r:
        return json.loads(r.read())


def _serve(*options: str) -> tuple[subprocess.Popen, int, int]:
    """Start `robolab serve` on free ports and wait until /health answers: (process, API port, lab port)."""
    api, lab = _free_port(), _free_port()
    proc = subprocess.Popen([sys.executable, "-m", "server.cli", "serve", "--api-port", str(api), "--lab-port", str(lab),
                             *options], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + START_TIMEOUT
    while True:
        try:
            if _get(f"http://127.0.0.1:{api}/health")[0] == 200:
                return proc, api, lab
        except OSError:
            pass
        if proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            raise AssertionError(f"robolab serve {' '.join(options)} did not answer /health:\n{proc.stdout.read()}")
        time.sleep(0.5)


def test_serve_starts_the_api_and_the_lab_together():
    proc, api, lab = _serve()
    try:
        status, page = _get(f"http://127.0.0.1:{lab}/")
        assert status == 200 and b"<html" in page.lower()
        assert _get(f"http://127.0.0.1:{api}/docs")[0] == 200
        T = _post(api, "/v1/fk", {"robot": "puma560", "q": [0.3, -0.5, 0.4, 0.2, 0.6, -0.1]})["T"]
        answer = _post(api, "/v1/ik", {"robot": "puma560", "target": {"T": T}, "method": "dls"})
        assert answer["converged"] and answer["error"] < 1e-8 and len(answer["q"]) == 6
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()


def test_serve_with_two_api_workers_shares_saved_robots_and_stops_on_sigterm():
    proc, api, _ = _serve("--workers", "2")
    try:
        saved = _post(api, "/v1/robots", {"robot": {"name": "RP", "joints": [
            {"sigma": 0, "a": 0, "alpha": 0, "r": 0.3, "theta": 0},
            {"sigma": 1, "a": 0.2, "alpha": 1.5707963267948966, "r": 0, "theta": 0}]}})
        # new connections spread over both processes: every one of them knows the saved id
        for _ in range(12):
            assert _post(api, "/v1/fk", {"robot": saved["id"], "q": [0.0, 0.1]})["position"] == \
                pytest.approx([0.2, -0.1, 0.3])
        proc.send_signal(signal.SIGTERM)
        out, _ = proc.communicate(timeout=30)
        assert proc.returncode == 0 and "stopped" in out
    finally:
        if proc.poll() is None:
            proc.kill()
