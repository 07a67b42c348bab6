"""The API's route class: a JSON request body is decoded (orjson) and validated off the event loop, strictly.

- Off the loop when large: a large body (an 8 MB batch) takes seconds to decode and validate; done in the event
  loop it would stall every other request, ``/health`` included. It runs in a worker thread, and FastAPI's own
  validation of the body is handed the result. A small body (``INLINE_BODY_BYTES`` at most: a robot, a q) is
  checked in tens of microseconds, less than the hop to a thread costs: on the loop.
- Strict: a JSON ``true`` is not the number 1, nor a string a number. Bodies are validated in pydantic's strict
  mode (which still takes an integer for a float), and a boolean where the schema admits no boolean (a
  ``Literal[0, 1]`` such as ``sigma``) is refused too.
- Every decoding problem is a 422 naming it: not UTF-8 (UTF-16 included), malformed, nested too deeply.
"""
from __future__ import annotations

import inspect
import json
from typing import Any, Callable

import fastapi.routing
import numpy as np
import orjson
from fastapi import Request
from fastapi.exceptions import RequestValidationError
from fastapi.routing import APIRoute
from pydantic import TypeAdapter, ValidationError
from starlette.concurrency import run_in_threadpool

from server.api.json_numbers import numbers_of

#: Depth of nested JSON arrays and objects read at most (no schema of the API needs a tenth of it); orjson's own.
MAX_JSON_DEPTH = 1024
#: Bytes of a JSON body decoded and validated on the event loop (a 32-joint inline robot with its inertias and
#: a q is ~6 kB, and takes < 0.3 ms); a larger one is checked in a worker thread.
INLINE_BODY_BYTES = 16_384

_Loc = tuple[str | int, ...]


class _Checked:
    """A request body decoded and validated in a worker thread: the value, or the validation errors."""

    __slots__ = ("value", "errors")

    def __init__(self, value: Any, errors: list[dict[str, Any]]) -> None:
        self.value = value
        self.errors = errors


def _decode_error(kind: str, msg: str, where: int | str = 0) -> RequestValidationError:
    return RequestValidationError([{"type": kind, "loc": ("body", where), "msg": msg, "input": {}}])


def decode_json(body: bytes) -> Any:
    """The JSON value of ``body``; RequestValidationError naming the problem when it is not UTF-8 JSON."""
    try:
        return orjson.loads(body)
    except orjson.JSONDecodeError:
        pass
    if body[:2] in (b"\xff\xfe", b"\xfe\xff") or (len(body) > 1 and (body[0] == 0 or body[1] == 0)):
        raise _decode_error("json_invalid", "JSON bodies must be UTF-8; this one looks like UTF-16")
    try:
        text = body.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise _decode_error("json_invalid", f"JSON bodies must be UTF-8; byte {exc.start} is not", exc.start) from None
    try:
        # orjson refuses NaN and Infinity; the standard parser takes them, so that validation can name the
        # field that is not finite
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise _decode_error("json_invalid", f"malformed JSON: {exc.msg} (character {exc.pos})", exc.pos) from None
    except RecursionError:
        raise _decode_error("json_invalid", f"JSON nested more than {MAX_JSON_DEPTH} levels deep") from None
    except ValueError as exc:                      # an integer of more digits than Python converts (4300)
        raise _decode_error("json_invalid", f"a number in this JSON is too long to read: {str(exc)[:80]}") from None


def _resolve(schema: dict[str, Any], defs: dict[str, Any]) -> dict[str, Any]:
    while "$ref" in schema:
        schema = defs.get(schema["$ref"].rsplit("/", 1)[-1], {})
    return schema


def _admits_bool(schema: dict[str, Any], defs: dict[str, Any]) -> bool:
    schema = _resolve(schema, defs)
    branches = schema.get("anyOf") or schema.get("oneOf")
    if branches:
        return any(_admits_bool(b, defs) for b in branches)
    if "const" in schema:
        return type(schema["const"]) is bool
    if "enum" in schema:
        return any(type(e) is bool for e in schema["enum"])
    kind = schema.get("type")
    if kind is None:
        return True                                         # any JSON value
    return kind == "boolean" or (isinstance(kind, list) and "boolean" in kind)


_JSON_TYPES: dict[type, tuple[str, ...]] = {dict: ("object",), list: ("array",), str: ("string",),
                                            int: ("integer", "number"), float: ("number",), type(None): ("null",)}


