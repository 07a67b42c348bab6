"""Large arrays of numbers in JSON bodies (a batch of 100 000 configurations), validated as arrays.

Pydantic checks a ``list[list[float]]`` one number at a time (a million Python objects for a batch); here the
decoded lists become one numpy array in a single C pass, checked as a whole (kind, shape, finiteness). Only an
array that fails those checks is validated element by element, by the very type it is declared as, so that its
422 names the element at fault (``q[3][2]``) exactly as before; /docs shows that declared type.

A JSON boolean converts silently to a number in numpy: the route's boolean check (server.api.routing), which
reads the decoded body against the declared schema, refuses it.
"""
from __future__ import annotations

from typing import Any

import numpy as np
from pydantic import PlainValidator, TypeAdapter, WithJsonSchema

_NUMBERS = ("f", "i", "u")          # numpy kinds a JSON number decodes to (an integer is taken for a float)


def read_as_array(declared: Any, shape: tuple[tuple[int, int], ...]) -> PlainValidator:
    """The validator of ``Annotated[np.ndarray, read_as_array(declared, shape), documented_as(declared)]``: a
    float64 array whose size along each axis k is within ``shape[k]`` (low, high); when the array checks fail,
    the value is validated as ``declared`` (its list type), for its precise errors. The model checks the values'
    magnitudes."""
    adapter = TypeAdapter(declared)

    def validate(value: Any) -> Any:
        if isinstance(value, np.ndarray):
            return value
        if isinstance(value, list):
            try:
                array = np.array(value)
            except (ValueError, OverflowError):      # ragged rows, integers beyond 64 bits
                array = None
            if array is not None and _fits(array, shape):
                return array.astype(np.float64, copy=False)
        # the precise errors, or a ragged batch the model refuses row by row (q[i]: expected n joint values)
        return adapter.validate_python(value, strict=True)

    return PlainValidator(validate)


def documented_as(declared: Any) -> WithJsonSchema:
    """The JSON schema /docs shows for an array read by :func:`read_as_array`: its declared list type's."""
    return WithJsonSchema(TypeAdapter(declared).json_schema())


def _fits(array: np.ndarray, shape: tuple[tuple[int, int], ...]) -> bool:
    if array.dtype.kind not in _NUMBERS or array.ndim != len(shape):
        return False
    if not all(low <= size <= high for size, (low, high) in zip(array.shape, shape)):
        return False
    return bool(np.isfinite(array).all())         # NaN and ±inf reach here from Python's JSON parser only
