"""NumPy's ``.npy`` format as a request and response body (``application/x-npy``), for scripts that move big
batches: no text to parse or print, 8 bytes a number (``np.save`` / ``np.load`` on the client's side).

A batch route takes either body: JSON (its declared model, the robot inside) or .npy (the array alone, the
robot's id in the query); :func:`request_body` documents both."""
from __future__ import annotations

import io
from typing import Any

import numpy as np
from fastapi import Query, Response
from fastapi.exceptions import RequestValidationError
from pydantic import BaseModel

from server.api.routing import is_json

NPY = "application/x-npy"
#: The first bytes of every .npy file.
NPY_MAGIC = b"\x93NUMPY"


def is_npy(header: str | None) -> bool:
    """Whether a Content-Type or Accept header names ``application/x-npy`` (alone or among others)."""
    return header is not None and any(part.partition(";")[0].strip().lower() == NPY for part in header.split(","))


#: A batch route's 200 answer beside its JSON one: the array as .npy when asked with Accept.
NPY_ANSWER: dict[int | str, dict[str, Any]] = {200: {
    "content": {"application/json": {}, NPY: {"schema": {"type": "string", "format": "binary"}}},
    "description": f"JSON, or with `Accept: {NPY}` the answer's array as a .npy file (float64)"}}
#: A batch route's query parameter naming the robot of a .npy body.
ROBOT_QUERY: Any = Query(None, max_length=200, description=f"the robot's id (a preset or a saved robot), for an "
                         f"{NPY} body only: a JSON body names its robot in `robot`")


def _refused(msg: str, loc: tuple[str, ...] = ("body",), kind: str = "npy_invalid") -> RequestValidationError:
    return RequestValidationError([{"type": kind, "loc": loc, "msg": msg, "input": {}}])


def request_body(model: type[BaseModel], npy: str | None = None) -> dict[str, Any]:
    """The OpenAPI ``requestBody`` of a route that reads its body itself: ``model`` as JSON (its nested models
    referenced in the document's components, where the other routes put them), and, when ``npy`` describes
    one, an ``application/x-npy`` file."""
    schema = model.model_json_schema(ref_template="#/components/schemas/{model}")
    schema.pop("$defs", None)
    content: dict[str, Any] = {"application/json": {"schema": schema}}
    if npy is not None:
        content[NPY] = {"schema": {"type": "string", "format": "binary", "description": npy}}
    return {"requestBody": {"required": True, "content": content}}


def json_body(body: bytes, content_type: str | None, query_value: str | None, query_name: str) -> bytes:
    """``body`` when it is a JSON one (a 422 for another media type) asked without the .npy body's query
    parameter ``query_name`` (the JSON body holds it)."""
    if content_type is None or not is_json(content_type):
        raise _refused(f"the body is application/json or {NPY}, not {str(content_type)[:60]}",
                       ("header", "content-type"), "content_type")
    if query_value is not None:
        raise _refused(f"a JSON body names its {query_name} in the body; ?{query_name}= is for a {NPY} body",
                       ("query", query_name), "extra_forbidden")
    return body


def needed_query(value: str | None, name: str, what: str) -> str:
    """The query parameter ``name`` that ``what`` needs; a 422 naming it when it is missing."""
    if value is None:
        raise _refused(f"{what} needs ?{name}=<id>", ("query", name), "missing")
    return value


def read_npy(body: bytes) -> np.ndarray:
    """The float64 array a ``.npy`` body holds (numbers only, no pickled objects); a 422 when it is no such file."""
    if not body.startswith(NPY_MAGIC):
        raise _refused(f"not a .npy file: one starts with {NPY_MAGIC!r} (numpy.save writes it)")
    try:
        array = np.load(io.BytesIO(body), allow_pickle=False)
    except (ValueError, OSError, EOFError) as exc:
        raise _refused(f"not a .npy array of numbers: {str(exc)[:100]}") from None
    if not isinstance(array, np.ndarray) or array.dtype.kind not in ("f", "i", "u"):
        raise _refused(f"a .npy array of numbers is expected, not of dtype {getattr(array, 'dtype', '?')}")
    return array.astype(np.float64, copy=False)


class NpyResponse(Response):
    """An array answered as a ``.npy`` file (float64, C order)."""

    media_type = NPY

    def render(self, content: np.ndarray) -> bytes:
        buffer = io.BytesIO()
        np.save(buffer, np.ascontiguousarray(content, dtype=np.float64), allow_pickle=False)
        return buffer.getvalue()
