"""The app's start-up compiles the kernels once, in the API process, before any worker process starts.

On a cold numba cache the batch workers (each runs ``compile_kernels``) and the symbolic workers (their import of
``server.models.engine.checked`` compiles its explicit signatures) would otherwise compile the same kernels at the
same time as the API process, on the same cores: started after it, they load what it wrote to the cache.
"""
from __future__ import annotations

import signal
import threading
import time

import pytest

from server.api import app as app_module
from tests.api.conftest import ContractClient


def _start(monkeypatch, seconds: float = 0.3) -> list[str]:
    events: list[str] = []
    lock = threading.Lock()

    def record(event: str) -> None:
        with lock:
            events.append(event)

    def compile_kernels() -> float:
        record("compile begins")
        time.sleep(0.3)            # long enough for a worker started alongside to show itself first
        record("compile ends")
        return seconds

    def compiling_json():
        record("json compile begins")
        return lambda wait: record("json compile awaited" if wait else "json compile stopped")

    monkeypatch.setattr(app_module, "compile_kernels", compile_kernels)
    monkeypatch.setattr(app_module.offload, "compiling_json", compiling_json)
    monkeypatch.setattr(app_module.offload, "start", lambda: record("batch workers start"))
    monkeypatch.setattr(app_module, "start_workers", lambda: record("symbolic workers start"))
    monkeypatch.delenv(app_module.SKIP_WARMUP_VARIABLE, raising=False)
    with ContractClient(app_module.create_app()) as client:
        record("serving")
        assert client.get("/health").status_code == 200
    return events


@pytest.mark.parametrize("seconds,finished", [(0.3, "json compile stopped"), (30.0, "json compile awaited")])
def test_workers_start_only_after_the_kernels_are_compiled(monkeypatch, seconds, finished):
    """The JSON passes compile in a process of their own while the kernels do: waited for before the batch
    workers start when the kernels had to compile (a cold cache), stopped when they loaded."""
    events = _start(monkeypatch, seconds)
    assert events[:4] == ["json compile begins", "compile begins", "compile ends", finished], events
    assert sorted(events[4:6]) == ["batch workers start", "symbolic workers start"], events
    assert events[6:] == ["serving"], events


def test_the_json_passes_compile_in_a_process_of_their_own():
    """Waited for, the process ends once it has compiled (here: loaded) them; stopped, it ends at its signal, long
    before a spawned interpreter could have imported numba."""
    assert app_module.offload.compiling_json()(True) == 0
    assert app_module.offload.compiling_json()(False) == -signal.SIGTERM


def test_processes_sharing_a_cache_compile_one_at_a_time(monkeypatch, tmp_path):
    """Of several API processes starting on one cold cache (uvicorn --workers N), one compiles, the others wait for
    it and then load: here the lock is held by another open file, as another process would hold it."""
    import fcntl

    from server.models import warmup

    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))        # a lock of this test's own
    calls: list[str] = []
    monkeypatch.setattr(warmup, "_call_every_kernel", lambda start, progress: calls.append("compiled"))
    lines: list[str] = []
    with open(warmup.lock_path(), "a") as other:
        fcntl.flock(other, fcntl.LOCK_EX)
        compiling = threading.Thread(target=warmup.compile_kernels, args=(lines.append,))
        compiling.start()
        compiling.join(0.5)
        assert compiling.is_alive() and calls == [], "it compiled while another process held the cache"
        assert lines == ["another process is compiling the kernels: waiting for it, then loading them"]
        fcntl.flock(other, fcntl.LOCK_UN)
    compiling.join(10)
    assert calls == ["compiled"]
    warmup.compile_kernels()                                   # the lock was released: no wait
    assert calls == ["compiled", "compiled"]


def test_the_batch_workers_start_after_their_json_reader_and_writer_are_compiled(monkeypatch):
    """offload.start compiles (or loads) the JSON reader and writer in the API process before it spawns the workers
    that load them (each would otherwise compile them at once on a cold cache)."""
    events: list[str] = []

    class Pool:
        def map(self, fn, items):
            events.append("workers start")
            return []

    monkeypatch.setattr(app_module.offload.json_passes, "load", lambda: events.append("json passes"))
    monkeypatch.setattr(app_module.offload, "_executor", lambda: events.append("pool") or Pool())
    app_module.offload.start()
    assert events == ["json passes", "pool", "workers start"]
