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
    # inverse models (MGI: inverse_geometric, MDI: differential.solve_mdi) and their notes
    (r"J has rank (\d+) of (\d+): the tool cannot move along ", r"J est de rang \1 sur \2 : l'outil ne peut pas se "
     r"déplacer selon "),
    (r"J is singular: J⁺ used instead of J⁻¹", "J est singulière : J⁺ utilisée au lieu de J⁻¹"),
    (r"J is (\d+)×(\d+): the inverse needs a square J \(use pinv, weighted or dls\)",
     r"J est \1×\2 : l'inverse demande une J carrée (utiliser pinv, weighted ou dls)"),
    (r"W is too ill-conditioned: J_W⁺ loses a direction of J \(use weights within a ratio of about (\S+) of each "
     r"other\)", r"W est trop mal conditionnée : J_W⁺ perd une direction de J (poids dans un rapport d'environ \1 "
     r"au plus)"),
    (r"ẋ has (\d+) finite values for this task, got (\d+)", r"ẋ a \1 valeurs finies pour cette tâche, \2 reçues"),
    (r"the full pose was not reached by least squares on all six rows \((.*)\); task '(\w+)': ",
     r"la situation complète n'est pas atteinte par moindres carrés sur les six lignes (\1) ; tâche '\2' : "),
    (r"the asked target is not reached: rows (.+?) are left out \(J has rank (\d+) < 6: this robot cannot take a "
     r"full-pose task here\) and miss by (\S+); the task '(\w+)' \((.+?)\) is met: ",
     r"la cible demandée n'est pas atteinte : les lignes \1 sont laissées de côté (J est de rang \2 < 6 : ce robot "
     r"ne peut pas suivre ici une tâche de situation complète) et manquent de \3 ; la tâche '\4' (\5) est "
     r"remplie : "),
    (r"not converged after (\d+) iterations and (\d+) restarts: the target seems out of reach "
     r"\(best task error (\S+)\)",
     r"pas de convergence après \1 itérations et \2 redémarrages : la cible semble hors d'atteinte "
     r"(meilleure erreur de tâche \3)"),
    (r"out of reach: every solution is beyond the joint limits \((\d+) solutions? outside the joint limits, ",
     r"hors d'atteinte : toutes les solutions sont hors butées (\1 solution(s) hors butées, "),
    (r"out of reach: the target is outside the workspace", "hors d'atteinte : la cible est hors de l'espace de travail"),
    (r"out of reach", "hors d'atteinte"),
    (r"not converged after (\d+) iterations", r"pas de convergence après \1 itérations"),
    (r"converged in (\d+) iterations after (\d+) restarts", r"convergence en \1 itérations après \2 redémarrages"),
    (r"converged in (\d+) iterations", r"convergence en \1 itérations"),
    (r"(\d+) solutions? within the joint limits, (\d+) outside",
     r"\1 solution(s) dans les butées, \2 hors butées"),
    (r" \(Newton's J⁻¹ does not exist: J has rank < 6, J⁺ used\)",
     " (le J⁻¹ de Newton n'existe pas : J est de rang < 6, J⁺ utilisée)"),
    (r"; (\d+) more of the task '(\w+)' miss the asked orientation",
     r" ; \1 autre(s) de la tâche '\2' manquent l'orientation demandée"),
    (r"no closed-form MGI for (\S+) and task '(\w+)': use a numeric method \(newton, gradient, pinv, dls\)",
     r"pas de MGI explicite pour \1 et la tâche '\2' : utiliser une méthode numérique (newton, gradient, pinv, dls)"),
    # the closed forms' descriptions (inverse_closed_form.recognise)
    (r"(\S+) with a spherical wrist \(types 1, 6/3, 2\)", r"\1 à poignet sphérique (types 1, 6/3, 2)"),
    (r"parallel axes, (\S+): planar two-link arm \(type 6\)", r"axes parallèles, \1 : bras plan à deux segments (type 6)"),
    (r"RRRRRR with z_2 ∥ z_3 ∥ z_4, no spherical wrist: UR type \(types 1, 1, 6\)",
     "RRRRRR avec z_2 ∥ z_3 ∥ z_4, sans poignet sphérique : type UR (types 1, 1, 6)"),
    # singularities of the orientation representations (spatial, differential.orientation_rate_map)
    (r"θ = 0: the axis r is undefined, its rate has no value \(rows set to 0\)",
     "θ = 0 : l'axe r n'est pas défini, sa dérivée n'a pas de valeur (lignes mises à 0)"),
    (r"(\w+) is singular here \((.+)\): C = E⁺, not a true inverse",
     r"\1 est singulière ici (\2) : C = E⁺, pas un vrai inverse"),
    (r"t13 = ±1: μ = ±π/2, only t13·λ \+ ν is defined; λ = 0 chosen",
     "t13 = ±1 : μ = ±π/2, seul t13·λ + ν est défini ; λ = 0 choisi"),
    (r"t33 = ±1: θ = 0 or π, only ψ \+ t33·φ is defined; φ = 0 chosen",
     "t33 = ±1 : θ = 0 ou π, seul ψ + t33·φ est défini ; φ = 0 choisi"),
    (r"t31 = ±1: pitch β = ∓π/2, only γ ∓ α is defined; yaw α = 0 chosen",
     "t31 = ±1 : tangage β = ∓π/2, seul γ ∓ α est défini ; lacet α = 0 choisi"),
    (r"the motion diverged \(\|q\| or \|q̇\| over (\S+)\) after t = (\S+) s",
     r"le mouvement a divergé (|q| ou |q̇| au-delà de \1) après t = \2 s"),
)


def reason_text(session: object, reason: str) -> str:
    """A model's ``reason`` in the session's language: French sentences for the common patterns, numbers with
    decimal commas; English as the model wrote it. Every pattern found is replaced, in the table's order: a
    model's sentence may hold another's (an IK reason quotes the closed form's description, a fallback the
    first attempt's reason), so a longer pattern comes before the shorter one it contains."""
    if getattr(session, "language", "en") != "fr":
        return reason
    for pattern, french in _REASONS_FR:
        reason = re.sub(pattern, french, reason)
    return decimal(reason, True)


def joints_to_display(values: Sequence[float] | np.ndarray, sigma: np.ndarray) -> np.ndarray:
    """Per-joint values (rad or m, or their rates: the last axis is the joint) → the GUI's unit: degrees for a
    revolute joint (σ_i = 0), metres for a prismatic one (σ_i = 1)."""
    return np.where(np.asarray(sigma) == 0, np.degrees(np.asarray(values, dtype=float)), values)


def joints_from_display(values: Sequence[float] | np.ndarray, sigma: np.ndarray) -> np.ndarray:
    """The inverse of :func:`joints_to_display`: degrees → rad for a revolute joint, metres kept."""
    return np.where(np.asarray(sigma) == 0, np.radians(np.asarray(values, dtype=float)), values)
