"""The Robot panel's wiring: its widgets to ``robot_from_dict``, the presets, URDF and storage."""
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
from web.display import from_display, reason_text
from web.i18n import t
from web.inputs import dhm_rows
from web.panels.robot.cells import SIGMA_OPTIONS, cell_label, cell_values, file_stem, is_angle, typed_robot
from web.session import RobotChangeError
from web.widgets import MatrixDisplay, StatusLine, set_value

if TYPE_CHECKING:
    from server.models.robot import Robot
    from web.session import LabSession

_ORDER_PRESET, _ORDER_INFO, _ORDER_STATUS, _ORDER_TABLE, _ORDER_GRID, _ORDER_EDIT, _ORDER_TOOL, _ORDER_URDF = range(1, 9)


class RobotPanel:
    """The Robot panel of one session: presets, the DHM grid and typed table, the tool, URDF and save."""

    def __init__(self, session: LabSession, tab: viser.GuiTabHandle) -> None:
        self.session, self.tab, self.gui = session, tab, session.client.gui
        self.by_name = {f"{p['name']} ({p['joints']})": p["id"] for p in robot_presets.list_presets()}
        self.custom = t(session, "robot.custom")
        self.grid: viser.GuiFolderHandle | None = None
        self.cells: list[dict[str, viser.GuiInputHandle[Any]]] = []
        self.structure: str | None = None
        self.syncing = False          # True while the panel writes the robot into its widgets: not a user's edit
        with tab:
            self._add_widgets()
        self._wire()
        self.show_robot(session)
        session.on_robot_change(self.show_robot)

    def _add_widgets(self) -> None:
        session, gui = self.session, self.gui
        self.preset = gui.add_dropdown(t(session, "robot.preset"), (self.custom, *self.by_name),
                                       initial_value=self.dropdown_value(session.robot), order=_ORDER_PRESET)
        self.info = gui.add_html("", order=_ORDER_INFO)
        self.status = StatusLine(gui, "robot-status", order=_ORDER_STATUS)
        self.table = MatrixDisplay(gui, order=_ORDER_TABLE)
        self.add_joint = gui.add_button(t(session, "robot.add_joint"), icon=viser.Icon.PLUS, order=_ORDER_EDIT)
        self.remove_joint = gui.add_button(t(session, "robot.remove_joint"), icon=viser.Icon.MINUS,
                                           order=_ORDER_EDIT + 0.1)
        with gui.add_folder(t(session, "robot.typed"), order=_ORDER_EDIT + 0.2, expand_by_default=False):
            gui.add_markdown(t(session, "robot.typed_help"))
            self.typed = gui.add_text(t(session, "robot.typed_table"), "", multiline=True)
            self.typed_name = gui.add_text(t(session, "robot.typed_name"), t(session, "robot.typed_default"))
            self.apply_table = gui.add_button(t(session, "robot.apply_table"))
            self.typed_status = StatusLine(gui, "robot-typed-status")
        self.save = gui.add_button(t(session, "robot.save"), icon=viser.Icon.DEVICE_FLOPPY, order=_ORDER_EDIT + 0.3)
        with gui.add_folder(t(session, "robot.tool"), order=_ORDER_TOOL, expand_by_default=False):
            self.tool_xyz = gui.add_vector3(t(session, "robot.tool_xyz"), (0.0, 0.0, 0.0), step=0.001)
            self.tool_rpy = gui.add_vector3(t(session, "robot.tool_rpy"), (0.0, 0.0, 0.0), step=0.1)
        with gui.add_folder(t(session, "robot.urdf"), order=_ORDER_URDF, expand_by_default=False):
            self.export = gui.add_button(t(session, "robot.export"), icon=viser.Icon.DOWNLOAD)
            self.upload = gui.add_upload_button(t(session, "robot.upload"), icon=viser.Icon.UPLOAD,
                                                mime_type=".urdf,.xml,application/xml,text/xml")

    def _wire(self) -> None:
        self.tool_xyz.on_update(lambda _: self.on_tool())
        self.tool_rpy.on_update(lambda _: self.on_tool())
        self.add_joint.on_click(lambda _: self.edit_joints(add=True))
        self.remove_joint.on_click(lambda _: self.edit_joints(add=False))
        self.apply_table.on_click(lambda _: self.on_table())
        self.save.on_click(lambda _: self.on_save())
        self.preset.on_update(lambda _: self.on_preset())
        self.export.on_click(lambda _: self.on_export())
        self.upload.on_upload(lambda _: self.on_upload())

    def dropdown_value(self, robot: Robot) -> str:
        return next((name for name, pid in self.by_name.items() if pid == robot.id), self.custom)

    def show_status(self, text: str = "", level: str = "info") -> None:
        self.status.show(text, level) if text else self.status.clear()

    def refuse(self, error: ModelInputError, line: StatusLine | None = None) -> None:
        where = f"{error.field}: " if error.field else ""
        text = f"{t(self.session, 'robot.error')} — {where}{reason_text(self.session, error.reason)}"
        (line or self.status).show(text, "error")

    def change(self, robot: Robot, q: np.ndarray | None = None, line: StatusLine | None = None) -> bool:
        """``session.set_robot``; when the new robot cannot be shown, the session stays on the previous robot
        (``set_robot`` is atomic) and the reason is shown. True when the robot changed."""
        try:
            self.session.set_robot(robot, q=q)
        except RobotChangeError as error:
            (line or self.status).show(f"{t(self.session, 'robot.not_shown', name=robot.name)} — {error.cause}",
                                       "error")
            return False
        return True

    def apply(self, edit: Callable[[dict[str, Any]], None]) -> bool:
        """Apply ``edit`` to the robot's JSON description; True when the model accepted it."""
        session = self.session
        with session.lock:
            description = session.robot.to_dict()
            edit(description)
            try:
                robot = robot_from_dict(description)
            except ModelInputError as error:
                self.refuse(error)
                return False
            self.show_status()
            keep_q = session.q if robot.dof == session.robot.dof else None
            return self.change(robot, keep_q)

    def edit_joints(self, add: bool) -> None:
        """Append a revolute joint with a zero DHM row, or remove the last joint."""
        def edit(d: dict[str, Any]) -> None:
            if add:
                d["joints"].append({"sigma": 0, "a": 0.0, "alpha": 0.0, "r": 0.0, "theta": 0.0})
            else:
                d["joints"].pop()

        self.apply(edit)

    # --- the grid ---------------------------------------------------------------------------

    def build_grid(self, s: LabSession) -> None:
        """One folder per joint: σ_i and the DHM cells, then its limits."""
        gui = self.gui
        if self.grid is not None:
            self.grid.remove()
        with self.tab:
            grid = gui.add_folder(t(s, "robot.edit"), order=_ORDER_GRID)
        cells: list[dict[str, viser.GuiInputHandle[Any]]] = []
        with grid:
            gui.add_markdown(t(s, "robot.units"))
            for i, joint in enumerate(s.robot.joints, start=1):
                kind = "P" if joint.is_prismatic else "R"
                with gui.add_folder(f"{t(s, 'robot.joint', i=i)} — {kind}", expand_by_default=s.robot.dof <= 3):
                    row: dict[str, viser.GuiInputHandle[Any]] = {
                        "sigma": gui.add_dropdown(cell_label("sigma", i, joint.is_prismatic), SIGMA_OPTIONS,
                                                  initial_value=SIGMA_OPTIONS[joint.sigma]),
                    }
                    for field in ("a", "alpha", "r", "theta", "q_min", "q_max"):
                        row[field] = gui.add_number(
                            cell_label(field, i, joint.is_prismatic), 0.0,
                            step=0.01 if is_angle(field, joint.is_prismatic) else 0.0001,
                        )
                for field, handle in row.items():
                    handle.on_update(self._cell_callback(i - 1, field))
                cells.append(row)
        self.grid, self.cells, self.structure = grid, cells, s.robot.structure
        self.sync_grid(s)

    def _cell_callback(self, index: int, field: str) -> Callable[[viser.GuiEvent], None]:
        return lambda _: self.on_cell(index, field)

    def sync_grid(self, s: LabSession) -> None:
        """Show the robot's cells and tool in the widgets (their callbacks see ``syncing``)."""
        self.syncing = True
        try:
            for index, row in enumerate(self.cells):
                for field, value in cell_values(s.robot, index).items():
                    set_value(row[field], value)
            tool = s.robot.to_dict()["tool"]
            set_value(self.tool_xyz, tuple(float(v) for v in tool["xyz"]))
            set_value(self.tool_rpy, tuple(math.degrees(v) for v in tool["rpy"]))
        finally:
            self.syncing = False

    def on_cell(self, index: int, field: str) -> None:
        """A user's edit of one cell: applied if the model accepts it, else the cell shows the robot's value."""
        if self.syncing:
            return
        session = self.session
        with session.lock:
            if index >= len(self.cells) or index >= session.robot.dof:
                return
            handle = self.cells[index][field]
            joint = session.robot.joints[index]

            def edit(d: dict[str, Any]) -> None:
                row = d["joints"][index]
                if field == "sigma":
                    row["sigma"] = SIGMA_OPTIONS.index(handle.value)
                    if row["sigma"] != joint.sigma:  # the limits' unit changes: use the defaults
                        row.pop("q_min", None)
                        row.pop("q_max", None)
                else:
                    row[field] = from_display(float(handle.value), is_angle(field, joint.is_prismatic))

            if not self.apply(edit):
                self.syncing = True
                try:
                    set_value(handle, cell_values(session.robot, index)[field])
                finally:
                    self.syncing = False

    def on_tool(self) -> None:
        if self.syncing:
            return
        xyz, rpy = self.tool_xyz.value, self.tool_rpy.value

        def edit(d: dict[str, Any]) -> None:
            d["tool"] = {"xyz": [float(v) for v in xyz], "rpy": [math.radians(v) for v in rpy]}

        if not self.apply(edit):
            self.sync_grid(self.session)

    def on_table(self) -> None:
        """The typed table is a new robot: its own name, no tool offset, default limits, q at its home."""
        line = self.typed_status
        try:
            rows = dhm_rows(self.typed.value, t(self.session, "robot.typed_table"))
            name = self.typed_name.value.strip() or t(self.session, "robot.typed_default")
            robot = typed_robot(rows, name)
        except ModelInputError as error:
            self.refuse(error, line)
            return
        with self.session.lock:
            self.show_status()
            if self.change(robot, line=line):
                line.show(t(self.session, "robot.typed_applied", name=name, n=robot.dof))

    def on_save(self) -> None:
        session = self.session
        with session.lock:
            saved = storage.save_robot(session.robot)
            if self.change(saved, q=session.q):
                self.show_status(t(session, "robot.saved", id=saved.id))

    # --- presets and URDF -------------------------------------------------------------------

    def on_preset(self) -> None:
        session, name = self.session, self.preset.value
        if self.syncing or name not in self.by_name:
            return
        with session.lock:
            if self.by_name[name] != session.robot.id:
                self.show_status()
                self.change(robot_presets.load_preset(self.by_name[name]))

    def on_export(self) -> None:
        with self.session.lock:
            robot = self.session.robot
        try:
            text = robot_to_urdf(robot)
        except ModelInputError as error:
            self.refuse(error)
            return
        self.session.client.send_file_download(f"{file_stem(robot.name)}.urdf", text.encode(),
                                               save_immediately=True)

    def on_upload(self) -> None:
        uploaded = self.upload.value
        try:  # robot_from_urdf refuses a document over MAX_URDF_BYTES
            robot = robot_from_urdf(uploaded.content.decode("utf-8", errors="replace"))
        except ModelInputError as error:
            self.refuse(error)
            return
        with self.session.lock:
            if self.change(robot):
                self.show_status(f"{uploaded.name}: {t(self.session, 'robot.ok')}")

    # --- reacting to the session -------------------------------------------------------------

    def show_robot(self, s: LabSession) -> None:
        """The robot's name, structure and DHM table; the grid rebuilt for a new structure, else updated."""
        robot = s.robot
        kind = t(s, f"robot.source.{robot.source}")
        source = kind if robot.id is None else f"{kind} “{robot.id}”"
        self.info.content = (
            f"<div data-testid='robot-info' style='font-size:0.9em'><b>{html.escape(robot.name)}</b> — "
            f"{t(s, 'robot.joints', n=robot.dof)}, {robot.structure} — {html.escape(source)}"
            f"{'<br>' + html.escape(robot.description) if robot.description else ''}</div>"
        )
        rows = np.array([[j.sigma, j.a, math.degrees(j.alpha), j.r, math.degrees(j.theta)] for j in robot.joints])
        self.table.show(MatrixDisplay.matrix(rows, t(s, "robot.dhm"), digits=(0, 4, 2, 4, 2), testid="robot-dhm",
                                             headers=("σ_i", "a_{i-1} m", "α_{i-1} °", "r_i m", "θ_i °"),
                                             comma=s.language == "fr"))
        self.syncing = True
        try:
            set_value(self.preset, self.dropdown_value(robot))
            set_value(self.typed, "\n".join(" ".join(f"{v:.6g}" for v in row) for row in rows.tolist()))
        finally:
            self.syncing = False
        if robot.structure != self.structure:
            self.build_grid(s)
        else:
            self.sync_grid(s)


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Robot panel into ``tab``."""
    RobotPanel(session, tab)
