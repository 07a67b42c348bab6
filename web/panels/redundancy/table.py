"""The Redundancy panel's texts made of model results: q̇ by every method, side by side, in one table.

A row per method (its label in a ``<th>``, so ``ui.numbers`` reads the numbers of the ``<td>`` only): q̇_i
(rad/s for a revolute joint, m/s for a prismatic one) and ‖q̇‖. A method the model refuses (J⁻¹ of a
non-square J) is left out of the table and its reason said under it.
"""
from __future__ import annotations

import html
from typing import Sequence

import numpy as np

from web.display import note_html, number

_BLOCK = ("font-family: ui-monospace, 'DejaVu Sans Mono', monospace; font-size: 0.82em; margin: 2px 0 6px 0;"
          "overflow-x: auto; max-width: 100%")
_CELL = "padding: 0 0.45em; text-align: right; white-space: nowrap;"
#: The rows of [v; ω] by name, to say which values ẋ takes for a task.
TWIST_NAMES = ("v_x", "v_y", "v_z", "ω_x", "ω_y", "ω_z")


def joint_headers(prismatic: Sequence[bool]) -> list[str]:
    """q̇1 (rad/s), q̇2 (m/s), …, then ‖q̇‖."""
    return [f"q̇{i} ({'m/s' if p else 'rad/s'})" for i, p in enumerate(prismatic, start=1)] + ["‖q̇‖"]


def labelled_table(title: str, headers: Sequence[str], rows: Sequence[tuple[str, np.ndarray]], *, testid: str,
                   digits: int = 4, comma: bool = False) -> str:
    """A titled table whose rows carry a label (a ``<th>``) before their numbers (``<td>``)."""
    head = "<tr><th></th>" + "".join(f"<th style='{_CELL}'>{html.escape(h)}</th>" for h in headers) + "</tr>"
    body = "".join(
        f"<tr><th style='{_CELL};text-align:left' data-row='{html.escape(label)}'>{html.escape(label)}</th>"
        + "".join(f"<td style='{_CELL}'>{number(x, digits, comma)}</td>" for x in values) + "</tr>"
        for label, values in rows)
    caption = f"<div style='font-weight:600'>{html.escape(title)}</div>"
    return (f"<div data-testid='{html.escape(testid)}' style=\"{_BLOCK}\">{caption}"
            f"<table style='border-collapse:collapse'>{head}{body}</table></div>")


def refusals(reasons: Sequence[tuple[str, str]]) -> str:
    """One warning line per refused method: "J⁻¹: <the model's reason>"."""
    return "".join(note_html(f"{label}: {reason}", level="warning", testid="redundancy-refused")
                   for label, reason in reasons)
