"""Fast JSON responses: numpy arrays are serialised directly by orjson (no jsonable_encoder pass), and the
content of each is read off the model's result object by the route's declared Out schema (:func:`out`)."""
from __future__ import annotations

from collections.abc import AsyncIterator
from dataclasses import dataclass
from functools import cache
from types import UnionType
from typing import Any, Union, get_args, get_origin

import numpy as np
import orjson
from fastapi.responses import JSONResponse, StreamingResponse
from pydantic import BaseModel

from server.api.json_text import arrays_text

_OPTIONS = orjson.OPT_SERIALIZE_NUMPY | orjson.OPT_NON_STR_KEYS


def _fallback(value: Any) -> Any:
    """What orjson cannot take natively: strided array views and numpy scalars of other types."""
    if isinstance(value, np.ndarray):
        return np.ascontiguousarray(value)
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"cannot serialise {type(value).__name__}")


class NumpyJSONResponse(JSONResponse):
    """A JSON response whose content may hold numpy arrays and scalars.

    Routes return it directly, so FastAPI skips its generic encoder and its response_model validation (the
    tests validate every answer against the declared schema instead); the ``response_model`` documents the
    shape in OpenAPI and :func:`out` builds the content from it.
    """

    media_type = "application/json"

    def render(self, content: Any) -> bytes:
        return b"".join(json_pieces(content))


@dataclass(frozen=True)
class JSONPieces:
    """A JSON answer as the pieces of its text (:func:`json_pieces`), sent or written out without being joined
    first (a join of 33 MB costs ~30 ms of fresh pages)."""

    pieces: list[bytes | memoryview]

    @classmethod
    def of(cls, content: Any) -> JSONPieces:
        return cls(json_pieces(content))

    @classmethod
    def compiled(cls, content: Any) -> JSONPieces | None:
        """:meth:`of` when server.api.json_text writes every large float64 array of ``content``; None otherwise,
        before orjson writes any (it holds the GIL while it does)."""
        pieces = _pieces(content, compiled_only=True)
        return None if pieces is None else cls(pieces)


class PiecesResponse(StreamingResponse):
    """A JSON answer sent as its pieces, one body message each, with its Content-Length (not chunked)."""

    def __init__(self, answer: JSONPieces) -> None:
        async def pieces() -> AsyncIterator[bytes | memoryview]:
            for piece in answer.pieces:
                yield piece
        super().__init__(pieces(), media_type="application/json",
                         headers={"content-length": str(sum(len(piece) for piece in answer.pieces))})


def json_pieces(content: Any) -> list[bytes | memoryview]:
    """orjson's text of ``content`` in pieces to be joined; an object's large float64 members are written by
    server.api.json_text (the same bytes, in a fraction of the time for an FK batch's frames and points)."""
    pieces = _pieces(content, compiled_only=False)
    assert pieces is not None
    return pieces


def _pieces(content: Any, compiled_only: bool) -> list[bytes | memoryview] | None:
    """:func:`json_pieces`; None, with ``compiled_only``, when json_text does not write a large array of it."""
    if not (isinstance(content, dict) and all(isinstance(key, str) for key in content)
            and any(_large(value) for value in content.values())):
        return [_dumps(content)]
    large = [key for key, value in content.items() if _large(value)]
    written = dict(zip(large, arrays_text([content[key] for key in large])))
    if compiled_only and any(text is None for text in written.values()):
        return None
    pieces: list[bytes | memoryview] = []
    for key, value in content.items():
        pieces += [b"," if pieces else b"{", _dumps(key), b":"]
        text = written.get(key)
        pieces += text if text is not None else [_dumps(value)]
    return [*pieces, b"}"]


#: Float64 arrays of at least this many numbers are written by server.api.json_text, not orjson.
WRITTEN_FROM = 4096


def _large(value: Any) -> bool:
    return isinstance(value, np.ndarray) and value.dtype == np.float64 and value.size >= WRITTEN_FROM


def _dumps(value: Any) -> bytes:
    return orjson.dumps(value, option=_OPTIONS, default=_fallback)


def _held_model(annotation: Any) -> tuple[type[BaseModel] | None, bool]:
    """The Out schema a field holds (alone, optional, or as a list), and whether it is a list of them."""
    if get_origin(annotation) in (Union, UnionType):
        options = [a for a in get_args(annotation) if a is not type(None)]
        if len(options) != 1:
            return None, False
        annotation = options[0]
    if get_origin(annotation) is list:
        (item,) = get_args(annotation)
        return (item, True) if isinstance(item, type) and issubclass(item, BaseModel) else (None, False)
    return (annotation, False) if isinstance(annotation, type) and issubclass(annotation, BaseModel) else (None, False)


_Field = tuple[str, str, type[BaseModel] | None, bool]


@cache
def _plan(schema: type[BaseModel]) -> tuple[frozenset[str], tuple[_Field, ...]]:
    """The field names of ``schema``, and per field: its name, its JSON key (the alias), the Out schema it holds,
    whether a list of them (worked out once per schema: :func:`out` runs on every answer)."""
    fields = tuple((name, info.alias or name, *_held_model(info.annotation)) for name, info in schema.model_fields.items())
    return frozenset(schema.model_fields), fields


def out(schema: type[BaseModel], source: object, /, **given: Any) -> dict[str, Any]:
    """The JSON object of ``schema``: each field (under its alias) is ``given[name]`` when given, else the
    attribute ``name`` of ``source`` (the model's result, a dataclass); a field holding an Out schema is
    read the same way from the object it gets (a dict is taken as built). The schema is the one list of the
    fields: a field the source lacks raises AttributeError, a ``given`` name the schema lacks TypeError."""
    names, fields = _plan(schema)
    if not given.keys() <= names:
        raise TypeError(f"{schema.__name__} has no field {', '.join(sorted(given.keys() - names))}")
    content: dict[str, Any] = {}
    for name, key, held, many in fields:
        value = given[name] if name in given else getattr(source, name)
        if held is not None and value is not None:
            value = [_built(held, v) for v in value] if many else _built(held, value)
        content[key] = value
    return content


def _built(schema: type[BaseModel], value: Any) -> Any:
    return value if isinstance(value, dict) else out(schema, value)
