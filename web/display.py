"""Readable HTML for numbers in the GUI: matrices and vectors in a monospace grid.

Panels show model results with ``gui.add_html(matrix_html(...))`` and update them by assigning
``handle.content``. ``testid`` puts a ``data-testid`` on the block, so browser tests can read it.
"""
from __future__ import annotations

import html
import math
import re
from typing import Sequence

import numpy as np

_BLOCK = ("font-family: ui-monospace, 'DejaVu Sans Mono', monospace; font-size: 0.82em; margin: 2px 0 6px 0;"
          " max-width: 100%; overflow-x: auto;")   # a wide matrix scrolls inside its block, never clipped
#: Below this magnitude a value is float noise and shows as 0.
NOISE = 1e-12
_CELL = "padding: 0 0.45em; text-align: right; white-space: nowrap;"


def number(x: float, digits: int = 4, comma: bool = False) -> str:
    """x with a fixed number of decimals; -0 printed as 0; a non-zero value that would print as 0.000 is shown
    with 3 significant digits in scientific notation (2.51e-4); ``comma`` gives a decimal comma (French)."""
    value = float(x)
    text = f"{value:.{digits}f}"
    if float(text) == 0.0:
        text = _scientific(value) if NOISE <= abs(value) else f"{0.0:.{digits}f}"
    return text.replace(".", ",") if comma else text


def _scientific(value: float) -> str:
    """3 significant digits, the exponent without its padding: 2.51e-4."""
    mantissa, exponent = f"{value:.2e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def decimal(text: str, comma: bool) -> str:
    """A number written as text, with a decimal comma when ``comma`` (French); other text unchanged."""
    return re.sub(r"(?<=\d)\.(?=\d)", ",", text) if comma else text


def to_display(value: float, angle: bool) -> float:
    """A model value (rad or m) → the GUI's unit (° or m), rounded off float noise (30° not 29.999…)."""
    return round(math.degrees(value), 6) if angle else round(value, 9)


def from_display(value: float, angle: bool) -> float:
    """A GUI value (° or m) → the model's unit (rad or m)."""
    return math.radians(value) if angle else value


def matrix_html(
    M: np.ndarray, title: str = "", *, digits: int | Sequence[int] = 4, testid: str | None = None,
    headers: Sequence[str] | None = None, comma: bool = False,
) -> str:
    """A titled grid of the rows of M (2-D) or of the single row M (1-D); ``digits`` per column or for all.
    The block scrolls sideways when the grid is wider than the panel; ``comma``: decimal commas (French)."""
    rows = np.atleast_2d(np.asarray(M, dtype=float))
    places = [digits] * rows.shape[1] if isinstance(digits, int) else list(digits)
    head = ""
    if headers is not None:
        head = "<tr>" + "".join(f"<th style='{_CELL}'>{html.escape(h)}</th>" for h in headers) + "</tr>"
    body = "".join(
        "<tr>" + "".join(f"<td style='{_CELL}'>{number(x, d, comma)}</td>" for x, d in zip(row, places)) + "</tr>"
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


#: The models' common ``reason`` sentences (English, in ``server.models``) and their French, as regular
#: expressions; a sentence that matches none is shown as the model wrote it.
_REASONS_FR: tuple[tuple[str, str], ...] = (
    (r"q_min must be smaller than q_max", "q_min doit être inférieur à q_max"),
    (r"q(\d+) = (\S+) is outside its limits \[(\S+), (\S+)\] \(rad or m\)",
     r"q\1 = \2 est hors de ses butées [\3, \4] (rad ou m)"),
    (r"expected (.+) finite numbers, got (\d+)", r"\1 nombres finis attendus, \2 reçus"),
    (r"type numbers separated by commas", "saisir des nombres séparés par des virgules"),
    (r"type 1 to (\d+) rows, one joint per line: σ a α r θ",
     r"saisir 1 à \1 lignes, une articulation par ligne : σ a α r θ"),
    (r"row (\d+): type numbers only \(σ a α r θ\)", r"ligne \1 : des nombres seulement (σ a α r θ)"),
    (r"row (\d+): expected 5 finite numbers \(σ a α r θ\), got (\d+)",
     r"ligne \1 : 5 nombres finis attendus (σ a α r θ), \2 reçus"),
    (r"row (\d+): σ is 0 \(revolute\) or 1 \(prismatic\)", r"ligne \1 : σ vaut 0 (rotoïde) ou 1 (prismatique)"),
    (r"(.+) has (\d+) joints: give (\d+) numbers", r"\1 a \2 articulations : donner \3 nombres"),
    (r"(.+) has (\d+) joints, got (\d+)", r"\1 a \2 articulations, \3 reçues"),
    (r"must be a finite number", "doit être un nombre fini"),
    (r"must be non-negative", "doit être positif ou nul"),
    (r"must be within ±(\S+) \(SI units\)", r"doit rester dans ±\1 (unités SI)"),
    (r"unknown field", "champ inconnu"),
    (r"links without inertial parameters \(mass, com, inertia\): (.+)",
     r"corps sans paramètres inertiels (masse, centre de masse, inertie) : \1"),
    (r"a continuous static state feedback can stabilise a posture",
     "un retour d'état statique continu peut stabiliser une posture"),
    (r"rank\(g_1, …, g_m\) = (\d+) < n = (\d+): no continuous static state feedback U = K\(X\) stabilises a "
     r"fixed posture; use a discontinuous or time-varying law",
     r"rang(g_1, …, g_m) = \1 < n = \2 : aucun retour d'état statique continu U = K(X) ne stabilise une posture "
     r"fixe ; utiliser une loi discontinue ou instationnaire"),
    (r"J is singular: J⁺ used instead of J⁻¹", "J est singulière : J⁺ utilisée au lieu de J⁻¹"),
    (r"out of reach: the target is outside the workspace", "hors d'atteinte : la cible est hors de l'espace de travail"),
    (r"out of reach", "hors d'atteinte"),
    (r"not converged after (\d+) iterations", r"pas de convergence après \1 itérations"),
    (r"converged in (\d+) iterations", r"convergence en \1 itérations"),
    (r"(\d+) solutions? within the joint limits, (\d+) outside",
     r"\1 solution(s) dans les butées, \2 hors butées"),
    (r"the motion diverged \(\|q\| or \|q̇\| over (\S+)\) after t = (\S+) s",
     r"le mouvement a divergé (|q| ou |q̇| au-delà de \1) après t = \2 s"),
)


def reason_text(session: object, reason: str) -> str:
    """A model's ``reason`` in the session's language: French sentences for the common patterns (the first
    pattern found in the sentence is replaced), numbers with decimal commas; English as the model wrote it."""
    if getattr(session, "language", "en") != "fr":
        return reason
    for pattern, french in _REASONS_FR:
        if re.search(pattern, reason):
            return decimal(re.sub(pattern, french, reason, count=1), True)
    return decimal(reason, True)


def joints_to_display(values: Sequence[float] | np.ndarray, sigma: np.ndarray) -> np.ndarray:
    """Per-joint values (rad or m, or their rates: the last axis is the joint) → the GUI's unit: degrees for a
    revolute joint (σ_i = 0), metres for a prismatic one (σ_i = 1)."""
    return np.where(np.asarray(sigma) == 0, np.degrees(np.asarray(values, dtype=float)), values)


def joints_from_display(values: Sequence[float] | np.ndarray, sigma: np.ndarray) -> np.ndarray:
    """The inverse of :func:`joints_to_display`: degrees → rad for a revolute joint, metres kept."""
    return np.where(np.asarray(sigma) == 0, np.radians(np.asarray(values, dtype=float)), values)
