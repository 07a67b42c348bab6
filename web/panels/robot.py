"""Panel Robot: preset choice, the DHM table as an editable grid or as typed text, the tool frame, URDF in
and out, and "save" (an id the REST API accepts like a preset's).

One folder per joint i holds its DHM row (σ_i, a_{i-1}, α_{i-1}, r_i, θ_i) and its limits
[q_min, q_max]; the whole table can also be typed or pasted, one joint per line. Lengths are shown in metres, angles in degrees (converted to radians for the
model). Every edit goes through ``server.models.robot.robot_from_dict``: a refused edit shows the
model's reason, restores the cell, and leaves the robot unchanged.
"""
from __future__ import annotations

import html
import math
from typing import TYPE_CHECKING, Any, Callable

import numpy as np
import viser

from server import storage
from server.models import presets as robot_presets
from server.models.core.errors import ModelInputError
from server.models.robot import robot_from_dict
from server.models.urdf import robot_from_urdf, robot_to_urdf
from web.display import from_display, matrix_html, note_html, to_display
from web.i18n import t
from web.inputs import dhm_rows

if TYPE_CHECKING:
    from server.models.robot import Robot
    from web.session import LabSession

_ORDER_PRESET, _ORDER_INFO, _ORDER_STATUS, _ORDER_TABLE, _ORDER_GRID, _ORDER_EDIT, _ORDER_TOOL, _ORDER_URDF = range(1, 9)
SIGMA_OPTIONS = ("0 (R)", "1 (P)")


def cell_label(field: str, i: int, prismatic: bool) -> str:
    """Label of the grid cell ``field`` of joint i (1-based), in the course's indices and units."""
    limit_unit = "m" if prismatic else "°"
    return {
        "sigma": f"σ{i}",
        "a": f"a{i - 1} (m)",
        "alpha": f"α{i - 1} (°)",
        "r": f"r{i} (m)",
        "theta": f"θ{i} (°)",
        "q_min": f"q{i} min ({limit_unit})",
        "q_max": f"q{i} max ({limit_unit})",
    }[field]


