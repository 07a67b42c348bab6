"""Admission of expensive work: each expensive family of operations runs at most so many requests at once, and a
request beyond that is answered 503 with ``Retry-After`` at once, not queued behind the others.

A queue would hold a client's connection, a worker thread and the request's memory for as long as the work
ahead of it takes (forty symbolic derivations behind two sympy workers: minutes); a fast refusal tells it when
to come back, and leaves the threads to the cheap requests (``/health``, ``/v1/fk``).
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any

import orjson

#: Seconds a refused client is told to wait before it asks again.
RETRY_AFTER_S = 2


def cores() -> int:
    """The cores the expensive families' limits count (2 at least)."""
    return max(2, os.cpu_count() or 2)


@dataclass
class Family:
    """Operations that share one bound: the paths under any of ``prefixes`` (a prefix is a whole path segment)."""

    name: str
    prefixes: tuple[str, ...]
    limit: int
    running: int = field(default=0, compare=False)

    def serves(self, path: str) -> bool:
        return any(path == p or path.startswith(p + "/") for p in self.prefixes)


def default_families() -> list[Family]:
    """The expensive families and how many of each run at once (by the number of cores where the work is CPU)."""
    from server.models.core.limits import MAX_SYMBOLIC_WORKERS

    return [
        # two derivations per sympy worker: one running, one ready to start when it ends
        Family("symbolic", ("/v1/symbolic",), 2 * MAX_SYMBOLIC_WORKERS),
        Family("simulation", ("/v1/dynamics/simulate", "/v1/mobile/simulate"), cores()),
        # before "ik": /v1/ik/batch is a batch (run in the batch workers, server.api.offload)
        Family("batch", ("/v1/fk/batch", "/v1/jacobian/batch", "/v1/ik/batch", "/v1/trajectories", "/v1/workspace"),
               cores()),
        Family("ik", ("/v1/ik",), 2 * cores()),
    ]


class Admission:
    """Pure ASGI middleware: a request of a family that is full gets a 503 with ``Retry-After`` and no work."""

    def __init__(self, app: Any, families: list[Family] | None = None, retry_after_s: int = RETRY_AFTER_S) -> None:
        self.app = app
        self.families = default_families() if families is None else families
        self.retry_after_s = retry_after_s

    def family(self, path: str) -> Family | None:
        return next((f for f in self.families if f.serves(path)), None)

    async def _refuse(self, family: Family, receive: Any, send: Any) -> None:
        body = orjson.dumps({"detail": f"the server is busy with {family.limit} {family.name} requests; "
                                       f"try again in {self.retry_after_s} s"})
        await send({"type": "http.response.start", "status": 503,
                    "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode()),
                                (b"retry-after", str(self.retry_after_s).encode())]})
        await send({"type": "http.response.body", "body": body})

    async def __call__(self, scope: Any, receive: Any, send: Any) -> None:
        family = self.family(scope["path"]) if scope["type"] == "http" else None
        if family is None:
            await self.app(scope, receive, send)
            return
        # one event loop per process: the check and the increment run with no await between them
        if family.running >= family.limit:
            await self._refuse(family, receive, send)
            return
        family.running += 1
        try:
            await self.app(scope, receive, send)
        finally:
            family.running -= 1
