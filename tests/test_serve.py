"""`robolab serve`, the one command of the README: it compiles the kernels, then serves the REST API and the
lab from one process, and a solve answers at once; it says what it is doing, prints the URLs it really serves
once they answer, and refuses a taken port before starting anything."""
import json
import signal
import socket
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
START_TIMEOUT = 600.0           # s: a cold numba cache compiles ~30 s on 2 idle cores, over a minute on busy ones
REFUSAL_TIMEOUT = 60.0          # s: a taken port is refused before any kernel is compiled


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


class Output:
    """The lines a server prints, read as they come; when the banner's API line arrives, /health is asked at once."""

    def __init__(self, proc: subprocess.Popen, api: int):
        self.lines: list[str] = []
        self.health_at_banner: int | None = None
        self._api = api
        self._thread = threading.Thread(target=self._read, args=(proc,), daemon=True)
        self._thread.start()

    def _read(self, proc: subprocess.Popen) -> None:
        for line in proc.stdout:
            if "REST API:" in line and self.health_at_banner is None:
                try:
                    self.health_at_banner = _get(f"http://127.0.0.1:{self._api}/health")[0]
                except OSError:
                    self.health_at_banner = 0
            self.lines.append(line)

    @property
    def text(self) -> str:
        return "".join(self.lines)

    def wait_for(self, fragment: str, timeout: float = 30.0) -> str:
        deadline = time.monotonic() + timeout
        while fragment not in self.text and time.monotonic() < deadline:
            time.sleep(0.1)
        return self.text


def _serve(*options: str) -> tuple[subprocess.Popen, int, int, Output]:
    """Start `robolab serve` on free ports and wait until /health answers: (process, API port, lab port, output)."""
    api, lab = _free_port(), _free_port()
    proc = subprocess.Popen([sys.executable, "-m", "server.cli", "serve", "--api-port", str(api), "--lab-port", str(lab),
                             *options], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    output = Output(proc, api)
    deadline = time.monotonic() + START_TIMEOUT
    while True:
        try:
            if _get(f"http://127.0.0.1:{api}/health")[0] == 200:
                return proc, api, lab, output
        except OSError:
            pass
        if proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            raise AssertionError(f"robolab serve {' '.join(options)} did not answer /health:\n{output.wait_for('', 2)}")
        time.sleep(0.5)


def test_serve_starts_the_api_and_the_lab_together():
    proc, api, lab, output = _serve()
    try:
        text = output.wait_for("REST API:")
        assert "[1/18] inverse model 'analytic' (puma560)" in text and "[18/18]" in text   # the compile shows its progress
        assert f"lab:      http://127.0.0.1:{lab}\n" in text                    # the URLs really served ...
        assert f"REST API: http://127.0.0.1:{api}  (docs: http://127.0.0.1:{api}/docs)" in text
        assert output.health_at_banner == 200                                # ... announced once they answer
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
    proc, api, _, output = _serve("--workers", "2")
    try:
        saved = _post(api, "/v1/robots", {"robot": {"name": "RP", "joints": [
            {"sigma": 0, "a": 0, "alpha": 0, "r": 0.3, "theta": 0},
            {"sigma": 1, "a": 0.2, "alpha": 1.5707963267948966, "r": 0, "theta": 0}]}})
        # new connections spread over both processes: every one of them knows the saved id
        for _ in range(12):
            assert _post(api, "/v1/fk", {"robot": saved["id"], "q": [0.0, 0.1]})["position"] == \
                pytest.approx([0.2, -0.1, 0.3])
        # the banner's instructor key is the one every API process checks
        key = output.wait_for("instructor's key").split("instructor's key (Present this tab, exercise results): ")[1]
        key = key.split()[0]
        exercise = _post(api, "/v1/exercises", {"robot": "planar_2r", "kind": "T_0n", "q": [0.0, 0.5]})
        for _ in range(4):
            request = urllib.request.Request(f"http://127.0.0.1:{api}/v1/exercises/{exercise['id']}/results",
                                             headers={"X-Instructor-Key": key})
            with urllib.request.urlopen(request, timeout=10) as r:
                assert r.status == 200
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=30) == 0
        assert "stopped" in output.wait_for("stopped", timeout=5)
    finally:
        if proc.poll() is None:
            proc.kill()


@pytest.mark.parametrize("taken", ["lab", "api"])
def test_a_taken_port_is_a_clear_error_before_anything_starts(taken):
    """viser would silently move to the next port (and the banner print the wrong URL): refuse, name the option."""
    api, lab = _free_port(), _free_port()
    with socket.socket() as squatter:
        squatter.bind(("127.0.0.1", lab if taken == "lab" else api))
        squatter.listen()
        proc = subprocess.run([sys.executable, "-m", "server.cli", "serve", "--api-port", str(api),
                               "--lab-port", str(lab)], cwd=ROOT, capture_output=True, text=True,
                              timeout=REFUSAL_TIMEOUT)
    port, option = (lab, "--lab-port") if taken == "lab" else (api, "--api-port")
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert f"port {port} on 127.0.0.1 is not free" in proc.stderr and option in proc.stderr
    assert "kernels" not in proc.stdout        # refused before compiling or starting anything


def test_one_port_for_both_servers_is_refused():
    port = _free_port()
    proc = subprocess.run([sys.executable, "-m", "server.cli", "serve", "--api-port", str(port), "--lab-port", str(port)],
                          cwd=ROOT, capture_output=True, text=True, timeout=REFUSAL_TIMEOUT)
    assert proc.returncode == 1 and "need two ports" in proc.stderr
