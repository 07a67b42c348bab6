"""The Derivation panel's wiring: the model dropdown, symbols and split p to ``symbolic.derive``, off the GUI thread."""
from __future__ import annotations

import html
import re
import threading
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import viser

from server.models.core.errors import ModelInputError
from server.models.core.limits import MAX_SYMBOLIC_DYNAMICS_JOINTS
from server.models.symbolic import BoundedAnswer, PaulAnswer, derive
from web.display import decimal, note_html, reason_text
from web.i18n import t
from web.panels.derivation.paul import paul_html, paul_latex
from web.widgets import set_value

if TYPE_CHECKING:
    from web.session import LabSession

KEY = "derivation"
KINDS = ("fk", "jacobian", "dynamics", "paul")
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


def math_html(session: LabSession, kind: str, answer: Any) -> str:
    """The typeset sections of one answer dataclass (MathML blocks under their headings); Paul's method as its steps."""
    if isinstance(answer, PaulAnswer):
        return paul_html(session, answer)
    parts = []
    mathml = getattr(answer, "mathml", None) or {}
    for section, heading in SECTIONS[kind]:
        blocks = mathml.get(section) or []
        if not blocks:
            continue
        if heading:
            parts.append(f"<div style='font-weight:600;margin-top:6px'>{html.escape(t(session, heading))}</div>")
        if section == "det" and getattr(answer, "det_of", None):
            parts.append(f"<div style='font-size:0.8em'>{html.escape(answer.det_of)}</div>")
        parts.extend(blocks)
    style = ("<style>[data-testid=derivation-math] mtd{padding:1px 5px}"
             "[data-testid=derivation-math] math{margin:5px 0}</style>")
    return f"{style}<div data-testid='derivation-math' data-kind='{kind}' style='{_BOX}'>{''.join(parts)}</div>"


def splits(session: LabSession) -> tuple[str, ...]:
    """The splits p = 0 … n−1 of Paul's method for the session's robot."""
    return tuple(str(p) for p in range(max(session.robot.dof, 1)))


@dataclass
class _Derivation:
    """The derivation asked last: its number (a newer one makes an older answer stale), kind and LaTeX."""

    generation: int = 0
    latex: str | None = None
    kind: str = "fk"
    built: int = 0                  # the session's GUI generation these widgets belong to

    def current(self, session: LabSession, generation: int) -> bool:
        """True while derivation ``generation`` is still wanted and its widgets still exist (a language switch
        rebuilds the GUI and removes them)."""
        return generation == self.generation and session.gui_generation == self.built


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Derivation panel into ``tab``."""
    gui = session.client.gui
    labels = {t(session, f"derivation.model.{k}"): k for k in KINDS}
    state = _Derivation(built=session.gui_generation)

    with tab:
        model = gui.add_dropdown(t(session, "derivation.model"), tuple(labels), initial_value=next(iter(labels)))
        symbols = gui.add_text(t(session, "derivation.symbols"), initial_value="")
        split = gui.add_dropdown(t(session, "derivation.split"), splits(session), initial_value="0", visible=False)
        run = gui.add_button(t(session, "derivation.derive"))
        download = gui.add_button(t(session, "derivation.download"), disabled=True)
        status = gui.add_html("")
        body = gui.add_html("")
        code = gui.add_markdown("")

    def show(generation: int, kind: str, bounded: BoundedAnswer[Any], robot_name: str) -> None:
        if not state.current(session, generation):
            return                      # a newer derivation was asked for meanwhile, or the GUI was rebuilt
        if bounded.timed_out or not bounded.complete:
            status.content = note_html(t(session, "derivation.timed_out", reason=reason_text(session, bounded.reason or "")),
                                       level="warning", testid="derivation-status")
        else:
            status.content = note_html(t(session, "derivation.done", seconds=decimal(str(bounded.seconds), session.language == "fr")),
                                       testid="derivation-status")
        answer = bounded.answer
        body.content = "" if answer is None else math_html(session, kind, answer)
        algorithm = getattr(answer, "algorithm", None) if kind == "fk" else None
        code.content = (f"**{t(session, 'derivation.algorithm')}**\n\n```python\n{algorithm}```"
                        if algorithm else "")
        state.latex = (paul_latex(session, robot_name, answer) if isinstance(answer, PaulAnswer)
                       else getattr(answer, "latex", None))
        download.disabled = not state.latex

    def work(generation: int, kind: str, robot, names: list[str], p: int) -> None:
        try:
            extra = {"p": p} if kind == "paul" else {}
            answer = derive(kind, robot, symbols=names, **extra)
        except ModelInputError as exc:
            if state.current(session, generation):
                status.content = note_html(reason_text(session, exc.reason), level="error", testid="derivation-status")
            return
        show(generation, kind, answer, robot.name)

    def recompute(s: LabSession) -> None:
        kind = labels.get(model.value, "fk")
        split.visible = kind == "paul"
        state.generation += 1
        state.kind, state.latex = kind, None
        download.disabled = True
        if kind == "dynamics" and s.robot.dof > MAX_SYMBOLIC_DYNAMICS_JOINTS:
            status.content = note_html(t(s, "derivation.too_big"), level="warning", testid="derivation-status")
            body.content, code.content = "", ""
            return
        status.content = note_html(t(s, "derivation.computing"), testid="derivation-status")
        p = int(split.value) if split.value in splits(s) else 0
        threading.Thread(target=work, args=(state.generation, kind, s.robot, parse_symbols(symbols.value), p),
                         daemon=True, name="derivation").start()

    @download.on_click
    def _download(_: viser.GuiEvent) -> None:
        if state.latex:
            name = re.sub(r"[^A-Za-z0-9_]+", "_", session.robot.name).strip("_") or "robot"
            session.client.send_file_download(f"{state.kind}_{name}.tex", state.latex.encode(),
                                              save_immediately=True)

    def on_robot(s: LabSession) -> None:
        split.options = splits(s)
        if split.value not in split.options:
            set_value(split, "0")
        recompute(s)

    run.on_click(lambda _: recompute(session))
    model.on_update(lambda _: recompute(session))
    symbols.on_update(lambda _: recompute(session))
    split.on_update(lambda _: recompute(session))
    session.on_robot_change(on_robot)
    recompute(session)
