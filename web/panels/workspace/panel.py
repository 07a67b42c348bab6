"""The Workspace panel's wiring: a toggle, the point, samples and seed to ``workspace.workspace``, run off the
GUI thread (about a second for a 6R arm); the drawing is hidden until the toggle is ticked."""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import viser

from server.models.arm import workspace as model
from server.models.core.errors import ModelInputError
from web.display import decimal, reason_text
from web.i18n import t
from web.panels.workspace.view import (
    datasheet,
    draw_section_outline,
    reach_html,
    section_chart,
    section_export,
    w_colors,
    w_legend,
)
from web.scene import characteristic_length
from web.widgets import DOWNLOAD_ORDER_STEP, StatusLine, add_downloads, set_value

if TYPE_CHECKING:
    from server.models.robot import Robot
    from web.session import LabSession

KEY = "workspace"
#: The cloud's points, as a fraction of the robot's characteristic length.
POINT_SIZE = 0.009


def points(session: LabSession) -> dict[str, str | int]:
    """The choice of points for the session's robot, label → ``workspace`` point: the tool, the wrist centre
    when the arm has a spherical wrist, and each origin O_k of R_1 … R_n."""
    robot = session.robot
    choices: dict[str, str | int] = {t(session, "workspace.point.tool"): "tool"}
    if model.has_spherical_wrist(robot):
        choices[t(session, "workspace.point.wrist")] = "wrist"
    for k in range(1, robot.dof + 1):
        choices[t(session, "workspace.point.frame", k=k)] = k
    return choices


@dataclass
class _Shown:
    """The computation asked last (a newer one makes an older answer stale) and what it drew."""

    generation: int = 0
    result: model.Workspace | None = None
    robot: Robot | None = None
    chart: viser.GuiUplotHandle | None = None
    downloads: viser.GuiButtonGroupHandle | None = None
    seconds: float = 0.0
    choices: dict[str, str | int] = field(default_factory=dict)


