"""What the Workspace panel draws: the cloud coloured by w, the section (ρ, h) as a uPlot scatter and as a
polygon in the vertical half-plane x_0 z_0, and the envelope figures beside the datasheet's."""
from __future__ import annotations

import html
from typing import TYPE_CHECKING, Literal

import numpy as np
import viser
from viser import uplot

from server.models.arm.workspace import Reach, Workspace
from web.chart_export import Chart
from web.display import number
from web.i18n import t
from web.scene import pose, segments

if TYPE_CHECKING:
    from web.session import LabSession

#: Colour stops of the manipulability scale, from w = 0 (singular, dark blue) to the largest w sampled (yellow).
W_COLORS = np.array([(68, 1, 84), (59, 82, 139), (33, 145, 140), (94, 201, 98), (253, 231, 37)], dtype=float)
OUTLINE_COLOR = (201, 42, 42)
SECTION_COLOR = "#1c7ed6"
REACH_COLOR = "#2f9e44"
DATASHEET_COLOR = "#c92a2a"
#: The datasheet's envelope (course, ch. 1 §1.3, the TX2-60's table "ENVELOPPE DE TRAVAIL"), m, by preset id,
#: point and figure, with the course's own label of each line.
DATASHEET: dict[str, dict[str, dict[str, tuple[float, str]]]] = {
    "tx2_60": {
        "wrist": {"max_radius": (0.600, "Rayon maxi entre axes 1 et 5 (R.M)"),
                  "min_radius": (0.190, "Rayon mini entre axes 1 et 5 (R.m1)")},
        "tool": {"max_radius": (0.670, "Rayon (entre les axes 1 et 6)")},
    },
}
FIGURES = ("max_radius", "min_radius", "max_height", "min_height")


def w_colors(w: np.ndarray) -> np.ndarray:
    """RGB (m, 3) uint8 of each sample's w on the scale 0 … max w (all dark blue when every w is 0)."""
    top = float(np.max(w)) if w.size else 0.0
    s = np.zeros_like(w) if top <= 0 else np.clip(w / top, 0.0, 1.0)
    stops = np.linspace(0.0, 1.0, len(W_COLORS))
    return np.column_stack([np.interp(s, stops, W_COLORS[:, c]) for c in range(3)]).astype(np.uint8)


def w_legend(session: LabSession, w: np.ndarray) -> str:
    """The colour bar of w with its two ends."""
    css = ", ".join(f"rgb({r:.0f},{g:.0f},{b:.0f})" for r, g, b in W_COLORS)
    top = float(np.max(w)) if w.size else 0.0
    comma = session.language == "fr"
    return (f"<div data-testid='workspace-legend' style='font-size:0.8em;margin:2px 0'>"
            f"{html.escape(t(session, 'workspace.legend'))}"
            f"<div style='height:10px;background:linear-gradient(to right, {css});border-radius:2px'></div>"
            f"<div style='display:flex;justify-content:space-between'><span>0</span>"
            f"<span>{number(top, 4, comma)}</span></div></div>")


def datasheet(robot_id: str | None, point: str) -> dict[str, tuple[float, str]]:
    """The datasheet's figures (m, course label) for this robot and point; empty for the other robots."""
    return DATASHEET.get(robot_id or "", {}).get(point, {})


def reach_html(session: LabSession, reach: Reach, sheet: dict[str, tuple[float, str]]) -> str:
    """The four envelope figures in mm, each beside the datasheet's when the course prints it."""
    comma = session.language == "fr"
    cell = "padding:0 0.45em;text-align:right;white-space:nowrap"
    head = "".join(f"<th style='{cell}'>{html.escape(t(session, k))}</th>"
                   for k in ("workspace.figure", "workspace.lab_mm", "workspace.datasheet_mm"))
    rows = []
    for name in FIGURES:
        value = getattr(reach, name)
        sheet_value, label = sheet.get(name, (None, ""))
        shown = "—" if sheet_value is None else number(sheet_value * 1000, 0, comma)
        title = f" title='{html.escape(label)}'" if label else ""
        rows.append(f"<tr data-figure='{name}'><td style='{cell};text-align:left'>"
                    f"{html.escape(t(session, 'workspace.' + name))}</td><td style='{cell}'>"
                    f"{number(value * 1000, 1, comma)}</td><td style='{cell}'{title}>{shown}</td></tr>")
    notes = "".join(f"<div>{html.escape(label)} : {number(v * 1000, 0, comma)} mm</div>" for v, label in sheet.values())
    source = (f"<div style='font-size:0.85em;margin-top:3px'>{html.escape(t(session, 'workspace.source'))}{notes}</div>"
              if sheet else "")
    return (f"<div data-testid='workspace-reach' style='font-size:0.82em;overflow-x:auto'>"
            f"<div style='font-weight:600'>{html.escape(t(session, 'workspace.reach'))}</div>"
            f"<table style='border-collapse:collapse'><tr>{head}</tr>{''.join(rows)}</table>{source}</div>")


