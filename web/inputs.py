"""Numbers typed into the GUI's text fields: "1, 2, 3" and points "x, y; x, y; …".

Every panel parses its text fields here; a malformed text raises ``ModelInputError`` naming the field, which
the panel shows like any refused input. Units are the field's own (the panel converts degrees, if any).
"""
from __future__ import annotations

import numpy as np

from server.models.errors import ModelInputError


def numbers(text: str, count: int | tuple[int, ...], field: str, *, fill: bool = False) -> np.ndarray:
    """The comma- (or semicolon-) separated finite numbers of ``text``, exactly ``count`` of them (or one of the
    counts in a tuple); with ``fill``, a single number stands for all ``count`` (an int)."""
    try:
        values = np.array([float(x) for x in text.replace(";", ",").split(",") if x.strip()], dtype=float)
    except ValueError:
        raise ModelInputError(field, "type numbers separated by commas") from None
    counts = (count,) if isinstance(count, int) else tuple(count)
    if fill and values.size == 1 and isinstance(count, int):
        values = np.full(count, values[0])
    if values.size not in counts or not np.all(np.isfinite(values)):
        raise ModelInputError(field, f"expected {' or '.join(map(str, counts))} finite numbers, got {values.size}")
    return values


def points(text: str, dim: int, field: str) -> np.ndarray:
    """Points "x, y; x, y; …" (``dim`` coordinates each, ";" between points) as a (k, dim) array (k ≥ 0)."""
    rows = [row for row in text.split(";") if row.strip()]
    if not rows:
        return np.zeros((0, dim))
    return np.array([numbers(row, dim, field) for row in rows])
