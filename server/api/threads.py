"""A thread per core for the compiled passes over a large body that hold no GIL (server.api.json_numbers reads
one, server.api.json_text writes one): in a batch worker process, both cores share a 100 000-configuration
batch's decoding and encoding."""
from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

_pool: ThreadPoolExecutor | None = None


def cores() -> int:
    """The cores this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def pool() -> ThreadPoolExecutor:
    """The process's pool (started at its first use)."""
    global _pool
    if _pool is None:
        _pool = ThreadPoolExecutor(cores(), thread_name_prefix="robolab-compiled")
    return _pool