def _marks(scale: str, side: Literal[0, 1], values: list[float], color: str,
           dash: tuple[float, ...] = ()) -> uplot.Axis:
    """An axis whose grid lines mark ``values`` on ``scale`` (the envelope figures on the section chart)."""
    grid: dict[str, object] = {"show": True, "stroke": color, "width": 1.5}
    if dash:
        grid["dash"] = dash
    return {"scale": scale, "side": side, "splits": tuple(values), "values": tuple(f"{v:.0f}" for v in values),
            "stroke": color, "grid": grid, "ticks": {"show": True, "stroke": color}}  # type: ignore[typeddict-item]


def section_points(ws: Workspace) -> tuple[np.ndarray, np.ndarray]:
    """(ρ, h) in mm of the section through z_0, by increasing ρ (the model's order among equal ρ)."""
    assert ws.sections is not None
    section = ws.sections[0].points * 1000.0
    by_rho = np.argsort(section[:, 0], kind="stable")
    return section[by_rho, 0], section[by_rho, 1]


def section_export(session: LabSession, ws: Workspace) -> Chart:
    """The section as a chart to download: ρ then h (mm) per row; its PNG a scatter of the samples."""
    rho, h = section_points(ws)
    return Chart(t(session, "workspace.section"), rho, (h,), (t(session, "workspace.h"),), (SECTION_COLOR,),
                 x_label=t(session, "workspace.rho"), points=True)


def section_chart(session: LabSession, gui: viser.GuiApi, ws: Workspace,
                  sheet: dict[str, tuple[float, str]], order: float) -> viser.GuiUplotHandle:
    """The section through z_0 as a scatter of (ρ, h) in mm, the envelope figures as green lines, the
    datasheet's radii as dashed red lines."""
    rho, h = section_points(ws)
    reach = ws.reach
    axes: list[uplot.Axis] = [{"label": t(session, "workspace.rho")}, {"label": t(session, "workspace.h")},
                              _marks("x", 0, [reach.min_radius * 1000, reach.max_radius * 1000], REACH_COLOR),
                              _marks("y", 1, [reach.min_height * 1000, reach.max_height * 1000], REACH_COLOR)]
    radii = [v * 1000 for name, (v, _) in sheet.items() if name.endswith("radius")]
    if radii:
        axes.append(_marks("x", 0, radii, DATASHEET_COLOR, (6, 4)))
    series: tuple[uplot.Series, ...] = (
        {"label": t(session, "workspace.rho")},
        {"label": t(session, "workspace.h"), "stroke": "rgba(0,0,0,0)", "width": 0.5,
         "points": {"show": True, "size": 3, "space": 0, "fill": SECTION_COLOR, "stroke": SECTION_COLOR}},
    )
    return gui.add_uplot((rho, h), series, title=t(session, "workspace.section"), scales={"x": {"time": False}},
                         axes=tuple(axes), legend={"show": False}, aspect=1.0, order=order)


def draw_section_outline(session: LabSession, ws: Workspace, frame: viser.FrameHandle) -> None:
    """The outline of the section, closed, in the vertical half-plane x_0 z_0 (ρ along x_0, h along z_0), under
    ``frame`` (placed at R_0)."""
    assert ws.sections is not None
    outline = ws.sections[0].outline
    closed = np.vstack([outline, outline[:1]])
    polygon = np.column_stack([closed[:, 0], np.zeros(len(closed)), closed[:, 1]])
    wxyz, position = pose(session.robot.base)
    frame.wxyz, frame.position = wxyz, position
    session.client.scene.add_line_segments(f"{frame.name}/outline", segments(polygon), OUTLINE_COLOR, thickness=3.0,
                            thickness_units="screen")
