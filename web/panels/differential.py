"""Panel Differential (chapters 5–7): J as numbers, velocity and force ellipsoids, w, κ, σ_i, rank, singularity,
statics.

Everything comes from ``server.models.arm.differential`` at the session's q: ``jacobian_report`` (the function
behind POST /v1/jacobian) gives the Jacobian asked for — the geometric J (task rows, axes of R_0 or of another
frame R_k) or the analytic J_a (a representation of ``spatial.REPRESENTATIONS``) — shown cell by cell for a
hand calculation, its SVD figures (κ = ∞ when J is singular, as in the course), and the ellipsoids drawn at
the tool point O_{n+1}; ``statics`` gives τ = Jᵀ·F for the wrench typed in (force in N, moment in N·m, world
axes). Updated live when q changes. The ellipsoids are hidden until the panel is used (they would hide the
wrist frames in every other tab: viser has no tab-change event).
"""
from __future__ import annotations

import html
import math
from typing import TYPE_CHECKING

import numpy as np
import viser

from server.models.arm import differential
from server.models.core import spatial
from server.models.core.errors import ModelInputError
from web.display import matrix_html, note_html, number, reason_text
from web.i18n import t
from web.inputs import vector
from web.scene import characteristic_length, pose
from web.widgets import MatrixDisplay, set_value

if TYPE_CHECKING:
    from web.session import LabSession

KEY = "differential"
VELOCITY_COLOR = (60, 160, 240)
FORCE_COLOR = (240, 90, 60)
#: The velocity ellipsoid is drawn as the displacement in DRAWN_TIME seconds at ‖q̇‖ = 1 (m per m/s).
DRAWN_TIME = 0.25
#: Drawn size of the largest force-ellipsoid radius, as a fraction of the robot's size.
FORCE_DRAWN_FRACTION = 0.3
#: Smallest drawn semi-axis (m), so a flat ellipsoid stays visible.
MIN_DRAWN = 1e-3
#: The rows of [v; ω] by name (when the model's report does not name them).
TWIST_NAMES = ("v_x", "v_y", "v_z", "ω_x", "ω_y", "ω_z")
#: A scroll container for a matrix wider than the panel (the 6×7 J of the Panda).
_SCROLL = "<div style='overflow-x:auto;max-width:100%'>{}</div>"
_MONO = "font-family: ui-monospace, 'DejaVu Sans Mono', monospace; font-size: 0.82em; margin: 2px 0 6px 0;"


def _rotation_of_axes(axes: np.ndarray) -> np.ndarray:
    """The rotation whose columns are the ellipsoid's axes (rows of ``axes``), made right-handed."""
    R = axes.T.copy()
    if np.linalg.det(R) < 0:
        R[:, 2] = -R[:, 2]
    return R


def frame_choices(dof: int) -> dict[str, int | str | None]:
    """Label → ``frame`` argument of ``jacobian_report``: R_0 (world axes), R_1 … R_n, R_{n+1} (tool)."""
    return {"R_0": None, **{f"R_{k}": k for k in range(1, dof + 1)}, f"R_{dof + 1}": "tool"}


def condition_number(info: differential.JacobianAnalysis) -> float:
    """κ as the course states it: ∞ at a singularity (the model may answer a huge number there)."""
    return math.inf if info.singular else float(info.condition_number)


def indices_html(s: LabSession, info: differential.JacobianAnalysis) -> str:
    """w, κ and the rank; κ printed "∞" when it is infinite."""
    block = matrix_html(np.array([info.manipulability, condition_number(info), info.rank]),
                        t(s, "differential.indices"), digits=[6, 3, 0], testid="differential-indices",
                        headers=("w", "κ", t(s, "differential.rank")), comma=s.language == "fr")
    return block.replace(">inf<", ">∞<")


