"""A thread per core for the compiled passes over a large body that hold no GIL (server.api.json_numbers reads
one, server.api.json_text writes one): both cores share a 100 000-configuration batch's decoding and encoding,
in the thread of the API process or the batch worker that serves it."""
from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor

_pool: ThreadPoolExecutor | None = None
_starting = threading.Lock()


def cores() -> int:
    """The cores this process may run on (the admission's limits count at least 2: server.api.admission.cores)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def pool() -> ThreadPoolExecutor:
    """The process's pool (started at its first use)."""
    global _pool
    with _starting:                        # two batches at once start one pool
        if _pool is None:
            _pool = ThreadPoolExecutor(cores(), thread_name_prefix="robolab-compiled")
    return _pool
