"""The API's 422 answers: a request validation error or a model's refusal as ``{"detail": [...]}``, each error
with its ``loc``, ``msg`` and ``type``, the input shown back as a short prefix at most. Used by the app's
exception handlers and by the batch workers (server.api.offload), which answer in another process."""
from __future__ import annotations

import math
import re
from typing import Any

import orjson
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError

from server.models.core.errors import ModelInputError

_INDEX = re.compile(r"\[(\d+)\]")
#: Characters of an input (or of its JSON) an error message shows back; the rest is cut, marked "…".
ECHO_CHARS = 100
#: Characters of an error's message (a model's reason may quote a name of the input).
MESSAGE_CHARS = 300


def _loc(field: str) -> list[str | int]:
    """"robot.joints[2].sigma" → ["body", "robot", "joints", 2, "sigma"] (FastAPI's own loc style)."""
    loc: list[str | int] = ["body"]
    for part in field.split("."):
        name, *indices = _INDEX.split(part)
        if name:
            loc.append(name)
        loc.extend(int(i) for i in indices if i)
    return loc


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


def validation_error_content(exc: RequestValidationError) -> dict[str, Any]:
    """The body of the 422 for a request that does not match its schema (50 errors at most)."""
    return {"detail": jsonable_encoder([_error(error) for error in exc.errors()[:50]])}


def model_error_content(exc: ModelInputError) -> dict[str, Any]:
    """The body of the 422 for an input the model refuses: where (its field as a loc) and why."""
    return {"detail": [{"loc": _loc(_cut(exc.field, MESSAGE_CHARS)), "msg": _cut(exc.reason, MESSAGE_CHARS),
                        "type": "value_error"}]}
