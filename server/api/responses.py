"""Fast JSON responses: numpy arrays are serialised directly by orjson (no jsonable_encoder pass)."""
from __future__ import annotations

from typing import Any

import numpy as np
import orjson
from fastapi.responses import JSONResponse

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

    Routes return it directly, so FastAPI skips its generic encoder; the route's
    ``response_model`` still documents the shape in OpenAPI.
    """

    media_type = "application/json"

    def render(self, content: Any) -> bytes:
        return orjson.dumps(content, option=_OPTIONS, default=_fallback)
