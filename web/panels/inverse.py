"""Panel Inverse (chapter 4 and 6 §4c, MGI): type a target frame (or drag it), the robot follows through the IK.

The target is typed as a position (m) and an orientation in a representation of ``spatial.REPRESENTATIONS``
(angles in degrees, the label says so), and "Solve" calls ``server.models.arm.inverse_geometric.solve_ik`` with
the chosen method, warm-started at the current q; the robot moves to the answer and the panel shows the pose
reached and q. A transform gizmo on the tool frame R_{n+1} can be dragged instead; it is hidden until the panel
is used ("show" ticked, Solve pressed), so that it does not hide the wrist frames in the other tabs. Out of
reach, the robot keeps its best pose and the panel says so. With the analytic method every solution within the
joint limits can be stepped through ("solution k of N"), and those outside the limits are counted.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import viser

from server.models.arm import geometric, inverse_geometric
from server.models.core import spatial
from server.models.core.errors import ModelInputError
from web.display import matrix_html, note_html, reason_text, to_display
from web.i18n import t
from web.inputs import numbers, rows, vector
from web.scene import characteristic_length, pose
from web.widgets import Plots, set_value

if TYPE_CHECKING:
    from web.session import LabSession

KEY = "inverse"
#: Restarts of a numeric solve while dragging (each drag step is warm-started at the current q).
DRAG_RESTARTS = 0
#: Restarts of a solve asked with the "Solve" button.
SOLVE_RESTARTS = 20
#: Indices of the values typed in degrees, per representation (the others are unitless: cosines, quaternion).
ANGLE_VALUES = {"bryant": (0, 1, 2), "euler_zxz": (0, 1, 2), "rpy": (0, 1, 2), "axis_angle": (3,)}
#: The representation shown first.
DEFAULT_REPRESENTATION = "rpy"


def orientation_to_display(representation: str, R: np.ndarray) -> list[float]:
    """R in ``representation`` (``spatial.matrix_to``), angles in degrees, matrix row by row."""
    values = np.asarray(spatial.matrix_to(representation, R).value, dtype=float).reshape(-1).copy()
    for i in ANGLE_VALUES.get(representation, ()):
        values[i] = np.degrees(values[i])
    return [float(v) for v in np.round(values, 4)]


def orientation_from_display(representation: str, text: str) -> np.ndarray:
    """The typed values (degrees for angles) → rotation matrix (``spatial.to_matrix``; ModelInputError)."""
    values = numbers(text, spatial.REPRESENTATIONS[representation], "orientation")
    for i in ANGLE_VALUES.get(representation, ()):
        values[i] = np.radians(values[i])
    return spatial.to_matrix(representation, rows(values.reshape(3, 3)) if representation == "matrix" else vector(values))


def solution_counts(result: inverse_geometric.IKResult) -> tuple[int, int | None]:
    """(solutions within the joint limits, solutions outside them or None when the model does not say)."""
    flags = getattr(result, "within_limits", None)
    if flags is None or not len(flags):
        return len(result.solutions), None
    inside = int(sum(bool(f) for f in flags))
    return inside, len(flags) - inside


def _methods(session: LabSession) -> dict[str, str]:
    """Label → ``inverse_geometric.METHODS`` offered for the robot: "analytic" first when it has a closed form,
    else the numeric methods with the model's default (inverse_geometric.DEFAULT_NUMERIC) first."""
    numeric = sorted((m for m in inverse_geometric.METHODS if m != "analytic"), key=lambda m: m != inverse_geometric.DEFAULT_NUMERIC)
    methods = ("analytic", *numeric) if inverse_geometric.has_closed_form(session.robot) else tuple(numeric)
    return {t(session, f"inverse.method.{m}"): m for m in methods}