def _fits(value: Any, schema: dict[str, Any]) -> bool:
    kind = schema.get("type")
    if kind is None:
        return True
    kinds = kind if isinstance(kind, list) else [kind]
    return any(k in kinds for k in _JSON_TYPES.get(type(value), ()))


def misplaced_booleans(value: Any, schema: dict[str, Any], defs: dict[str, Any], loc: _Loc = ()) -> list[_Loc]:
    """Where ``value`` holds a JSON boolean that ``schema`` (a JSON schema, refs in ``defs``) admits no boolean at."""
    schema = _resolve(schema, defs)
    if type(value) is bool:
        return [] if _admits_bool(schema, defs) else [loc]
    if len(loc) > MAX_JSON_DEPTH:
        return []
    branches = schema.get("anyOf") or schema.get("oneOf")
    if branches:
        resolved = [_resolve(b, defs) for b in branches]
        first: list[_Loc] | None = None
        for branch in [b for b in resolved if _fits(value, b)] or resolved:
            found = misplaced_booleans(value, branch, defs, loc)
            if not found:
                return []
            first = found if first is None else first
        return first or []
    if isinstance(value, dict):
        properties, extra = schema.get("properties", {}), schema.get("additionalProperties")
        found = []
        for key, item in value.items():
            sub = properties.get(key, extra if isinstance(extra, dict) else None)
            if sub is not None:
                found += misplaced_booleans(item, sub, defs, (*loc, key))
        return found
    if isinstance(value, list):
        prefix, items = schema.get("prefixItems", []), schema.get("items")
        if not prefix and isinstance(items, dict):
            plain = _resolve(items, defs)
            if plain.get("type") in ("number", "integer") and not _admits_bool(plain, defs):
                # the large arrays of numbers: one pass, no call per number
                return [(*loc, i) for i, v in enumerate(value) if v.__class__ is bool]
        found = []
        for i, item in enumerate(value):
            sub = prefix[i] if i < len(prefix) else items
            if isinstance(sub, dict):
                found += misplaced_booleans(item, sub, defs, (*loc, i))
        return found
    return []


class JsonBody:
    """How a JSON body is decoded and validated: by a type adapter, strictly, booleans checked against its schema.

    ``arrays`` names top-level members that hold large arrays of numbers, each with the (low, high) bounds of its
    size per level: each is read straight into a float64 array (server.api.json_numbers) when it is one, and
    decoded with the rest of the body otherwise."""

    def __init__(self, adapter: TypeAdapter[Any], arrays: dict[str, tuple[tuple[int, int], ...]] | None = None) -> None:
        self.adapter = adapter
        schema = adapter.json_schema(mode="validation")
        self.defs: dict[str, Any] = schema.pop("$defs", {})
        self.schema: dict[str, Any] = schema
        self.arrays = arrays or {}

    def decode(self, body: bytes) -> tuple[Any, bytes]:
        """The JSON value of ``body`` and the bytes that were decoded as JSON (the body without the members read
        as arrays); a 422 as :func:`decode_json`'s."""
        read, rest = self._read(body)
        data = self._with_rest(read, rest) if read else None
        if data is None:
            return decode_json(body), body                  # a rest that is no JSON: the error of the body as sent
        return data, rest

    def _read(self, body: bytes) -> tuple[dict[str, np.ndarray], bytes]:
        """The ``arrays`` members the compiled reader reads, and the body without them."""
        read: dict[str, np.ndarray] = {}
        rest = body
        for key, bounds in self.arrays.items():
            found = numbers_of(rest, key, bounds)
            if found is not None:
                read[key], rest = found
        return read, rest

    @staticmethod
    def _with_rest(read: dict[str, np.ndarray], rest: bytes) -> Any | None:
        """The rest of the body decoded, the arrays read in their places; None when the rest is no JSON."""
        try:
            return {**decode_json(rest), **read}
        except RequestValidationError:
            return None

    def compiled_value(self, body: bytes) -> Any | None:
        """:meth:`value` when the compiled reader reads every ``arrays`` member and the rest of the body is JSON
        (a 422 as :meth:`value`'s when that rest is invalid); None otherwise, without decoding the body: a large
        one the reader does not take holds the GIL for a second or so in orjson and pydantic."""
        read, rest = self._read(body)
        data = self._with_rest(read, rest) if len(read) == len(self.arrays) else None
        return None if data is None else self.value(body, (data, rest))

    def check(self, body: bytes, decoded_as: tuple[Any, bytes] | None = None) -> _Checked:
        data, decoded = decoded_as if decoded_as is not None else self.decode(body)
        try:
            value = self.adapter.validate_python(data, strict=True)
        except ValidationError as exc:
            return _Checked(None, [{**e, "loc": ("body", *e["loc"])} for e in exc.errors(include_url=False)])
        # a JSON boolean is spelt true or false: a body without either word has none to look for
        wrong = misplaced_booleans(data, self.schema, self.defs) if b"true" in decoded or b"false" in decoded else []
        if wrong:
            return _Checked(None, [{"type": "number_type", "loc": ("body", *where), "input": True,
                                    "msg": "Input should be a number, not a boolean"} for where in wrong[:20]])
        return _Checked(value, [])

    def value(self, body: bytes, decoded_as: tuple[Any, bytes] | None = None) -> Any:
        """The validated value of ``body`` (of its decoding, when given); RequestValidationError (a 422) naming
        each problem."""
        checked = self.check(body, decoded_as)
        if checked.errors:
            raise RequestValidationError(checked.errors, body=body)
        return checked.value


