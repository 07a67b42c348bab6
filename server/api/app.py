"""The FastAPI application: ``create_app()`` builds it, ``app`` is the module-level instance
(``uvicorn server.api.app:app``)."""
from __future__ import annotations

import asyncio
import os
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import BaseModel, Field
from starlette.concurrency import run_in_threadpool

from server import __version__
from server.api import offload
from server.api.admission import Admission
from server.api.docs import mount_docs
from server.api.errors import model_error_content, validation_error_content
from server.api.limits import MAX_BODY_BYTES, BodySizeLimit
from server.api.operations import document
from server.api.responses import NumpyJSONResponse, out
from server.api.routers import ROUTERS
from server.models.core.errors import ModelInputError
from server.models.symbolic import start_workers
from server.models.warmup import compile_kernels

#: Set (to anything but "" or "0") to start without compiling the kernels: the tests' TestClients, whose
#: process compiles them once on first use, would otherwise pay the cached load (~4 s) at every start.
SKIP_WARMUP_VARIABLE = "ROBOLAB_SKIP_WARMUP"
#: Seconds of compile_kernels beyond which the numba cache was cold (warm, it loads in ~0.2 s; cold, ~30 s).
COLD_COMPILE_S = 5.0


@asynccontextmanager
async def _warm_kernels(_: FastAPI) -> AsyncIterator[None]:
    """Before the first request, whatever launches the app (uvicorn, each of its --workers, robolab serve): the
    compiled kernels are loaded (or compiled) in a worker thread, so the first IK answers at once; then the batch
    worker processes (server.api.offload, stopped with the app) and the symbolic ones are started, together.

    The kernels come first, alone: on a cold numba cache this process compiles them (~30 s of one core) and writes
    the cache, from which the workers started after it load them in a second. Started alongside, every batch
    worker (it runs compile_kernels) and every symbolic worker (its import compiles ``engine.checked``) compiled
    the same kernels at the same time on the same cores. Warm, waiting for the load costs ~0.2 s. Beside them, on
    the other core, a process of its own compiles the JSON batches' reader and writer (other functions); it is
    waited for when the kernels had to compile, else stopped (its cache is warm too: loading here is faster)."""
    if os.environ.get(SKIP_WARMUP_VARIABLE, "") in ("", "0"):
        json_compiling = offload.compiling_json()
        compile_seconds = await run_in_threadpool(compile_kernels)
        await run_in_threadpool(json_compiling, compile_seconds > COLD_COMPILE_S)
        await asyncio.gather(run_in_threadpool(offload.start), run_in_threadpool(start_workers))
    try:
        yield
    finally:
        offload.stop()


class HealthOut(BaseModel):
    status: str = Field(description='"ok" when the service answers')
    version: str = Field(description="the service's version")


# Starlette types a handler as taking any Exception; each is registered for its own class only.
async def _model_input_error(_: Request, exc: Exception) -> JSONResponse:
    if not isinstance(exc, ModelInputError):
        raise exc
    return JSONResponse(status_code=422, content=model_error_content(exc))


async def _request_validation_error(_: Request, exc: Exception) -> JSONResponse:
    if not isinstance(exc, RequestValidationError):
        raise exc
    return JSONResponse(status_code=422, content=validation_error_content(exc))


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
