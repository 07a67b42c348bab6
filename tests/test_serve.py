"""`robolab serve`, the one command of the README: it compiles the kernels, then serves the REST API and the
lab from one process, and a solve answers at once."""
import json
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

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


def test_serve_starts_the_api_and_the_lab_together():
    api, lab = _free_port(), _free_port()
    proc = subprocess.Popen([sys.executable, "-m", "server.cli", "serve", "--api-port", str(api), "--lab-port", str(lab)],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + START_TIMEOUT
        while True:
            try:
                if _get(f"http://127.0.0.1:{api}/health")[0] == 200:
                    break
            except OSError:
                pass
            assert proc.poll() is None, proc.stdout.read()
            assert time.monotonic() < deadline, "robolab serve did not answer /health"
            time.sleep(0.5)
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
