"""NumPy's ``.npy`` format as a request and response body (``application/x-npy``), for scripts that move big
batches: no text to parse or print, 8 bytes a number (``np.save`` / ``np.load`` on the client's side).

A batch route takes either body: JSON (its declared model, the robot inside) or .npy (the array alone, the
robot's id in the query); :func:`request_body` documents both."""
from __future__ import annotations

import io
import math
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


_HEADER_READERS = {(1, 0): np.lib.format.read_array_header_1_0, (2, 0): np.lib.format.read_array_header_2_0}


def read_npy(body: bytes) -> np.ndarray:
    """The float64 array a ``.npy`` body holds (numbers only, no pickled objects); a 422 when it is no such file.

    The header is read first and its shape held to the bytes that follow it: a 200-byte file that declares
    10¹⁰ rows is refused, not allocated."""
    if not body.startswith(NPY_MAGIC):
        raise _refused(f"not a .npy file: one starts with {NPY_MAGIC!r} (numpy.save writes it)")
    stream = io.BytesIO(body)
    try:
        version = np.lib.format.read_magic(stream)
        read_header = _HEADER_READERS.get(version)
        if read_header is None:
            raise ValueError(f".npy format version {version[0]}.{version[1]} (1.0 and 2.0 are read)")
        shape, fortran_order, dtype = read_header(stream)
    except (ValueError, OSError, EOFError) as exc:
        raise _refused(f"not a .npy array of numbers: {str(exc)[:100]}") from None
    if dtype.kind not in ("f", "i", "u") or dtype.hasobject:
        raise _refused(f"a .npy array of numbers is expected, not of dtype {dtype}")
    data = memoryview(body)[stream.tell():]
    if math.prod(shape) * dtype.itemsize != len(data):
        raise _refused(f"the header's shape {shape} of {dtype} needs {math.prod(shape) * dtype.itemsize} bytes of "
                       f"data; the body holds {len(data)}")
    array = np.frombuffer(data, dtype=dtype).reshape(shape, order="F" if fortran_order else "C")
    return array.astype(np.float64)


def _header(shape: tuple[int, ...]) -> bytes:
    """The header of a .npy file (version 1.0) of a float64 array of ``shape``, C order."""
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False, "shape": shape})
    return header.getvalue()


class NpyResponse(Response):
    """An array answered as a ``.npy`` file (float64, C order): an array, copied once into the answer, or the
    bytes of :func:`npy_answer`, sent as they are."""

    media_type = NPY

    def render(self, content: np.ndarray | memoryview) -> bytes | memoryview:
        if isinstance(content, memoryview):
            return content
        array = np.ascontiguousarray(content, dtype="<f8")
        return b"".join((_header(array.shape), array.data))


def npy_answer(shape: tuple[int, ...]) -> tuple[memoryview, np.ndarray]:
    """The bytes of a ``.npy`` file of a float64 array of ``shape``, and that array, a view into them for the
    model to fill: the answer is then neither copied nor its memory faulted in twice (~9 ms for 12.8 MB)."""
    header = _header(shape)
    data = bytearray(len(header) + 8 * math.prod(shape))
    data[:len(header)] = header
    return memoryview(data), np.frombuffer(data, dtype="<f8", offset=len(header)).reshape(shape)