class _Body(JsonBody):
    """A route's declared JSON body: its FastAPI field's type adapter; FastAPI's own validation of the field is
    handed what :meth:`check` found."""

    def __init__(self, field: Any) -> None:
        super().__init__(field._type_adapter)
        fastapi_validate = field.validate

        def validate(value: Any, values: Any = None, *, loc: _Loc = ()) -> tuple[Any, list[dict[str, Any]]]:
            if isinstance(value, _Checked):
                return value.value, value.errors
            return fastapi_validate(value, values or {}, loc=loc)

        field.validate = validate


def is_json(content_type: str | None) -> bool:
    """Whether a Content-Type header names JSON (``application/json``, ``application/x+json``, any parameters);
    a request without one is taken as JSON, as FastAPI does."""
    if not content_type:
        return True
    media = content_type.partition(";")[0].strip().lower()
    maintype, _, subtype = media.partition("/")
    return maintype == "application" and (subtype == "json" or subtype.endswith("+json"))


def _takes_body_only(dependant: Any) -> bool:
    """Whether an ``async def`` endpoint takes its JSON body and nothing else (no path, query, header or cookie
    parameter, no dependency, no Request): the route may then call it with the checked body itself."""
    others = (dependant.path_params, dependant.query_params, dependant.header_params, dependant.cookie_params,
              dependant.dependencies, dependant.request_param_name, dependant.websocket_param_name,
              dependant.http_connection_param_name, dependant.response_param_name,
              dependant.background_tasks_param_name, dependant.security_scopes_param_name)
    return len(dependant.body_params) == 1 and not any(others) and inspect.iscoroutinefunction(dependant.call)


class OrjsonRoute(APIRoute):
    """APIRoute whose JSON body is decoded with orjson and validated strictly: on the event loop when small, in a
    worker thread when large. An ``async def`` endpoint of the body alone (the cheap models: FK, J, …) is called
    with the checked body directly, without FastAPI's dependency solver (tens of µs per request); any other
    request, a body-less or non-JSON one included, takes FastAPI's own path."""

    def get_route_handler(self) -> Callable:
        handler = super().get_route_handler()
        # FastAPI builds one handler per place the route is included, each over its own dependant (as its own
        # get_route_handler picks it); the body field validated is that one's
        effective = getattr(fastapi.routing, "_effective_route_context_var", None)
        context = effective.get() if effective is not None else None
        route = context if context is not None and context.original_route is self else self
        params = route.dependant.body_params
        body_spec = _Body(params[0]) if len(params) == 1 and not route._embed_body_fields else None
        direct = route.dependant.call if body_spec is not None and _takes_body_only(route.dependant) else None
        name = params[0].name if direct is not None else ""

        async def route_handler(request: Request):
            content_type = request.headers.get("content-type")
            if body_spec is None or not is_json(content_type):
                return await handler(request)
            body = await request.body()
            if len(body) > INLINE_BODY_BYTES:
                checked = await run_in_threadpool(body_spec.check, body)
            elif body:
                checked = body_spec.check(body)
            else:
                return await handler(request)
            if direct is None or content_type is None:
                request._json = checked
                return await handler(request)
            if checked.errors:
                raise RequestValidationError(checked.errors, body=body)
            return await direct(**{name: checked.value})
        return route_handler
