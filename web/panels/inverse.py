"""Panel Inverse (chapter 4 and 6 §4c, MGI): drag a target frame, the robot follows through the IK.

A transform gizmo sits on the tool frame R_{n+1}. Dragging it (or typing a target position and pressing
"Solve") calls ``server.models.arm.inverse_geometric.solve_ik`` with the chosen method, warm-started at the
current q; the robot moves to the answer. Out of reach, the robot keeps its best pose and the panel says
so. With the analytic method every solution can be stepped through ("solution k of N").
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import viser

from server.models.arm import geometric, inverse_geometric
from server.models.core import spatial
from server.models.core.errors import ModelInputError
from web.display import matrix_html, note_html
from web.i18n import t
from web.inputs import vector
from web.scene import characteristic_length, pose
from web.widgets import set_value

if TYPE_CHECKING:
    from web.session import LabSession

KEY = "inverse"
#: Restarts of a numeric solve while dragging (each drag step is warm-started at the current q).
DRAG_RESTARTS = 0
#: Restarts of a solve asked with the "Solve" button.
SOLVE_RESTARTS = 20


def _methods(session: LabSession) -> tuple[str, ...]:
    """``inverse_geometric.METHODS`` offered for the robot: "analytic" first when it has a closed form, else
    the numeric methods with the model's default (inverse_geometric.DEFAULT_NUMERIC) first."""
    numeric = sorted((m for m in inverse_geometric.METHODS if m != "analytic"), key=lambda m: m != inverse_geometric.DEFAULT_NUMERIC)
    return ("analytic", *numeric) if inverse_geometric.has_closed_form(session.robot) else tuple(numeric)


class InversePanel:
    """The Inverse panel of one session: a gizmo on the tool frame, wired to ``inverse_geometric.solve_ik``."""

    def __init__(self, session: LabSession, tab: viser.GuiTabHandle) -> None:
        self.session, self.scene = session, session.client.scene
        self.layer = session.layer(KEY)
        self.solutions: list[np.ndarray] = []
        self.index = 0
        self.busy = False             # True while the panel itself sets q: its own on_q must not forget the solutions
        self.gizmo: viser.TransformControlsHandle | None = None
        self.result: inverse_geometric.IKResult | None = None
        gui = session.client.gui
        with tab:
            self.show = gui.add_checkbox(t(session, "inverse.show"), initial_value=True)
            self.method = gui.add_dropdown(t(session, "inverse.method"), _methods(session),
                                           initial_value=_methods(session)[0])
            self.target = gui.add_vector3(t(session, "inverse.target"), initial_value=(0.0, 0.0, 0.0), step=0.001)
            self.solve = gui.add_button(t(session, "inverse.solve"))
            self.previous = gui.add_button(t(session, "inverse.previous"))
            self.following = gui.add_button(t(session, "inverse.next"))
            self.status = gui.add_html("")
        self.solve.on_click(lambda _: self.on_solve())
        self.previous.on_click(lambda _: self.step(-1))
        self.following.on_click(lambda _: self.step(+1))
        self.show.on_update(lambda _: setattr(self.layer, "visible", self.show.value))
        self.place_gizmo(session)
        session.on_q_change(self.on_q)
        session.on_robot_change(self.on_robot)

    def show_target(self, position: np.ndarray) -> None:
        x, y, z = (float(v) for v in np.round(position, 4))
        set_value(self.target, (x, y, z))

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
        self.show_target(np.asarray(position))

    def gizmo_T(self) -> np.ndarray:
        assert self.gizmo is not None
        return spatial.homogeneous(spatial.quaternion_to_matrix(self.gizmo.wxyz), vector(np.asarray(self.gizmo.position)))

    def show_status(self, s: LabSession, result: inverse_geometric.IKResult) -> None:
        lines = []
        if result.converged:
            lines.append(note_html(result.reason, testid="inverse-status"))
        else:
            lines.append(note_html(t(s, "inverse.unreached", reason=result.reason), level="warning",
                                   testid="inverse-status"))
        n = len(self.solutions)
        if n:
            lines.append(note_html(t(s, "inverse.solution", k=self.index + 1, n=n), testid="inverse-solution"))
        lines.append(matrix_html(np.array([result.iterations, result.error]), t(s, "inverse.figures"),
                                 digits=[0, 10], testid="inverse-figures", headers=(t(s, "inverse.iterations"), "‖e‖")))
        self.status.content = "".join(lines)

    def run(self, T: np.ndarray, restarts: int) -> None:
        """Solve for the target T from the current q with the chosen method; the robot moves to the answer."""
        session = self.session
        with session.lock:
            if self.busy:
                return
            self.busy = True
            try:
                result = inverse_geometric.solve_ik(session.robot, T, self.method.value, q0=session.q,
                                                    restarts=restarts)
            except ModelInputError as exc:
                self.status.content = note_html(exc.reason, level="error", testid="inverse-status")
                self.busy = False
                return
            self.solutions, self.index, self.result = list(result.solutions), 0, result
            session.set_q(result.q)
            self.busy = False
            self.show_status(session, result)

    def on_drag(self) -> None:
        self.run(self.gizmo_T(), DRAG_RESTARTS)
        with self.session.lock:
            if self.gizmo is not None:
                self.show_target(np.asarray(self.gizmo.position))

    def on_solve(self) -> None:
        with self.session.lock:
            T = tool_T(self.session)
            T[:3, 3] = np.asarray(self.target.value, dtype=float)
        self.run(T, SOLVE_RESTARTS)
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
        methods = _methods(s)
        self.method.options = methods
        set_value(self.method, methods[0])
        self.solutions = []
        if self.gizmo is not None:
            self.gizmo.remove()
            self.gizmo = None
        self.place_gizmo(s)
        self.status.content = ""


def tool_T(s: LabSession) -> np.ndarray:
    """T world → tool at the session's q."""
    return geometric.tool_transform(s.robot, vector(s.q))


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Inverse panel into ``tab``."""
    InversePanel(session, tab)
