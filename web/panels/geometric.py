"""Panel Geometric (chapter 3, MGD): joint sliders, T_{0,n}, the tool frame, X and each T_{i-1,i}.

Sliders show degrees for a revolute joint (σ_i = 0) and metres for a prismatic one (σ_i = 1),
within [q_min, q_max]; the session holds q in SI units (rad, m). All numbers come from
``server.models.arm.geometric``; the robot itself is drawn by the app (``web.scene.RobotDrawing``).
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import viser

from server.models.arm import geometric
from server.models.core import spatial
from web.display import matrix_html, note_html, reason_text
from web.i18n import t
from web.inputs import vector
from web.scene import frame_name
from web.widgets import JointSliders

if TYPE_CHECKING:
    from web.session import LabSession

# GUI order inside the tab: sliders first, then the results.
_ORDER_SLIDERS, _ORDER_HOME, _ORDER_REPRESENTATION, _ORDER_RESULTS, _ORDER_TRANSFORMS = 1, 2, 3, 4, 5


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Geometric panel into ``tab``."""
    gui = session.client.gui
    state: dict[str, JointSliders | None] = {"sliders": None}
    representations = {t(session, f"rep.{name}"): name for name in spatial.REPRESENTATIONS}

    with tab:
        home = gui.add_button(t(session, "geometric.home"), order=_ORDER_HOME)
        representation = gui.add_dropdown(
            t(session, "geometric.representation"),
            tuple(representations),
            initial_value=t(session, "rep.rpy"),
            order=_ORDER_REPRESENTATION,
        )
        results = gui.add_html("", order=_ORDER_RESULTS)
        transforms_folder = gui.add_folder(t(session, "geometric.transforms"), order=_ORDER_TRANSFORMS)
    transforms: list[viser.GuiHtmlHandle] = []  # one block per T_{i-1,i}: moving q_i re-sends T_{i-1,i} only

    def build_sliders(s: LabSession) -> None:
        if state["sliders"] is not None:
            state["sliders"].remove()
        state["sliders"] = JointSliders(s, tab, t(s, "geometric.joints"), _ORDER_SLIDERS, marks=True)

    def show_results(s: LabSession) -> None:
        model = geometric.forward(s.robot, vector(s.q))
        T_0n = model.T_0n
        position, orientation = geometric.operational_coordinates(model.T, representations[representation.value])
        n, comma = s.robot.dof, s.language == "fr"
        rows = [
            matrix_html(model.T, t(s, "geometric.tool"), testid="geometric-T", comma=comma),
            matrix_html(T_0n, f"T_{{0,{n}}}", testid="geometric-T0n", comma=comma),
            matrix_html(position, t(s, "geometric.position"), testid="geometric-position",
                        headers=("x", "y", "z"), comma=comma),
            _orientation_html(s, orientation),
        ]
        results.content = "".join(rows)
        while len(transforms) > len(model.transforms):
            transforms.pop().remove()
        while len(transforms) < len(model.transforms):
            with transforms_folder:
                transforms.append(gui.add_html(""))
        for i, (block, T) in enumerate(zip(transforms, model.transforms), start=1):
            block.content = matrix_html(T, f"T_{{{i - 1},{i}}}  ({frame_name(i - 1)} → {frame_name(i)})",
                                        testid=f"geometric-T{i - 1}{i}", comma=comma)  # unchanged: not sent

    @home.on_click
    def _home(_: viser.GuiEvent) -> None:
        session.set_q(session.robot.q_home())

    @representation.on_update
    def _representation(_: viser.GuiEvent) -> None:
        with session.lock:
            show_results(session)

    def on_robot(s: LabSession) -> None:
        build_sliders(s)
        show_results(s)

    numbers = session.when_shown("geometric", show_results)  # T and X cross the wire while the tab is open

    def on_q(s: LabSession) -> None:
        if state["sliders"] is not None:
            state["sliders"].sync()
        numbers(s)

    on_robot(session)
    session.on_robot_change(on_robot)
    session.on_q_change(on_q)


def _orientation_html(session: LabSession, orientation: spatial.Orientation) -> str:
    """X_r in its representation, angles also shown in degrees, with the singular-case note."""
    name = orientation.representation
    title = f"X_r — {t(session, f'rep.{name}')}"
    value, comma = np.asarray(orientation.value, dtype=float), session.language == "fr"
    if name == "matrix":
        block = matrix_html(value.reshape(3, 3), title, testid="geometric-orientation", comma=comma)
    else:
        block = matrix_html(value.reshape(-1), title, testid="geometric-orientation", comma=comma)
        if name in ("bryant", "euler_zxz", "rpy"):
            block += matrix_html(np.degrees(value.reshape(-1)), "(°)", digits=2, comma=comma)
        elif name == "axis_angle":
            block += matrix_html(np.array([math.degrees(value[3])]), "θ (°)", digits=2, comma=comma)
    if orientation.singular:
        block += note_html(f"{t(session, 'geometric.singular')}: {reason_text(session, orientation.note)}",
                           level="warning", testid="geometric-singular")
    return block