class WorkspacePanel:
    """The Workspace panel of one session."""

    def __init__(self, session: LabSession, tab: viser.GuiTabHandle) -> None:
        self.session, self.gui, self.tab = session, session.client.gui, tab
        self.layer = session.layer(KEY)
        self.layer.visible = False
        self.built = session.gui_generation     # a thread's answer after a rebuild (language) has no widgets left
        self.state = _Shown(choices=points(session))
        self.cloud_frame = session.client.scene.add_frame(f"/{KEY}/cloud", show_axes=False)
        self.section_frame = session.client.scene.add_frame(f"/{KEY}/section", show_axes=False)
        gui = self.gui
        with tab:
            self.show = gui.add_checkbox(t(session, "workspace.show"), initial_value=False)
            self.point = gui.add_dropdown(t(session, "workspace.point"), tuple(self.state.choices),
                                          initial_value=next(iter(self.state.choices)))
            self.samples = gui.add_number(t(session, "workspace.samples"), model.DEFAULT_SAMPLES, step=1)
            self.seed = gui.add_number(t(session, "workspace.seed"), 0, step=1)
            self.input_error = StatusLine(gui, "workspace-input")
            self.cloud = gui.add_checkbox(t(session, "workspace.cloud"), initial_value=True)
            self.outline = gui.add_checkbox(t(session, "workspace.outline"), initial_value=True)
            self.status = StatusLine(gui, "workspace-status")
            self.legend = gui.add_html("")
            self.reach = gui.add_html("")
            self.chart_order = self.reach.order + 0.5
        self.show.on_update(lambda _: self.on_show())
        for handle in (self.point, self.samples, self.seed):
            handle.on_update(lambda _: self.recompute() if self.show.value else None)
        self.cloud.on_update(lambda _: self.set_visible())
        self.outline.on_update(lambda _: self.set_visible())
        session.on_robot_change(self.on_robot)

    def on_show(self) -> None:
        with self.session.lock:
            self.layer.visible = self.show.value
            if self.show.value and (self.state.result is None or self.state.robot is not self.session.robot):
                self.recompute()

    def set_visible(self) -> None:
        self.cloud_frame.visible = self.cloud.value
        self.section_frame.visible = self.outline.value

    def request(self) -> tuple[str | int, int, int]:
        """(point, samples, seed) as typed: integers where they are whole numbers (the model refuses the rest)."""
        def whole(x: float) -> int:
            return int(x) if float(x).is_integer() else x  # type: ignore[return-value]  # the model names it
        return self.state.choices.get(self.point.value, "tool"), whole(self.samples.value), whole(self.seed.value)

    def recompute(self) -> None:
        """Start the computation on a thread; "computing…" until it answers."""
        session = self.session
        with session.lock:
            self.state.generation += 1
            generation, robot = self.state.generation, session.robot
            point, samples, seed = self.request()
            self.status.show(t(session, "workspace.computing"))
        threading.Thread(target=self.work, args=(generation, robot, point, samples, seed), daemon=True,
                         name="workspace").start()

    def work(self, generation: int, robot: Robot, point: str | int, samples: int, seed: int) -> None:
        start = time.monotonic()
        try:
            result = model.workspace(robot, point, samples, seed, section=True)
        except ModelInputError as exc:
            with self.session.lock:
                if generation == self.state.generation and self.session.gui_generation == self.built:
                    self.status.clear()
                    self.input_error.show(reason_text(self.session, exc.reason), "error")
            return
        with self.session.lock:
            if (generation != self.state.generation or robot is not self.session.robot
                    or self.session.gui_generation != self.built):
                return                      # a newer computation (or another robot) meanwhile
            self.input_error.clear()
            self.state.result, self.state.robot = result, robot
            self.state.seconds = time.monotonic() - start
            self.draw(result)

    def draw(self, result: model.Workspace) -> None:
        """The cloud coloured by w, the outline of the section, the chart and the envelope figures."""
        session, scene = self.session, self.session.client.scene
        scene.add_point_cloud(
            f"/{KEY}/cloud/points", result.points, w_colors(result.manipulability),
            point_size=POINT_SIZE * characteristic_length(session.robot), point_shape="circle")
        draw_section_outline(session, result, self.section_frame)
        sheet = datasheet(session.robot.id, result.point)
        self.legend.content = w_legend(session, result.manipulability)
        self.reach.content = reach_html(session, result.reach, sheet)
        self.remove_chart()
        with self.tab:  # drawn from the computing thread, whose GUI container is the root otherwise
            self.state.chart = section_chart(session, self.gui, result, sheet, self.chart_order)
            self.state.downloads = add_downloads(self.gui, t(session, "workspace.section"),
                                                 lambda: section_export(session, result),
                                                 order=self.chart_order + DOWNLOAD_ORDER_STEP)
        self.status.show(t(session, "workspace.done", n=result.samples, seconds=decimal(f"{self.state.seconds:.1f}", session.language == "fr")))

    def remove_chart(self) -> None:
        """Remove the section chart and its download row."""
        for handle in (self.state.chart, self.state.downloads):
            if handle is not None:
                handle.remove()
        self.state.chart = self.state.downloads = None

    def clear(self) -> None:
        """Forget the drawn workspace (another robot)."""
        scene = self.session.client.scene
        for name in (f"/{KEY}/cloud/points", f"/{KEY}/section/outline"):
            scene.add_frame(name, show_axes=False)      # an empty node in place of the old robot's drawing
        self.remove_chart()
        self.state.result = None
        self.legend.content, self.reach.content = "", ""
        self.status.clear()

    def on_robot(self, s: LabSession) -> None:
        self.state.generation += 1              # an answer for the previous robot is stale
        self.state.choices = points(s)
        self.point.options = tuple(self.state.choices)
        if self.point.value not in self.state.choices:
            set_value(self.point, next(iter(self.state.choices)))   # runs recompute when shown
        self.clear()
        if self.show.value:
            self.recompute()


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Workspace panel into ``tab``."""
    WorkspacePanel(session, tab)
