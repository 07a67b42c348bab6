"""Panel Derivation (ch. 3, 5, 9): the symbolic models typeset the way the course writes them.

MGD: the T_{i-1,i}, the products from the right T_{k,n} with their intermediate variables D_i,
T_{0,n}, X and the generated "MGD algorithm" (Python source); Jacobian: J, det J and the singular
configurations; dynamic model (n ≤ 3): K, V, A(q), c_ijk, C(q, q̇), g(q). Everything comes from
``server.models.symbolic`` through its bounded worker pool (``run_bounded``), called from a background
thread so the lab stays responsive; the MathML it returns is shown with ``gui.add_html`` (Chromium
renders MathML) and its LaTeX can be downloaded. Recomputed when the robot (a DHM cell) changes.
"""
from __future__ import annotations

import html
import re
import threading
from dataclasses import dataclass
from typing import TYPE_CHECKING

import viser

from server.models.core.errors import ModelInputError
from server.models.core.limits import MAX_SYMBOLIC_DYNAMICS_JOINTS
from server.models.symbolic import run_bounded
from web.display import note_html
from web.i18n import t

if TYPE_CHECKING:
    from web.session import LabSession

KEY = "derivation"
KINDS = ("fk", "jacobian", "dynamics")
_BOX = "overflow-x:auto;font-size:0.9em;line-height:1.35;margin:2px 0"

# Sections of each answer's ``mathml`` dict, with their heading label keys.
SECTIONS = {
    "fk": (("transforms", "derivation.transforms"), ("steps", "derivation.steps"),
           ("intermediates", "derivation.intermediates"), ("T", "derivation.T"), ("X", "derivation.X")),
    "jacobian": (("J", "derivation.J"), ("det", "derivation.det"), ("singular", "derivation.singular")),
    "dynamics": (("K", "derivation.dynamics"), ("V", None), ("A", None), ("christoffel", None), ("C", None),
                 ("g", None)),
}


def parse_symbols(text: str) -> list[str]:
    """'a2, r7 alpha1' → ['a2', 'r7', 'alpha1'] (commas or spaces)."""
    return [name for name in re.split(r"[,\s;]+", text.strip()) if name]


def math_html(session: LabSession, kind: str, answer: dict) -> str:
    """The typeset sections of one answer (MathML blocks under their headings)."""
    parts = []
    mathml = answer.get("mathml") or {}
    for section, heading in SECTIONS[kind]:
        blocks = mathml.get(section) or []
        if not blocks:
            continue
        if heading:
            parts.append(f"<div style='font-weight:600;margin-top:6px'>{html.escape(t(session, heading))}</div>")
        if section == "det" and answer.get("det_of"):
            parts.append(f"<div style='font-size:0.8em'>{html.escape(answer['det_of'])}</div>")
        parts.extend(blocks)
    style = ("<style>[data-testid=derivation-math] mtd{padding:1px 5px}"
             "[data-testid=derivation-math] math{margin:5px 0}</style>")
    return f"{style}<div data-testid='derivation-math' data-kind='{kind}' style='{_BOX}'>{''.join(parts)}</div>"


@dataclass
class _Derivation:
    """The derivation asked last: its number (a newer one makes an older answer stale), kind and LaTeX."""

    generation: int = 0
    latex: str | None = None
    kind: str = "fk"


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Derivation panel into ``tab``."""
    gui = session.client.gui
    labels = {t(session, f"derivation.model.{k}"): k for k in KINDS}
    state = _Derivation()

    with tab:
        model = gui.add_dropdown(t(session, "derivation.model"), tuple(labels), initial_value=next(iter(labels)))
        symbols = gui.add_text(t(session, "derivation.symbols"), initial_value="")
        derive = gui.add_button(t(session, "derivation.derive"))
        download = gui.add_button(t(session, "derivation.download"), disabled=True)
        status = gui.add_html("")
        body = gui.add_html("")
        code = gui.add_markdown("")

    def show(generation: int, kind: str, answer: dict) -> None:
        if generation != state.generation:
            return                      # a newer derivation was asked for meanwhile
        if answer.get("timed_out") or not answer.get("complete", True):
            status.content = note_html(t(session, "derivation.timed_out", reason=answer.get("reason") or ""),
                                       level="warning", testid="derivation-status")
        else:
            status.content = note_html(t(session, "derivation.done", seconds=answer.get("seconds", 0)),
                                       testid="derivation-status")
        body.content = math_html(session, kind, answer)
        algorithm = answer.get("algorithm") if kind == "fk" else None
        code.content = (f"**{t(session, 'derivation.algorithm')}**\n\n```python\n{algorithm}```"
                        if algorithm else "")
        state.latex = answer.get("latex")
        download.disabled = not state.latex

    def work(generation: int, kind: str, robot, names: list[str]) -> None:
        try:
            answer = run_bounded(kind, robot, symbols=names)
        except ModelInputError as exc:
            if generation == state.generation:
                status.content = note_html(exc.reason, level="error", testid="derivation-status")
            return
        show(generation, kind, answer)

    def recompute(s: LabSession) -> None:
        kind = labels.get(model.value, "fk")
        state.generation += 1
        state.kind, state.latex = kind, None
        download.disabled = True
        if kind == "dynamics" and s.robot.dof > MAX_SYMBOLIC_DYNAMICS_JOINTS:
            status.content = note_html(t(s, "derivation.too_big"), level="warning", testid="derivation-status")
            body.content, code.content = "", ""
            return
        status.content = note_html(t(s, "derivation.computing"), testid="derivation-status")
        threading.Thread(target=work, args=(state.generation, kind, s.robot, parse_symbols(symbols.value)),
                         daemon=True, name="derivation").start()

    @download.on_click
    def _download(_: viser.GuiEvent) -> None:
        if state.latex:
            name = re.sub(r"[^A-Za-z0-9_]+", "_", session.robot.name).strip("_") or "robot"
            session.client.send_file_download(f"{state.kind}_{name}.tex", state.latex.encode(),
                                              save_immediately=True)

    derive.on_click(lambda _: recompute(session))
    model.on_update(lambda _: recompute(session))
    symbols.on_update(lambda _: recompute(session))
    session.on_robot_change(recompute)
    recompute(session)
