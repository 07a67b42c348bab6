"""The API under test, and its contract: every 2xx JSON answer a test receives is validated against the response
schema its route declares (``response_model``, or ``responses={status: {"model": ...}}``); an answer that does
not match it, or holds a field it does not declare, fails the test that asked."""
from __future__ import annotations

from functools import cache
from types import SimpleNamespace
from typing import Any

import httpx
import pytest
from fastapi import FastAPI
from fastapi.routing import APIRoute
from fastapi.testclient import TestClient
from pydantic import TypeAdapter

from server.api.app import create_app


class ContractError(AssertionError):
    """A 2xx JSON answer that its route's declared schema does not describe."""


def operations(app: FastAPI) -> list[APIRoute]:
    """The app's routes with their full paths, included routers flattened (FastAPI 0.16x nests them in
    app.routes, earlier versions list them), in routing order."""
    try:
        from fastapi.routing import iter_route_contexts
    except ImportError:
        return [route for route in app.routes if isinstance(route, APIRoute)]
    return [c.original_route for c in iter_route_contexts(app.routes) if isinstance(c.original_route, APIRoute)]


def find_route(app: FastAPI, method: str, path: str) -> APIRoute | None:
    """The route that serves ``method path`` (the first match, as routing picks it)."""
    for route in operations(app):
        if method in route.methods and route.path_regex.match(path):
            return route
    return None


def answers_json(route: APIRoute, status: int) -> bool:
    """The route answers ``status`` with JSON: it declares no other media type for it (the URDF export does)."""
    content = (route.responses.get(status) or {}).get("content") or {}
    return not content or any("json" in media for media in content)


def declared_schema(route: APIRoute, status: int) -> Any | None:
    """The schema the route declares for ``status``: its ``responses`` entry's model, else its response_model;
    a 204 (No Content) declares its empty body, None."""
    if status == 204:
        return type(None)
    entry = route.responses.get(status) or route.responses.get(str(status)) or {}
    if "model" in entry:
        return entry["model"]
    return route.response_model if status == (route.status_code or 200) else None


@cache
def _adapter(schema: Any) -> TypeAdapter[Any]:
    return TypeAdapter(schema)


def _undeclared(sent: Any, kept: Any, where: str = "") -> list[str]:
    """Paths of the values of ``sent`` (the answer) that the schema's validated copy ``kept`` lost or changed."""
    if isinstance(sent, dict) and isinstance(kept, dict):
        lost = [f"{where}.{key}" for key in sent if key not in kept]
        return lost + [p for key in sent if key in kept for p in _undeclared(sent[key], kept[key], f"{where}.{key}")]
    if isinstance(sent, list) and isinstance(kept, list) and len(sent) == len(kept):
        return [p for i, (s, k) in enumerate(zip(sent, kept)) for p in _undeclared(s, k, f"{where}[{i}]")]
    return [] if sent == kept else [where or "."]


def check_contract(app: FastAPI, response: httpx.Response) -> None:
    """Raise ContractError unless a 2xx JSON ``response`` is what its route declares (other answers pass)."""
    if not 200 <= response.status_code < 300 or "json" not in response.headers.get("content-type", ""):
        return
    method, path = response.request.method, response.request.url.path
    if path == app.openapi_url:
        return                                  # FastAPI's own document of the contract, not an operation
    route = find_route(app, method, path)
    if route is None:
        raise ContractError(f"{method} {path}: no route declares this answer")
    schema = declared_schema(route, response.status_code)
    if schema is None:
        raise ContractError(f"{method} {route.path}: no response schema declared for {response.status_code}")
    adapter = _adapter(schema)
    try:
        value = adapter.validate_json(response.content, strict=True)
    except ValueError as exc:
        raise ContractError(f"{method} {route.path} answered outside its schema:\n{exc}") from None
    kept = adapter.dump_python(value, mode="json", by_alias=True, exclude_unset=True)
    lost = _undeclared(response.json(), kept)
    if lost:
        raise ContractError(f"{method} {route.path} answered what its schema does not declare: {', '.join(lost[:10])}")


class ContractClient(TestClient):
    """A TestClient that checks every answer against the contract (:func:`check_contract`)."""

    def request(self, method: str, url: Any, **kwargs: Any) -> httpx.Response:  # type: ignore[override]
        response = super().request(method, url, **kwargs)
        assert isinstance(self.app, FastAPI)
        check_contract(self.app, response)
        return response


@pytest.fixture(scope="session")
def app() -> FastAPI:
    return create_app()


@pytest.fixture(scope="session")
def client(app: FastAPI):
    with ContractClient(app) as c:
        yield c


@pytest.fixture(scope="session")
def contract() -> SimpleNamespace:
    """The checks themselves, for the tests of the contract (tests/api/test_contract.py)."""
    return SimpleNamespace(check=check_contract, schema=declared_schema, operations=operations,
                           answers_json=answers_json, Error=ContractError)