def labelled_matrix_html(M: np.ndarray, title: str, row_names: tuple[str, ...], headers: list[str],
                         testid: str, digits: int = 4, comma: bool = False) -> str:
    """A titled grid of M whose rows are named (a ``<th>`` before each row: the tests read the ``<td>``)."""
    cell = "padding:0 0.45em;text-align:right;white-space:nowrap"
    head = "<tr><th></th>" + "".join(f"<th style='{cell}'>{html.escape(h)}</th>" for h in headers) + "</tr>"
    body = "".join(f"<tr><th style='{cell};text-align:left'>{html.escape(name)}</th>"
                   + "".join(f"<td style='{cell}'>{number(x, digits, comma)}</td>" for x in row) + "</tr>"
                   for name, row in zip(row_names, np.atleast_2d(M)))
    return (f"<div data-testid='{testid}' style=\"{_MONO}\"><div style='font-weight:600'>{html.escape(title)}</div>"
            f"<table style='border-left:1px solid #888;border-right:1px solid #888;border-collapse:collapse'>"
            f"{head}{body}</table></div>")


class DifferentialPanel:
    """The Differential panel of one session, wired to ``differential.jacobian_report`` and ``statics``."""

    def __init__(self, session: LabSession, tab: viser.GuiTabHandle) -> None:
        self.session, self.scene = session, session.client.scene
        self.layer = session.layer(KEY)
        self.layer.visible = False
        self.handles: dict[str, viser.IcosphereHandle] = {}
        self.syncing = False          # True while the panel sets its own dropdowns (a new robot): not a user's choice
        gui = session.client.gui
        self.kinds = {t(session, f"differential.kind.{k}"): k for k in differential.JACOBIAN_KINDS}
        self.frames = frame_choices(session.robot.dof)
        self.tasks = {t(session, f"task.{k}"): k for k in differential.TASKS}
        self.representations = {t(session, f"rep.{r}"): r for r in spatial.REPRESENTATIONS}
        with tab:
            self.show = gui.add_checkbox(t(session, "differential.show"), initial_value=False)
            self.show_force = gui.add_checkbox(t(session, "differential.force_ellipsoid"), initial_value=False)
            self.task = gui.add_dropdown(t(session, "differential.task"), tuple(self.tasks),
                                         initial_value=t(session, f"task.{differential.default_task(session.robot)}"))
            self.kind = gui.add_dropdown(t(session, "differential.kind"), tuple(self.kinds),
                                         initial_value=next(iter(self.kinds)))
            self.frame = gui.add_dropdown(t(session, "differential.frame"), tuple(self.frames), initial_value="R_0")
            self.representation = gui.add_dropdown(t(session, "differential.representation"),
                                                   tuple(self.representations), initial_value=t(session, "rep.rpy"),
                                                   visible=False)
            self.figures = MatrixDisplay(gui)
            self.jacobian = MatrixDisplay(gui)
            self.force = gui.add_vector3(t(session, "differential.force"), initial_value=(0.0, 0.0, 0.0), step=0.1)
            self.moment = gui.add_vector3(t(session, "differential.moment"), initial_value=(0.0, 0.0, 0.0),
                                          step=0.1)
            self.torques = MatrixDisplay(gui)
        for widget in (self.task, self.kind, self.frame, self.representation, self.show_force):
            widget.on_update(lambda _: self.used())
        self.force.on_update(lambda _: self.show_torques(session))
        self.moment.on_update(lambda _: self.show_torques(session))
        self.show.on_update(lambda _: setattr(self.layer, "visible", self.show.value))
        self.update(session)
        numbers = session.when_shown(KEY, self.update)  # J, σ_i, w, τ: while the tab is open
        # the ellipsoids, once shown, follow q from every tab (drawn with the same report as the numbers)
        session.on_q_change(lambda s: self.update(s) if self.show.value else numbers(s))
        session.on_robot_change(self.on_robot)

    def used(self) -> None:
        """A choice made in this tab: the ellipsoids are shown (the user is looking at this tab), then redrawn."""
        with self.session.lock:
            if self.syncing:
                return
            if not self.show.value:
                set_value(self.show, True)
            self.update(self.session)

    def draw(self, name: str, ell: differential.Ellipsoid, scale: float, color: tuple[int, int, int],
             visible: bool) -> None:
        wxyz, center = pose(spatial.homogeneous(_rotation_of_axes(ell.axes), vector(ell.center)))
        a, b, c = (float(max(r * scale, MIN_DRAWN)) for r in ell.radii)
        radii = (a, b, c)
        handle = self.handles.get(name)
        if handle is None:
            handle = self.scene.add_icosphere(f"/{KEY}/{name}", radius=1.0, color=color, subdivisions=3,
                                              opacity=0.45, scale=radii, wxyz=wxyz, position=center)
            self.handles[name] = handle
        else:
            handle.scale, handle.wxyz, handle.position = radii, wxyz, center
        handle.visible = visible

    def report(self, s: LabSession) -> differential.JacobianReport:
        kind = self.kinds.get(self.kind.value, "geometric")
        return differential.jacobian_report(s.robot, s.q, kind=kind, frame=self.frames.get(self.frame.value),
                                            representation=self.representations.get(self.representation.value, "rpy"),
                                            task=self.tasks.get(self.task.value))

    def update(self, s: LabSession) -> None:
        analytic = self.kinds.get(self.kind.value) == "analytic"
        self.frame.visible, self.representation.visible, self.task.disabled = not analytic, analytic, analytic
        try:
            report = self.report(s)
        except ModelInputError as exc:
            self.figures.show(note_html(reason_text(s, exc.reason), level="error", testid="differential-error"))
            return
        info, vel, frc = report.analysis, report.velocity, report.force
        self.draw("velocity", vel, DRAWN_TIME, VELOCITY_COLOR, True)
        finite = frc.radii[frc.radii < differential.FORCE_RADIUS_CAP]
        scale = FORCE_DRAWN_FRACTION * characteristic_length(s.robot) / max(float(finite.max(initial=1.0)), 1e-9)
        self.draw("force", frc, scale, FORCE_COLOR, self.show_force.value)
        blocks = [indices_html(s, info),
                  matrix_html(info.singular_values, t(s, "differential.sigma"), digits=6, testid="differential-sigma",
                              comma=s.language == "fr"),
                  matrix_html(vel.radii, t(s, "differential.radii"), digits=6, testid="differential-radii",
                              comma=s.language == "fr")]
        if info.det is not None:
            blocks.append(matrix_html(np.array([info.det]), "det J", digits=6, testid="differential-det",
                                      comma=s.language == "fr"))
        if report.singular:
            blocks.append(note_html(t(s, "differential.singular", rank=info.rank, m=len(report.J)), level="warning",
                                    testid="differential-singular"))
        if report.note:
            blocks.append(note_html(reason_text(s, report.note), level="warning", testid="differential-note"))
        self.figures.show(*(_SCROLL.format(b) for b in blocks))
        self.show_jacobian(s, report, analytic)
        self.show_torques(s)

    def show_jacobian(self, s: LabSession, report: differential.JacobianReport, analytic: bool) -> None:
        """J cell by cell: one column per joint, each row named (v_x … ω_z, or the representation's rates)."""
        names = tuple(getattr(report, "row_names", ()) or ())
        if len(names) != len(report.J):
            names = (TWIST_NAMES[:3] + tuple(f"ẋ_o{i}" for i in range(1, len(report.J) - 2)) if analytic
                     else tuple(TWIST_NAMES[r] for r in report.rows))
        title = (t(s, "differential.J_a", representation=self.representation.value) if analytic
                 else t(s, "differential.J", frame=self.frame.value))
        headers = [f"q{j}" for j in range(1, s.robot.dof + 1)]
        self.jacobian.show(_SCROLL.format(labelled_matrix_html(report.J, title, names, headers, "differential-J",
                                                                 comma=s.language == "fr")))

    def show_torques(self, s: LabSession) -> None:
        try:
            tau = differential.statics(s.robot, s.q, [*self.force.value, *self.moment.value])
        except ModelInputError as exc:
            self.torques.show(note_html(reason_text(s, exc.reason), level="error"))
            return
        self.torques.show(matrix_html(tau, t(s, "differential.tau"), digits=4, testid="differential-tau",
                                      comma=s.language == "fr"))

    def on_robot(self, s: LabSession) -> None:
        self.frames = frame_choices(s.robot.dof)
        self.syncing = True
        try:
            self.frame.options = tuple(self.frames)
            set_value(self.frame, "R_0")
            set_value(self.task, t(s, f"task.{differential.default_task(s.robot)}"))
        finally:
            self.syncing = False
        self.update(s)


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Differential panel into ``tab``."""
    DifferentialPanel(session, tab)