class InversePanel:
    """The Inverse panel of one session: a gizmo on the tool frame, wired to ``inverse_geometric.solve_ik``."""

    def __init__(self, session: LabSession, tab: viser.GuiTabHandle) -> None:
        self.session, self.scene = session, session.client.scene
        self.layer = session.layer(KEY)
        self.solutions: list[np.ndarray] = []
        self.index = 0
        self.busy = False             # True while the panel itself sets q: its own on_q must not forget the solutions
        self.syncing = False          # True while the panel sets its own dropdown (a new robot): not a user's choice
        self.gizmo: viser.TransformControlsHandle | None = None
        self.result: inverse_geometric.IKResult | None = None
        gui = session.client.gui
        self.methods = _methods(session)
        self.representations = {t(session, f"rep.{r}"): r for r in spatial.REPRESENTATIONS}
        with tab:
            self.show = gui.add_checkbox(t(session, "inverse.show"), initial_value=False)
            self.method = gui.add_dropdown(t(session, "inverse.method"), tuple(self.methods),
                                           initial_value=next(iter(self.methods)))
            self.target = gui.add_vector3(t(session, "inverse.target"), initial_value=(0.0, 0.0, 0.0), step=0.001)
            self.representation = gui.add_dropdown(t(session, "inverse.representation"),
                                                   tuple(self.representations),
                                                   initial_value=t(session, f"rep.{DEFAULT_REPRESENTATION}"))
            self.orientation = gui.add_text(self.orientation_label(DEFAULT_REPRESENTATION), initial_value="")
            self.solve = gui.add_button(t(session, "inverse.solve"))
            self.previous = gui.add_button(t(session, "inverse.previous"))
            self.following = gui.add_button(t(session, "inverse.next"))
            self.status = gui.add_html("")
            self.answer = gui.add_html("")
        self.plots = Plots(gui, tab)  # the convergence ‖e‖(k) of the last Solve by a numeric method
        self.layer.visible = False
        self.representation.on_update(lambda _: self.on_representation())
        self.method.on_update(lambda _: self.used())
        self.solve.on_click(lambda _: self.on_solve())
        self.previous.on_click(lambda _: self.step(-1))
        self.following.on_click(lambda _: self.step(+1))
        self.show.on_update(lambda _: setattr(self.layer, "visible", self.show.value))
        self.place_gizmo(session)
        session.on_q_change(self.on_q)
        session.on_robot_change(self.on_robot)

    @property
    def rep(self) -> str:
        """The chosen representation's name in ``spatial.REPRESENTATIONS`` (the dropdown shows its label)."""
        return self.representations.get(self.representation.value, DEFAULT_REPRESENTATION)

    def orientation_label(self, representation: str, key: str = "inverse.orientation") -> str:
        unit = "inverse.degrees" if representation in ANGLE_VALUES else "inverse.unitless"
        return t(self.session, key, representation=t(self.session, f"rep.{representation}"),
                 unit=t(self.session, unit))

    def used(self) -> None:
        """A choice made in this tab: show the gizmo (the user is looking at this tab)."""
        if not self.syncing and not self.show.value:
            set_value(self.show, True)

    def on_representation(self) -> None:
        with self.session.lock:
            self.orientation.label = self.orientation_label(self.rep)
            self.show_target(tool_T(self.session))

    def show_target(self, T: np.ndarray) -> None:
        """The target fields show the pose T (world → tool): position (m) and orientation (degrees for angles)."""
        x, y, z = (float(v) for v in np.round(T[:3, 3], 4))
        set_value(self.target, (x, y, z))
        values = orientation_to_display(self.rep, T[:3, :3])
        set_value(self.orientation, ", ".join(f"{v:g}" for v in values))

    def place_gizmo(self, s: LabSession) -> None:
        """The gizmo on the tool frame at q (created for a new robot)."""
        wxyz, position = pose(tool_T(s))
        if self.gizmo is None:
            self.gizmo = self.scene.add_transform_controls(f"/{KEY}/target",
                                                           scale=0.25 * characteristic_length(s.robot),
                                                           wxyz=wxyz, position=position)
            self.gizmo.on_update(lambda _: self.on_drag())
        else:
            self.gizmo.wxyz, self.gizmo.position = wxyz, position
        self.show_target(tool_T(s))

    def gizmo_T(self) -> np.ndarray:
        assert self.gizmo is not None
        return spatial.homogeneous(spatial.quaternion_to_matrix(self.gizmo.wxyz), vector(np.asarray(self.gizmo.position)))

    def show_status(self, s: LabSession, result: inverse_geometric.IKResult) -> None:
        lines = []
        if result.converged:
            lines.append(note_html(reason_text(s, result.reason), testid="inverse-status"))
        else:
            lines.append(note_html(t(s, "inverse.unreached", reason=reason_text(s, result.reason)), level="warning",
                                   testid="inverse-status"))
        n, outside = solution_counts(result)
        if n or outside:
            key = "inverse.solution" if outside is None else "inverse.solution_limits"
            lines.append(note_html(t(s, key, k=min(self.index + 1, n), n=n, outside=outside),
                                   testid="inverse-solution"))
        lines.append(matrix_html(np.array([result.iterations, result.error]), t(s, "inverse.figures"),
                                 digits=[0, 10], testid="inverse-figures", headers=(t(s, "inverse.iterations"), "‖e‖"),
                                 comma=s.language == "fr"))
        self.status.content = "".join(lines)
        self.show_answer(s)

    def show_answer(self, s: LabSession) -> None:
        """The pose reached (position in m, orientation as typed) and q (° or m) at the session's q."""
        T = tool_T(s)
        q = [to_display(v, not j.is_prismatic) for v, j in zip(s.q, s.robot.joints)]
        units = [f"q{i} ({'m' if j.is_prismatic else '°'})" for i, j in enumerate(s.robot.joints, start=1)]
        self.answer.content = (
            matrix_html(T[:3, 3], t(s, "inverse.reached_position"), digits=4, testid="inverse-reached-position",
                        headers=("x", "y", "z"), comma=s.language == "fr")
            + matrix_html(np.array(orientation_to_display(self.rep, T[:3, :3])),
                          self.orientation_label(self.rep, "inverse.reached_orientation"), digits=4,
                          testid="inverse-reached-orientation", comma=s.language == "fr")
            + f"<div style='overflow-x:auto'>{matrix_html(np.array(q), 'q', digits=3, headers=units, testid='inverse-q', comma=s.language == 'fr')}</div>")

    def plot_convergence(self, s: LabSession, result: inverse_geometric.IKResult | None) -> None:
        """‖e‖ before each numeric iteration of ``result`` (restarts follow one another); none for the closed form."""
        self.plots.clear()
        if result is not None and result.history:
            self.plots.add(t(s, "inverse.convergence"), np.arange(len(result.history), dtype=float),
                           [np.asarray(result.history, dtype=float)], ["‖e‖"], unit="‖e‖ (m | rad)",
                           x_label=t(s, "inverse.iteration_axis"), log_y=True)

    def run(self, T: np.ndarray, restarts: int, plot: bool = False) -> None:
        """Solve for the target T from the current q with the chosen method; the robot moves to the answer (and,
        with ``plot``, its convergence is plotted; a drag's many small solves are not: the plot goes)."""
        session = self.session
        with session.lock:
            if self.busy:
                return
            self.busy = True
            try:
                result = inverse_geometric.solve_ik(session.robot, T, self.methods.get(self.method.value), q0=session.q,
                                                    restarts=restarts)
            except ModelInputError as exc:
                self.status.content = note_html(reason_text(session, exc.reason), level="error",
                                                testid="inverse-status")
                self.busy = False
                return
            self.solutions, self.index, self.result = list(result.solutions), 0, result
            session.set_q(result.q)
            self.busy = False
            self.show_status(session, result)
            if plot or self.plots.handles:
                self.plot_convergence(session, result if plot else None)

    def on_drag(self) -> None:
        self.run(self.gizmo_T(), DRAG_RESTARTS)
        with self.session.lock:
            if self.gizmo is not None:
                self.show_target(self.gizmo_T())

    def on_solve(self) -> None:
        with self.session.lock:
            self.used()
            try:
                R = orientation_from_display(self.rep, self.orientation.value)
            except ModelInputError as exc:
                self.status.content = note_html(reason_text(self.session, exc.reason), level="error",
                                                testid="inverse-status")
                return
            T = spatial.homogeneous(R, np.asarray(self.target.value, dtype=float))
        self.run(T, SOLVE_RESTARTS, plot=True)
        with self.session.lock:
            self.place_gizmo(self.session)

    def step(self, delta: int) -> None:
        """Show the previous or next analytic solution."""
        session = self.session
        with session.lock:
            if len(self.solutions) < 2 or self.result is None:
                return
            self.index = (self.index + delta) % len(self.solutions)
            self.busy = True
            session.set_q(self.solutions[self.index])
            self.busy = False
            self.place_gizmo(session)
            self.show_status(session, self.result)

    def on_q(self, s: LabSession) -> None:
        if not self.busy:
            self.solutions = []
            self.place_gizmo(s)

    def on_robot(self, s: LabSession) -> None:
        self.methods = _methods(s)
        self.syncing = True
        try:
            self.method.options = tuple(self.methods)
            set_value(self.method, next(iter(self.methods)))
        finally:
            self.syncing = False
        self.solutions = []
        if self.gizmo is not None:
            self.gizmo.remove()
            self.gizmo = None
        self.place_gizmo(s)
        self.status.content = ""
        self.answer.content = ""
        self.plots.clear()


def tool_T(s: LabSession) -> np.ndarray:
    """T world → tool at the session's q."""
    return geometric.tool_transform(s.robot, vector(s.q))


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Inverse panel into ``tab``."""
    InversePanel(session, tab)
