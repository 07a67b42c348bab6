"""Admission of expensive work (server/api/admission.py): a full family answers 503 with Retry-After at once, the
others and the cheap operations go on, and a slot is given back when its request ends, even by an error."""
from __future__ import annotations

import asyncio

import pytest

from server.api.admission import Admission, Family, default_families


def _call(middleware: Admission, path: str) -> tuple[int, dict[bytes, bytes]]:
    sent: list[dict] = []

    async def receive():
        return {"type": "http.request", "body": b"", "more_body": False}

    async def send(message):
        sent.append(message)

    asyncio.run(middleware({"type": "http", "path": path, "method": "POST", "headers": []}, receive, send))
    start = next(m for m in sent if m["type"] == "http.response.start")
    return start["status"], dict(start["headers"])


async def _ok(scope, receive, send):
    await send({"type": "http.response.start", "status": 200, "headers": []})
    await send({"type": "http.response.body", "body": b"{}"})


def test_a_full_family_is_refused_with_retry_after_and_no_work():
    symbolic = Family("symbolic", ("/v1/symbolic",), 1, running=1)
    reached = []

    async def app(scope, receive, send):
        reached.append(scope["path"])
        await _ok(scope, receive, send)

    middleware = Admission(app, [symbolic], retry_after_s=3)
    status, headers = _call(middleware, "/v1/symbolic/fk")
    assert status == 503 and headers[b"retry-after"] == b"3" and reached == []
    assert _call(middleware, "/v1/fk")[0] == 200 and _call(middleware, "/v1/symbolicx")[0] == 200
    assert reached == ["/v1/fk", "/v1/symbolicx"]


def test_a_slot_is_taken_while_the_request_runs_and_given_back_after_an_error():
    family = Family("batch", ("/v1/fk/batch",), 1)
    seen = []

    async def failing(scope, receive, send):
        seen.append(family.running)
        raise RuntimeError("boom")

    with pytest.raises(RuntimeError):
        _call(Admission(failing, [family]), "/v1/fk/batch")
    assert seen == [1] and family.running == 0
    assert _call(Admission(_ok, [family]), "/v1/fk/batch")[0] == 200


def test_the_expensive_families_are_all_bounded(app):
    families = {f.name: f for f in default_families()}
    assert set(families) == {"symbolic", "simulation", "batch", "ik"}
    for path in ("/v1/symbolic/dynamics", "/v1/dynamics/simulate", "/v1/mobile/simulate", "/v1/fk/batch", "/v1/ik",
                 "/v1/workspace"):
        assert any(f.serves(path) for f in families.values()), path
    assert not any(f.serves(path) for f in families.values() for path in ("/health", "/v1/fk", "/v1/jacobian"))
    assert any(m.cls is Admission for m in app.user_middleware)
