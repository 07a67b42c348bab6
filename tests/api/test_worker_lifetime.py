"""No worker process outlives the API (issue 12's workers): a live uvicorn stopped as a service manager stops it
(SIGTERM), or killed (SIGKILL, the out-of-memory killer), leaves none of its batch or symbolic workers behind.
Before, each stop left its two batch workers (~250 MB each) running for ever: an afternoon of restarts filled
the machine's memory."""
from __future__ import annotations

import os
import signal
import subprocess
import time

import pytest

from tests.api.live_load import start_api

GONE_WITHIN_S = 15.0


def _children(pid: int) -> list[int]:
    found = subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True).stdout.split()
    return [int(p) for p in found]


def _alive(pids: list[int]) -> list[int]:
    alive = []
    for pid in pids:
        try:
            with open(f"/proc/{pid}/stat") as stat:
                if stat.read().split(")")[-1].split()[0] != "Z":      # a zombie has ended
                    alive.append(pid)
        except FileNotFoundError:
            pass
    return alive


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="reads /proc")
@pytest.mark.parametrize("stop", [signal.SIGTERM, signal.SIGKILL])
def test_the_workers_end_with_the_api_process(stop):
    proc, _ = start_api()
    try:
        workers = _children(proc.pid)
        assert len(workers) >= 2                 # the batch workers at least, started with the app
        os.kill(proc.pid, stop)
        proc.wait(60)
        deadline = time.monotonic() + GONE_WITHIN_S
        while _alive(workers) and time.monotonic() < deadline:
            time.sleep(0.2)
        left = _alive(workers)
        for pid in left:
            os.kill(pid, signal.SIGKILL)
        assert left == [], f"{len(left)} of {len(workers)} workers outlived the API ({stop.name})"
    finally:
        if proc.poll() is None:
            proc.kill()
