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
from web.display import from_display, matrix_html, note_html, to_display
from web.i18n import t
from web.scene import frame_name

if TYPE_CHECKING:
    from web.session import LabSession

# GUI order inside the tab: sliders first, then the results.
_ORDER_SLIDERS, _ORDER_HOME, _ORDER_REPRESENTATION, _ORDER_RESULTS, _ORDER_TRANSFORMS = 1, 2, 3, 4, 5
_SLIDER_STEPS = 720  # slider resolution over the prismatic range


def slider_label(i: int, prismatic: bool) -> str:
    """Label of the slider of joint i (1-based): "q1 (°)" or "q3 (m)"."""
    return f"q{i} ({'m' if prismatic else '°'})"


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Geometric panel into ``tab``."""
    gui = session.client.gui
    state: dict = {"sliders": [], "folder": None, "syncing": False}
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
        with transforms_folder:
            transforms = gui.add_html("")

    def build_sliders(s: LabSession) -> None:
        if state["folder"] is not None:
            state["folder"].remove()
        with tab:
            folder = gui.add_folder(t(s, "geometric.joints"), order=_ORDER_SLIDERS)
        sliders = []
        with folder:
            for i, (joint, lower, upper, value) in enumerate(
                zip(s.robot.joints, s.robot.q_lower, s.robot.q_upper, s.q), start=1
            ):
                prismatic = joint.is_prismatic
                low, high = to_display(lower, not prismatic), to_display(upper, not prismatic)
                step = (high - low) / _SLIDER_STEPS if prismatic else 0.5
                digits = 3 if prismatic else 0
                slider = gui.add_slider(
                    slider_label(i, prismatic), min=low, max=high, step=step,
                    initial_value=float(np.clip(to_display(value, not prismatic), low, high)),
                    marks=((low, f"{low:.{digits}f}"), (high, f"{high:.{digits}f}")),
                )
                slider.on_update(lambda _, index=i - 1, p=prismatic: on_slider(index, p))
                sliders.append(slider)
        state["folder"], state["sliders"] = folder, sliders

    def on_slider(index: int, prismatic: bool) -> None:
        if state["syncing"]:  # our own echo of a q set elsewhere
            return
        with session.lock:
            sliders = state["sliders"]
            if index >= len(sliders) or len(sliders) != session.robot.dof:
                return
            if abs(sliders[index].value - to_display(session.q[index], not prismatic)) <= 1e-6:
                return
            q = session.q.copy()
            q[index] = from_display(sliders[index].value, not prismatic)
            session.set_q(q)

    def sync_sliders(s: LabSession) -> None:
        state["syncing"] = True
        try:
            for slider, joint, value in zip(state["sliders"], s.robot.joints, s.q):
                shown = to_display(value, not joint.is_prismatic)
                if abs(slider.value - shown) > 1e-6:
                    slider.value = shown
        finally:
            state["syncing"] = False

    def show_results(s: LabSession) -> None:
        model = geometric.forward(s.robot, s.q)
        T_0n = model.T_0n
        position, orientation = geometric.operational_coordinates(model.T, representations[representation.value])
        n = s.robot.dof
        rows = [
            matrix_html(model.T, t(s, "geometric.tool"), testid="geometric-T"),
            matrix_html(T_0n, f"T_{{0,{n}}}", testid="geometric-T0n"),
            matrix_html(position, t(s, "geometric.position"), testid="geometric-position",
                        headers=("x", "y", "z")),
            _orientation_html(s, orientation),
        ]
        results.content = "".join(rows)
        transforms.content = "".join(
            matrix_html(T, f"T_{{{i - 1},{i}}}  ({frame_name(i - 1)} → {frame_name(i)})", testid=f"geometric-T{i - 1}{i}")
            for i, T in enumerate(model.transforms, start=1)
        )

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

    def on_q(s: LabSession) -> None:
        sync_sliders(s)
        show_results(s)

    on_robot(session)
    session.on_robot_change(on_robot)
    session.on_q_change(on_q)


def _orientation_html(session: LabSession, orientation: spatial.Orientation) -> str:
    """X_r in its representation, angles also shown in degrees, with the singular-case note."""
    name = orientation.representation
    title = f"X_r — {t(session, f'rep.{name}')}"
    value = np.asarray(orientation.value, dtype=float)
    if name == "matrix":
        block = matrix_html(value.reshape(3, 3), title, testid="geometric-orientation")
    else:
        block = matrix_html(value.reshape(-1), title, testid="geometric-orientation")
        if name in ("bryant", "euler_zxz", "rpy"):
            block += matrix_html(np.degrees(value.reshape(-1)), "(°)", digits=2)
        elif name == "axis_angle":
            block += matrix_html([math.degrees(value[3])], "θ (°)", digits=2)
    if orientation.singular:
        block += note_html(f"{t(session, 'geometric.singular')}: {orientation.note}", level="warning",
                           testid="geometric-singular")
    return block
