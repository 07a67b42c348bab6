"""Errors raised by the models for input they cannot accept.

A model refuses malformed input with :class:`ModelInputError`, naming the offending field
(a dotted path such as ``"joints[2].sigma"``) and the reason. The REST API turns it into a 422;
the lab shows the reason next to the widget. A valid question without a solution is *not* an
error: the model answers it with a stated fact (``converged=False``, ``reachable=False``, ...).
"""
from __future__ import annotations

import math


class ModelInputError(ValueError):
    """Input the models refuse: ``field`` is a dotted path, ``reason`` a sentence for a human."""

    def __init__(self, field: str, reason: str) -> None:
        super().__init__(f"{field}: {reason}" if field else reason)
        self.field = field
        self.reason = reason


def require_positive(value: float, field: str, what: str = "the value", unit: str = "") -> float:
    """``value`` as a float if it is a finite number > 0, else ModelInputError(field, ...) saying so
    (``what`` names the quantity, ``unit`` its SI unit, e.g. "s")."""
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ModelInputError(field, f"{what} must be a number{' in ' + unit if unit else ''}") from None
    if not (math.isfinite(value) and value > 0.0):
        raise ModelInputError(field, f"{what} must be a finite number > 0{' ' + unit if unit else ''}, got {value:g}")
    return value
