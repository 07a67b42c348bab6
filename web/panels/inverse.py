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
from web.scene import characteristic_length, pose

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


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Inverse panel into ``tab``."""
    gui, scene = session.client.gui, session.client.scene
    layer = session.layer(KEY)
    state: dict = {"solutions": [], "index": 0, "busy": False, "gizmo": None}

    with tab:
        show = gui.add_checkbox(t(session, "inverse.show"), initial_value=True)
        method = gui.add_dropdown(t(session, "inverse.method"), _methods(session), initial_value=_methods(session)[0])
        target = gui.add_vector3(t(session, "inverse.target"), initial_value=(0.0, 0.0, 0.0), step=0.001)
        solve = gui.add_button(t(session, "inverse.solve"))
        previous = gui.add_button(t(session, "inverse.previous"))
        following = gui.add_button(t(session, "inverse.next"))
        status = gui.add_html("")

    def tool_T(s: LabSession) -> np.ndarray:
        return geometric.tool_transform(s.robot, s.q)

    def place_gizmo(s: LabSession) -> None:
        T = tool_T(s)
        wxyz, position = pose(T)
        gizmo = state["gizmo"]
        if gizmo is None:
            gizmo = scene.add_transform_controls(f"/{KEY}/target", scale=0.25 * characteristic_length(s.robot),
                                                 wxyz=wxyz, position=position)
            gizmo.on_update(lambda _: on_drag())
            state["gizmo"] = gizmo
        else:
            gizmo.wxyz, gizmo.position = wxyz, position
        target.value = tuple(float(v) for v in np.round(position, 4))

    def gizmo_T() -> np.ndarray:
        gizmo = state["gizmo"]
        return spatial.homogeneous(spatial.quaternion_to_matrix(gizmo.wxyz), gizmo.position)

    def show_status(s: LabSession, result: inverse_geometric.IKResult) -> None:
        lines = []
        if result.converged:
            lines.append(note_html(result.reason, testid="inverse-status"))
        else:
            lines.append(note_html(t(s, "inverse.unreached", reason=result.reason), level="warning",
                                   testid="inverse-status"))
        n = len(state["solutions"])
        if n:
            lines.append(note_html(t(s, "inverse.solution", k=state["index"] + 1, n=n), testid="inverse-solution"))
        lines.append(matrix_html([result.iterations, result.error], t(s, "inverse.figures"),
                                 digits=[0, 10], testid="inverse-figures", headers=("iterations", "‖e‖")))
        status.content = "".join(lines)

    def run(T: np.ndarray, restarts: int) -> None:
        with session.lock:
            if state["busy"]:
                return
            state["busy"] = True
            try:
                result = inverse_geometric.solve_ik(session.robot, T, method.value, q0=session.q, restarts=restarts)
            except ModelInputError as exc:
                status.content = note_html(exc.reason, level="error", testid="inverse-status")
                state["busy"] = False
                return
            state["solutions"], state["index"], state["result"] = list(result.solutions), 0, result
            session.set_q(result.q)
            state["busy"] = False
            show_status(session, result)

    def on_drag() -> None:
        run(gizmo_T(), DRAG_RESTARTS)
        with session.lock:
            target.value = tuple(float(v) for v in np.round(state["gizmo"].position, 4))

    @solve.on_click
    def _solve(_: viser.GuiEvent) -> None:
        with session.lock:
            T = tool_T(session)
            T[:3, 3] = np.asarray(target.value, dtype=float)
        run(T, SOLVE_RESTARTS)
        with session.lock:
            place_gizmo(session)

    def step(delta: int) -> None:
        with session.lock:
            sols = state["solutions"]
            if len(sols) < 2:
                return
            state["index"] = (state["index"] + delta) % len(sols)
            state["busy"] = True
            session.set_q(sols[state["index"]])
            state["busy"] = False
            place_gizmo(session)
            show_status(session, state["result"])

    previous.on_click(lambda _: step(-1))
    following.on_click(lambda _: step(+1))

    @show.on_update
    def _show(_: viser.GuiEvent) -> None:
        layer.visible = show.value

    def on_q(s: LabSession) -> None:
        if not state["busy"]:
            state["solutions"] = []
            place_gizmo(s)

    def on_robot(s: LabSession) -> None:
        methods = _methods(s)
        method.options = methods
        method.value = methods[0]
        state["solutions"] = []
        if state["gizmo"] is not None:
            state["gizmo"].remove()
            state["gizmo"] = None
        place_gizmo(s)
        status.content = ""

    place_gizmo(session)
    session.on_q_change(on_q)
    session.on_robot_change(on_robot)
