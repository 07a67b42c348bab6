"""Work that would hold the interpreter for long runs in worker processes: the request's bytes go in, the
response's bytes come out.

Decoding, validating and encoding a batch of 100 000 configurations are single calls of a second or so
(orjson, numpy) that hold the GIL: in a thread of the API's process they stall its event loop, and /health
with it. In a worker process they stall nothing; the event loop only copies the bytes. Workers start (spawn,
so no lock of a running thread is inherited) at the first batch, or at start-up (:func:`start`); a worker
that dies (out of memory) is replaced, its request answered 503 with Retry-After.

A worker never outlives the API process. uvicorn ends on SIGTERM by raising the signal again once the app has
stopped, so no exit handler of the interpreter runs: :func:`stop` therefore waits for the workers itself. A
worker also leaves on its own within PARENT_CHECK_S once its parent is gone (killed, out of memory), since each
worker holds its queue's write end and would otherwise wait on it forever.
"""
from __future__ import annotations

import asyncio
import contextlib
import mmap
import multiprocessing
import os
import tempfile
import threading
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import Any

import orjson
from fastapi import HTTPException, Response
from fastapi.exceptions import RequestValidationError

from server.api import json_passes
from server.api.admission import RETRY_AFTER_S, cores
from server.api.errors import model_error_content, validation_error_content
from server.api.responses import JSONPieces
from server.models.core.errors import ModelInputError
from server.models.core.limits import WORKER_NICENESS

#: An answer as it crosses from the worker: status, media type, body (bytes, or a Parcel that holds it).
Reply = tuple[int, str, Any]
_JSON = "application/json"


def worker_count() -> int:
    """Batch workers per API process: as many as the batch family admits at once (one per core)."""
    return cores()


_pool: ProcessPoolExecutor | None = None


def _executor() -> ProcessPoolExecutor:
    global _pool
    if _pool is None:
        _pool = ProcessPoolExecutor(worker_count(), mp_context=multiprocessing.get_context("spawn"),
                                    initializer=_behind_requests)
    return _pool


#: How often a worker checks that the API process that started it is still there, s.
PARENT_CHECK_S = 1.0


def _behind_requests() -> None:
    """A worker's set-up: niced, so that on 2 busy cores the event loop still answers /health at once, and
    watching its parent."""
    os.nice(WORKER_NICENESS)
    threading.Thread(target=_leave_with, args=(os.getppid(),), daemon=True, name="robolab-parent-check").start()


def _leave_with(parent: int) -> None:
    """End this worker once ``parent`` is gone (its children then belong to another process)."""
    while os.getppid() == parent:
        time.sleep(PARENT_CHECK_S)
    os._exit(1)


#: Bytes from which a body crosses between the processes in a temporary file rather than the pipe: a pipe moves
#: an FK batch's 33 MB answer in ~130 ms, a file in ~40 (measured on 2 cores).
BY_FILE_FROM = 1 << 20


class Parcel(str):
    """The path of a temporary file that holds a body; whoever opens it deletes it."""


def _parcel(data: Any) -> Any:
    """``data`` as it crosses: a large body (bytes, or the pieces of a JSON answer) as a :class:`Parcel`, a small
    one as bytes, anything else as itself. Where no temporary file can be written the pipe carries the body."""
    pieces = data if isinstance(data, list) else [data] if isinstance(data, bytes) else None
    if pieces is None:
        return data
    if sum(len(piece) for piece in pieces) < BY_FILE_FROM:
        return b"".join(pieces)
    try:
        descriptor, path = tempfile.mkstemp(prefix="robolab-body-")
    except OSError:
        return b"".join(pieces)
    try:
        with os.fdopen(descriptor, "wb") as file:
            file.writelines(pieces)
    except OSError:
        _discard(path)
        return b"".join(pieces)
    return Parcel(path)


def _unparcel(data: Any) -> Any:
    """The body a :class:`Parcel` holds (its file deleted), or ``data`` itself."""
    if not isinstance(data, Parcel):
        return data
    try:
        with open(data, "rb") as file:
            return file.read()
    finally:
        _discard(data)


