"""Numbers typed into the GUI's text fields: "1, 2, 3", points "x, y; x, y; …" and DHM tables.

Every panel parses its text fields here; a malformed text raises ``ModelInputError`` naming the field, which
the panel shows like any refused input. Units are the field's own (the panel converts degrees, if any).
"""
from __future__ import annotations

import re
from typing import Sequence, cast

import numpy as np

from server.models.core.errors import ModelInputError
from server.models.core.limits import MAX_JOINTS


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


def dhm_rows(text: str, field: str) -> np.ndarray:
    """A DHM table typed one joint per line (or ";" between joints): "σ a α r θ", the numbers separated by
    spaces, tabs or commas → (n, 5), 1 ≤ n ≤ MAX_JOINTS, σ ∈ {0, 1} (units are the panel's)."""
    lines = [line for line in re.split(r"[;\n]", text) if line.strip()]
    if not 1 <= len(lines) <= MAX_JOINTS:
        raise ModelInputError(field, f"type 1 to {MAX_JOINTS} rows, one joint per line: σ a α r θ")
    rows = []
    for k, line in enumerate(lines, start=1):
        try:
            row = [float(x) for x in _dhm_fields(line)]
        except ValueError:
            raise ModelInputError(field, f"row {k}: type numbers only (σ a α r θ)") from None
        if len(row) != 5 or not all(np.isfinite(row)):
            raise ModelInputError(field, f"row {k}: expected 5 finite numbers (σ a α r θ), got {len(row)}")
        if row[0] not in (0.0, 1.0):
            raise ModelInputError(field, f"row {k}: σ is 0 (revolute) or 1 (prismatic)")
        rows.append(row)
    return np.array(rows)


def _dhm_fields(line: str) -> list[str]:
    """The five fields of a typed DHM row: separated by spaces (then "0,3" is a French decimal comma, and a comma
    after a field is a separator: "0, 0.3, 90") or, with no space at all, by commas ("0,0.3,90,0,0")."""
    parts = line.split()
    if len(parts) == 1:
        return [field for field in parts[0].split(",") if field]
    return [part.strip(",").replace(",", ".") for part in parts if part.strip(",")]


def vector(values: np.ndarray) -> Sequence[float]:
    """An array passed to a model function annotated ``Sequence[float]`` (the models take arrays: they call
    ``np.asarray``); only the annotation differs, the values are not copied."""
    return cast("Sequence[float]", values)


def rows(values: np.ndarray) -> Sequence[Sequence[float]]:
    """A (k, m) array passed to a model function annotated ``Sequence[Sequence[float]]`` (see :func:`vector`)."""
    return cast("Sequence[Sequence[float]]", values)