def _is_angle(field: str, prismatic: bool) -> bool:
    return field in ("alpha", "theta") or (field in ("q_min", "q_max") and not prismatic)


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Robot panel into ``tab``."""
    gui = session.client.gui
    presets = robot_presets.list_presets()
    by_name = {f"{p['name']} ({p['joints']})": p["id"] for p in presets}
    custom = t(session, "robot.custom")
    state: dict[str, Any] = {"grid": None, "cells": [], "structure": None, "syncing": False}

    def dropdown_value(robot: Robot) -> str:
        return next((name for name, pid in by_name.items() if pid == robot.id), custom)

    with tab:
        preset = gui.add_dropdown(
            t(session, "robot.preset"), (custom, *by_name), initial_value=dropdown_value(session.robot),
            order=_ORDER_PRESET,
        )
        info = gui.add_html("", order=_ORDER_INFO)
        status = gui.add_html("", order=_ORDER_STATUS)
        table = gui.add_html("", order=_ORDER_TABLE)
        add_joint = gui.add_button(t(session, "robot.add_joint"), icon=viser.Icon.PLUS, order=_ORDER_EDIT)
        remove_joint = gui.add_button(t(session, "robot.remove_joint"), icon=viser.Icon.MINUS, order=_ORDER_EDIT + 0.1)
        with gui.add_folder(t(session, "robot.typed"), order=_ORDER_EDIT + 0.2, expand_by_default=False):
            gui.add_markdown(t(session, "robot.typed_help"))
            typed = gui.add_text(t(session, "robot.typed_table"), "", multiline=True)
            apply_table = gui.add_button(t(session, "robot.apply_table"))
        save = gui.add_button(t(session, "robot.save"), icon=viser.Icon.DEVICE_FLOPPY, order=_ORDER_EDIT + 0.3)
        with gui.add_folder(t(session, "robot.tool"), order=_ORDER_TOOL, expand_by_default=False):
            tool_xyz = gui.add_vector3(t(session, "robot.tool_xyz"), (0.0, 0.0, 0.0), step=0.001)
            tool_rpy = gui.add_vector3(t(session, "robot.tool_rpy"), (0.0, 0.0, 0.0), step=0.1)
        with gui.add_folder(t(session, "robot.urdf"), order=_ORDER_URDF, expand_by_default=False):
            export = gui.add_button(t(session, "robot.export"), icon=viser.Icon.DOWNLOAD)
            upload = gui.add_upload_button(t(session, "robot.upload"), icon=viser.Icon.UPLOAD,
                                           mime_type=".urdf,.xml,application/xml,text/xml")

    def show_status(text: str = "", level: str = "info") -> None:
        status.content = note_html(text, level=level, testid="robot-status") if text else ""

    def refuse(error: ModelInputError) -> None:
        where = f"{error.field}: " if error.field else ""
        show_status(f"{t(session, 'robot.error')} — {where}{error.reason}", "error")

    def apply(edit: Callable[[dict[str, Any]], None]) -> bool:
        """Apply ``edit`` to the robot's JSON description; True when the model accepted it."""
        with session.lock:
            description = session.robot.to_dict()
            edit(description)
            try:
                robot = robot_from_dict(description)
            except ModelInputError as error:
                refuse(error)
                return False
            show_status()
            keep_q = session.q if robot.dof == session.robot.dof else None
            session.set_robot(robot, q=keep_q)
            return True

    # --- the grid ---------------------------------------------------------------------------

    def build_grid(s: LabSession) -> None:
        if state["grid"] is not None:
            state["grid"].remove()
        with tab:
            grid = gui.add_folder(t(s, "robot.edit"), order=_ORDER_GRID)
        cells: list[dict[str, viser.GuiInputHandle]] = []
        with grid:
            gui.add_markdown(t(s, "robot.units"))
            for i, joint in enumerate(s.robot.joints, start=1):
                kind = "P" if joint.is_prismatic else "R"
                with gui.add_folder(f"{t(s, 'robot.joint', i=i)} — {kind}", expand_by_default=s.robot.dof <= 3):
                    row: dict[str, viser.GuiInputHandle] = {
                        "sigma": gui.add_dropdown(cell_label("sigma", i, joint.is_prismatic), SIGMA_OPTIONS,
                                                  initial_value=SIGMA_OPTIONS[joint.sigma]),
                    }
                    for field in ("a", "alpha", "r", "theta", "q_min", "q_max"):
                        row[field] = gui.add_number(
                            cell_label(field, i, joint.is_prismatic), 0.0,
                            step=0.01 if _is_angle(field, joint.is_prismatic) else 0.0001,
                        )
                for field, handle in row.items():
                    handle.on_update(lambda _, index=i - 1, f=field: on_cell(index, f))
                cells.append(row)
        state["grid"], state["cells"], state["structure"] = grid, cells, s.robot.structure
        sync_grid(s)

    def cell_values(robot: Robot, index: int) -> dict[str, Any]:
        joint = robot.joints[index]
        p = joint.is_prismatic
        values: dict[str, Any] = {"sigma": SIGMA_OPTIONS[joint.sigma]}
        for field in ("a", "alpha", "r", "theta"):
            values[field] = to_display(getattr(joint, field), _is_angle(field, p))
        values["q_min"] = to_display(float(robot.q_lower[index]), not p)
        values["q_max"] = to_display(float(robot.q_upper[index]), not p)
        return values

    def sync_grid(s: LabSession) -> None:
        state["syncing"] = True
        try:
            for index, row in enumerate(state["cells"]):
                for field, value in cell_values(s.robot, index).items():
                    row[field].value = value
            tool = s.robot.to_dict()["tool"]
            xyz, rpy = tool["xyz"], tool["rpy"]
            tool_xyz.value = tuple(float(v) for v in xyz)
            tool_rpy.value = tuple(math.degrees(v) for v in rpy)
        finally:
            state["syncing"] = False

    def on_cell(index: int, field: str) -> None:
        if state["syncing"]:
            return
        with session.lock:
            if index >= len(state["cells"]) or index >= session.robot.dof:
                return
            handle = state["cells"][index][field]
            joint = session.robot.joints[index]

            def edit(d: dict[str, Any]) -> None:
                row = d["joints"][index]
                if field == "sigma":
                    row["sigma"] = SIGMA_OPTIONS.index(handle.value)
                    if row["sigma"] != joint.sigma:  # the limits' unit changes: use the defaults
                        row.pop("q_min", None)
                        row.pop("q_max", None)
                else:
                    row[field] = from_display(float(handle.value), _is_angle(field, joint.is_prismatic))

            if not apply(edit):
                state["syncing"] = True
                try:
                    handle.value = cell_values(session.robot, index)[field]
                finally:
                    state["syncing"] = False

    def on_tool(_: viser.GuiEvent) -> None:
        if state["syncing"]:
            return

        def edit(d: dict[str, Any]) -> None:
            d["tool"] = {"xyz": [float(v) for v in tool_xyz.value],
                         "rpy": [math.radians(v) for v in tool_rpy.value]}

        if not apply(edit):
            sync_grid(session)

    tool_xyz.on_update(on_tool)
    tool_rpy.on_update(on_tool)

    @add_joint.on_click
    def _add_joint(_: viser.GuiEvent) -> None:
        apply(lambda d: d["joints"].append({"sigma": 0, "a": 0.0, "alpha": 0.0, "r": 0.0, "theta": 0.0}))

    @remove_joint.on_click
    def _remove_joint(_: viser.GuiEvent) -> None:
        apply(lambda d: d["joints"].pop())

    @apply_table.on_click
    def _apply_table(_: viser.GuiEvent) -> None:
        try:
            rows = dhm_rows(typed.value, t(session, "robot.typed_table"))
        except ModelInputError as error:
            refuse(error)
            return

        def edit(d: dict[str, Any]) -> None:
            joints = []
            for k, (sigma, a, alpha, r, theta) in enumerate(rows.tolist()):
                kept = d["joints"][k] if k < len(d["joints"]) and d["joints"][k]["sigma"] == sigma else {}
                joints.append({**kept, "sigma": int(sigma), "a": a, "alpha": from_display(alpha, True), "r": r,
                               "theta": from_display(theta, True)})
            d["joints"] = joints

        apply(edit)

    @save.on_click
    def _save(_: viser.GuiEvent) -> None:
        with session.lock:
            saved = storage.save_robot(session.robot)
            session.set_robot(saved, q=session.q)
            show_status(t(session, "robot.saved", id=saved.id))

    # --- presets and URDF -------------------------------------------------------------------

    @preset.on_update
    def _preset(_: viser.GuiEvent) -> None:
        if state["syncing"] or preset.value not in by_name:
            return
        with session.lock:
            if by_name[preset.value] != session.robot.id:
                show_status()
                session.set_robot(robot_presets.load_preset(by_name[preset.value]))

    @export.on_click
    def _export(event: viser.GuiEvent) -> None:
        with session.lock:
            robot = session.robot
        try:
            text = robot_to_urdf(robot)
        except ModelInputError as error:
            refuse(error)
            return
        session.client.send_file_download(f"{_file_stem(robot.name)}.urdf", text.encode(), save_immediately=True)

    @upload.on_upload
    def _upload(_: viser.GuiEvent) -> None:
        uploaded = upload.value
        try:  # robot_from_urdf refuses a document over MAX_URDF_BYTES
            robot = robot_from_urdf(uploaded.content.decode("utf-8", errors="replace"))
        except ModelInputError as error:
            refuse(error)
            return
        with session.lock:
            show_status(f"{uploaded.name}: {t(session, 'robot.ok')}")
            session.set_robot(robot)

    # --- reacting to the session -------------------------------------------------------------

    def show_robot(s: LabSession) -> None:
        robot = s.robot
        source = robot.source if robot.id is None else f"{robot.source} “{robot.id}”"
        info.content = (
            f"<div data-testid='robot-info' style='font-size:0.9em'><b>{html.escape(robot.name)}</b> — "
            f"{t(s, 'robot.joints', n=robot.dof)}, {robot.structure} — {html.escape(source)}"
            f"{'<br>' + html.escape(robot.description) if robot.description else ''}</div>"
        )
        rows = np.array([
            [j.sigma, j.a, math.degrees(j.alpha), j.r, math.degrees(j.theta)] for j in robot.joints
        ])
        table.content = matrix_html(
            rows, t(s, "robot.dhm"), digits=(0, 4, 2, 4, 2), testid="robot-dhm",
            headers=("σ_i", "a_{i-1} m", "α_{i-1} °", "r_i m", "θ_i °"),
        )
        state["syncing"] = True
        try:
            preset.value = dropdown_value(robot)
            typed.value = "\n".join(" ".join(f"{v:.6g}" for v in row) for row in rows.tolist())
        finally:
            state["syncing"] = False
        if robot.structure != state["structure"]:
            build_grid(s)
        else:
            sync_grid(s)

    show_robot(session)
    session.on_robot_change(show_robot)


def _file_stem(name: str) -> str:
    """A file name made of the robot's name: letters, digits, '-' and '_'."""
    stem = "".join(c if c.isalnum() or c in "-_" else "_" for c in name).strip("_")
    return stem or "robot"
