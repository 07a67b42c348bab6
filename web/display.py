"""Readable HTML for numbers in the GUI: matrices and vectors in a monospace grid.

Panels show model results with ``gui.add_html(matrix_html(...))`` and update them by assigning
``handle.content``. ``testid`` puts a ``data-testid`` on the block, so browser tests can read it.
"""
from __future__ import annotations

import html
import math
from typing import Sequence

import numpy as np

_BLOCK = "font-family: ui-monospace, 'DejaVu Sans Mono', monospace; font-size: 0.82em; margin: 2px 0 6px 0;"
_CELL = "padding: 0 0.45em; text-align: right; white-space: nowrap;"


def number(x: float, digits: int = 4) -> str:
    """x with a fixed number of decimals; -0 printed as 0."""
    text = f"{float(x):.{digits}f}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text


def to_display(value: float, angle: bool) -> float:
    """A model value (rad or m) → the GUI's unit (° or m), rounded off float noise (30° not 29.999…)."""
    return round(math.degrees(value), 6) if angle else round(value, 9)


def from_display(value: float, angle: bool) -> float:
    """A GUI value (° or m) → the model's unit (rad or m)."""
    return math.radians(value) if angle else value


def matrix_html(
    M: np.ndarray, title: str = "", *, digits: int | Sequence[int] = 4, testid: str | None = None,
    headers: Sequence[str] | None = None,
) -> str:
    """A titled grid of the rows of M (2-D) or of the single row M (1-D); ``digits`` per column or for all."""
    rows = np.atleast_2d(np.asarray(M, dtype=float))
    places = [digits] * rows.shape[1] if isinstance(digits, int) else list(digits)
    head = ""
    if headers is not None:
        head = "<tr>" + "".join(f"<th style='{_CELL}'>{html.escape(h)}</th>" for h in headers) + "</tr>"
    body = "".join(
        "<tr>" + "".join(f"<td style='{_CELL}'>{number(x, d)}</td>" for x, d in zip(row, places)) + "</tr>"
        for row in rows
    )
    caption = f"<div style='font-weight:600'>{html.escape(title)}</div>" if title else ""
    attribute = f" data-testid='{html.escape(testid)}'" if testid else ""
    return (
        f"<div{attribute} style=\"{_BLOCK}\">{caption}"
        f"<table style='border-left:1px solid #888;border-right:1px solid #888;border-collapse:collapse'>"
        f"{head}{body}</table></div>"
    )


def note_html(text: str, *, level: str = "info", testid: str | None = None) -> str:
    """A short message; level "error" is shown in red, "warning" in orange."""
    color = {"error": "#c92a2a", "warning": "#d9480f"}.get(level, "inherit")
    attribute = f" data-testid='{html.escape(testid)}'" if testid else ""
    return f"<div{attribute} style='color:{color};font-size:0.85em;margin:2px 0'>{html.escape(text)}</div>"
