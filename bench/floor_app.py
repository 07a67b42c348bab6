"""The HTTP floor of bench/bench_http.py: a bare FastAPI app, one ``async def`` endpoint returning a constant
(GET and POST, the body unread), served by the same uvicorn as the API."""
from __future__ import annotations

from fastapi import FastAPI

app = FastAPI()


@app.api_route("/floor", methods=["GET", "POST"])
async def floor() -> dict[str, str]:
    return {"status": "ok"}
