"""The FastAPI application: ``create_app()`` builds it, ``app`` is the module-level instance
(``uvicorn server.api.app:app``)."""
from __future__ import annotations

import math
import os
import re
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from typing import Any

import orjson
from fastapi import FastAPI, Request
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import BaseModel, Field
from starlette.concurrency import run_in_threadpool

from server import __version__
from server.api.admission import Admission
from server.api.docs import mount_docs
from server.api.limits import MAX_BODY_BYTES, BodySizeLimit
from server.api.operations import document
from server.api.responses import NumpyJSONResponse, out
from server.api.routers import ROUTERS
from server.models.core.errors import ModelInputError
from server.models.warmup import compile_kernels

_INDEX = re.compile(r"\[(\d+)\]")
#: Characters of an input (or of its JSON) an error message shows back; the rest is cut, marked "…".
ECHO_CHARS = 100
#: Characters of an error's message (a model's reason may quote a name of the input).
MESSAGE_CHARS = 300


#: Set (to anything but "" or "0") to start without compiling the kernels: the tests' TestClients, whose
#: process compiles them once on first use, would otherwise pay the cached load (~4 s) at every start.
SKIP_WARMUP_VARIABLE = "ROBOLAB_SKIP_WARMUP"


@asynccontextmanager
async def _warm_kernels(_: FastAPI) -> AsyncIterator[None]:
    """Before the first request, whatever launches the app (uvicorn, each of its --workers, robolab serve): the
    compiled kernels are loaded (or compiled) in a worker thread, so the first IK answers at once."""
    if os.environ.get(SKIP_WARMUP_VARIABLE, "") in ("", "0"):
        await run_in_threadpool(compile_kernels)
    yield


class HealthOut(BaseModel):
    status: str = Field(description='"ok" when the service answers')
    version: str = Field(description="the service's version")


def _loc(field: str) -> list[str | int]:
    """"robot.joints[2].sigma" → ["body", "robot", "joints", 2, "sigma"] (FastAPI's own loc style)."""
    loc: list[str | int] = ["body"]
    for part in field.split("."):
        name, *indices = _INDEX.split(part)
        if name:
            loc.append(name)
        loc.extend(int(i) for i in indices if i)
    return loc


# Starlette types a handler as taking any Exception; each is registered for its own class only.
async def _model_input_error(_: Request, exc: Exception) -> JSONResponse:
    if not isinstance(exc, ModelInputError):
        raise exc
    return JSONResponse(
        status_code=422,
        content={"detail": [{"loc": _loc(_cut(exc.field, MESSAGE_CHARS)), "msg": _cut(exc.reason, MESSAGE_CHARS),
                             "type": "value_error"}]},
    )


def _cut(text: str, size: int = ECHO_CHARS) -> str:
    return text if len(text) <= size else text[:size] + "…"


def _short(value: Any) -> Any:
    """An input as an error shows it back: a short prefix at most (a 2 MB name comes back as its first
    ECHO_CHARS characters and "…"), NaN or ±inf (Python's JSON parser accepts them) as text, always JSON."""
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, str):
        return _cut(value)
    if isinstance(value, (bytes, bytearray)):
        return _cut(bytes(value[:4 * ECHO_CHARS]).decode("utf-8", errors="replace"))
    if value is None or isinstance(value, (bool, int, float)):
        return value
    try:
        text = orjson.dumps(value, default=str).decode()
    except (TypeError, orjson.JSONEncodeError):    # nested beyond orjson's depth, or not JSON at all
        return _cut(f"{type(value).__name__} of {len(value) if hasattr(value, '__len__') else '?'} items")
    if len(text) > ECHO_CHARS:
        return _cut(text)
    if isinstance(value, dict):                  # short: shown whole, its NaN and ±inf as text
        return {str(k): _short(v) for k, v in value.items()}
    return [_short(v) for v in value] if isinstance(value, (list, tuple)) else text


def _error(error: dict[str, Any]) -> dict[str, Any]:
    """One validation error as answered: no ``ctx`` (it may hold objects), the input short, the message bounded."""
    shown = {k: v for k, v in error.items() if k not in ("ctx", "input", "url")}
    shown["loc"] = [part if isinstance(part, int) else _cut(str(part)) for part in error.get("loc", ())][:20]
    shown["msg"] = _cut(str(error.get("msg", "")), MESSAGE_CHARS)
    if "input" in error:
        shown["input"] = _short(error["input"])
    return shown


async def _request_validation_error(_: Request, exc: Exception) -> JSONResponse:
    if not isinstance(exc, RequestValidationError):
        raise exc
    errors = [_error(error) for error in exc.errors()[:50]]
    return JSONResponse(status_code=422, content={"detail": jsonable_encoder(errors)})


def create_app() -> FastAPI:
    """Build the REST API: every router of ``server.api.routers.ROUTERS``, errors as 4xx, a body-size bound."""
    app = FastAPI(
        title="Robot Modeling Lab",
        version=__version__,
        description=(
            "The models of the course *Modélisation robotique II* as a REST API. SI units and radians; "
            "matrices are row-major nested lists; `T` is a 4×4 homogeneous matrix (world → tool). "
            "Malformed requests get a 422 naming the field; a valid question without a solution gets a 200 "
            "that says so (`converged: false`, `reachable: false`, ...)."
        ),
        default_response_class=NumpyJSONResponse,
        lifespan=_warm_kernels,
        docs_url=None,          # served from local assets by mount_docs: FastAPI's own pages load a CDN
        redoc_url=None,
    )
    mount_docs(app)
    app.add_exception_handler(ModelInputError, _model_input_error)
    app.add_exception_handler(RequestValidationError, _request_validation_error)

    app.add_middleware(BodySizeLimit, max_bytes=MAX_BODY_BYTES)
    app.add_middleware(Admission)           # outermost: a refusal costs no body read

    @app.get("/health", tags=["service"], response_model=HealthOut)
    async def health() -> NumpyJSONResponse:
        """Liveness probe: the service answers and says its version (on the event loop, needing no thread)."""
        return NumpyJSONResponse(out(HealthOut, None, status="ok", version=__version__))

    document(app.routes)
    for router in ROUTERS:
        document(router.routes)
        app.include_router(router)
    return app


app = create_app()
