"""A route class that decodes JSON request bodies with orjson (several times faster than the standard
library on the large numeric arrays of batch requests)."""
from __future__ import annotations

import json
from typing import Any, Callable

import orjson
from fastapi import Request
from fastapi.routing import APIRoute


class _OrjsonRequest(Request):
    async def json(self) -> Any:
        if not hasattr(self, "_json"):
            body = await self.body()
            try:
                self._json = orjson.loads(body)
            except orjson.JSONDecodeError:
                # orjson refuses NaN and Infinity; the standard parser takes them, so that validation can
                # name the field that is not finite (and reports malformed JSON as FastAPI always does).
                self._json = json.loads(body)
        return self._json


class OrjsonRoute(APIRoute):
    """APIRoute whose handler reads the JSON body with orjson."""

    def get_route_handler(self) -> Callable:
        handler = super().get_route_handler()

        async def route_handler(request: Request):
            return await handler(_OrjsonRequest(request.scope, request.receive))
        return route_handler