def _mapped(parcel: Parcel) -> memoryview:
    """The body a :class:`Parcel` holds, mapped from its file (deleted at once: the mapping stays until the
    body has been sent), so that the API process does not copy it."""
    try:
        with open(parcel, "rb") as file:
            return memoryview(mmap.mmap(file.fileno(), 0, access=mmap.ACCESS_READ))
    finally:
        _discard(parcel)


def _discard(path: str) -> None:
    with contextlib.suppress(FileNotFoundError):
        os.unlink(path)


def _answer(work: Callable[..., Response | JSONPieces], args: tuple[Any, ...]) -> Reply:
    """In the worker: ``work(*args)``'s response, or the 4xx the API answers for its error (its body parcelled)."""
    status, media_type, body = _reply(work, tuple(_unparcel(arg) for arg in args))
    return status, media_type, _parcel(body)


def _reply(work: Callable[..., Response | JSONPieces], args: tuple[Any, ...]) -> Reply:
    """Status, media type and body (bytes, or a JSON answer's pieces) of ``work(*args)``."""
    try:
        response = work(*args)
        if isinstance(response, JSONPieces):
            return 200, _JSON, response.pieces
        return response.status_code, response.media_type or _JSON, bytes(response.body)
    except RequestValidationError as exc:
        return 422, _JSON, orjson.dumps(validation_error_content(exc))
    except ModelInputError as exc:
        return 422, _JSON, orjson.dumps(model_error_content(exc))
    except HTTPException as exc:
        return exc.status_code, _JSON, orjson.dumps({"detail": exc.detail})


async def in_worker(work: Callable[..., Response | JSONPieces], *args: Any) -> Response:
    """``work(*args)`` (a module-level function: it is sent by name) run in a batch worker process; a large body
    crosses in a temporary file, written and read off the event loop."""
    global _pool
    sent = await asyncio.to_thread(lambda: tuple(_parcel(arg) for arg in args))
    try:
        status, media_type, body = await asyncio.get_running_loop().run_in_executor(_executor(), _answer, work, sent)
    except BrokenProcessPool:
        _pool = None                      # the next request starts fresh workers
        return Response(orjson.dumps({"detail": "a batch worker stopped (out of memory?); try again"}),
                        status_code=503, media_type=_JSON, headers={"Retry-After": str(RETRY_AFTER_S)})
    finally:
        for arg in sent:                  # read and deleted by the worker, unless it stopped first
            if isinstance(arg, Parcel):
                _discard(arg)
    if isinstance(body, Parcel):
        body = await asyncio.to_thread(_mapped, body)
    return Response(body, status_code=status, media_type=media_type)


def _ready(_: int) -> int:
    from server.models.warmup import compile_kernels

    compile_kernels()
    json_passes.load()
    return os.getpid()


def compiling_json() -> Callable[[bool], int | None]:
    """Start compiling (or loading) the JSON reader and writer in a process of their own, so that on a cold numba
    cache they compile on one core (~12 s) while the kernels compile on the other. The call returned waits for
    it (True), or stops it (False: the kernels loaded from the cache, so do these, faster here than there), and
    gives its exit code. Should that process fail or be stopped, :func:`start` compiles them itself."""
    process = multiprocessing.get_context("spawn").Process(target=json_passes.load, name="robolab-json-compile",
                                                            daemon=True)
    process.start()

    def finish(wait: bool) -> int | None:
        if not wait:
            process.terminate()          # numba writes each cache file whole (a rename): none is left half written
        process.join()
        return process.exitcode
    return finish


def start() -> None:
    """Start every worker and load its compiled kernels (blocking: for the app's start-up, off the loop).

    The JSON reader and writer are loaded here first (compiled, if :func:`compiling_json` did not): on a cold numba
    cache the workers then load them, instead of each compiling them at once (seconds of a core)."""
    json_passes.load()
    pool = _executor()
    list(pool.map(_ready, range(worker_count())))


def stop() -> None:
    """Stop the workers (the app's shutdown): none is left behind a stopped server."""
    global _pool
    if _pool is not None:
        _pool.shutdown(wait=True, cancel_futures=True)      # the server has answered its requests: they are idle
        _pool = None
