"""The HTTP floors of the REST benches, served by the same uvicorn as the API: a bare FastAPI app with one
``async def`` endpoint returning a constant (GET and POST, the body unread: bench/bench_http.py), and one that
reads the body and answers ``n`` bytes (bench/bench_batch.py: the exchange of a batch's bytes, no work)."""
from __future__ import annotations

from functools import cache

from fastapi import FastAPI, Request, Response

app = FastAPI()


@cache
def _answer(n: int) -> bytes:
    return b"0" * n


@app.post("/bytes")
async def exchange(request: Request, n: int) -> Response:
    await request.body()
    return Response(_answer(n), media_type="application/octet-stream")


@app.api_route("/floor", methods=["GET", "POST"])
async def floor() -> dict[str, str]:
    return {"status": "ok"}
