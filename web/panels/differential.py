"""Panel Differential (chapters 5–7): velocity and force ellipsoids, w, κ, σ_i, rank, singularity, statics.

Everything comes from ``server.models.arm.differential`` at the session's q: ``jacobian_report`` (the function
behind POST /v1/jacobian) gives the task Jacobian (rows chosen by the task), its SVD figures, the
ellipsoids drawn at the tool point O_{n+1}; ``statics`` gives τ = Jᵀ·F for the
wrench typed in (force in N, moment in N·m, world axes). Updated live when q changes.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import viser

from server.models.arm import differential
from server.models.core import spatial
from server.models.core.errors import ModelInputError
from web.display import matrix_html, note_html
from web.i18n import t
from web.inputs import vector
from web.scene import characteristic_length, pose
from web.widgets import set_value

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


def _rotation_of_axes(axes: np.ndarray) -> np.ndarray:
    """The rotation whose columns are the ellipsoid's axes (rows of ``axes``), made right-handed."""
    R = axes.T.copy()
    if np.linalg.det(R) < 0:
        R[:, 2] = -R[:, 2]
    return R


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Differential panel into ``tab``."""
    gui, scene = session.client.gui, session.client.scene
    layer = session.layer(KEY)
    handles: dict = {}

    with tab:
        show = gui.add_checkbox(t(session, "differential.show"), initial_value=True)
        show_force = gui.add_checkbox(t(session, "differential.force_ellipsoid"), initial_value=False)
        task = gui.add_dropdown(t(session, "differential.task"), tuple(differential.TASKS),
                                initial_value=differential.default_task(session.robot))
        figures = gui.add_html("")
        force = gui.add_vector3(t(session, "differential.force"), initial_value=(0.0, 0.0, 0.0), step=0.1)
        moment = gui.add_vector3(t(session, "differential.moment"), initial_value=(0.0, 0.0, 0.0), step=0.1)
        torques = gui.add_html("")

    def draw(name: str, ell: differential.Ellipsoid, scale: float, color: tuple[int, int, int],
             visible: bool) -> None:
        wxyz, center = pose(spatial.homogeneous(_rotation_of_axes(ell.axes), vector(ell.center)))
        a, b, c = (float(max(r * scale, MIN_DRAWN)) for r in ell.radii)
        radii = (a, b, c)
        handle = handles.get(name)
        if handle is None:
            handle = scene.add_icosphere(f"/{KEY}/{name}", radius=1.0, color=color, subdivisions=3, opacity=0.45,
                                         scale=radii, wxyz=wxyz, position=center)
            handles[name] = handle
        else:
            handle.scale, handle.wxyz, handle.position = radii, wxyz, center
        handle.visible = visible

    def update(s: LabSession) -> None:
        report = differential.jacobian_report(s.robot, s.q, task=task.value)
        info, vel, frc = report.analysis, report.velocity, report.force
        draw("velocity", vel, DRAWN_TIME, VELOCITY_COLOR, True)
        finite = frc.radii[frc.radii < differential.FORCE_RADIUS_CAP]
        scale = FORCE_DRAWN_FRACTION * characteristic_length(s.robot) / max(float(finite.max(initial=1.0)), 1e-9)
        draw("force", frc, scale, FORCE_COLOR, show_force.value)
        html = [
            matrix_html(np.array([info.manipulability, info.condition_number, info.rank]), t(s, "differential.indices"),
                        digits=[6, 3, 0], testid="differential-indices", headers=("w", "κ", t(s, "differential.rank"))),
            matrix_html(info.singular_values, t(s, "differential.sigma"), digits=6, testid="differential-sigma"),
            matrix_html(vel.radii, t(s, "differential.radii"), digits=6, testid="differential-radii"),
        ]
        if info.det is not None:
            html.append(matrix_html(np.array([info.det]), "det J", digits=6, testid="differential-det"))
        if report.singular:
            html.append(note_html(t(s, "differential.singular", rank=info.rank, m=len(report.rows)), level="warning",
                                  testid="differential-singular"))
        figures.content = "".join(html)
        show_torques(s)

    def show_torques(s: LabSession) -> None:
        try:
            tau = differential.statics(s.robot, s.q, [*force.value, *moment.value])
        except ModelInputError as exc:
            torques.content = note_html(exc.reason, level="error")
            return
        torques.content = matrix_html(tau, t(s, "differential.tau"), digits=4, testid="differential-tau")

    def refresh(_: viser.GuiEvent) -> None:
        with session.lock:
            update(session)

    task.on_update(refresh)
    show_force.on_update(refresh)
    force.on_update(lambda _: show_torques(session))
    moment.on_update(lambda _: show_torques(session))

    @show.on_update
    def _show(_: viser.GuiEvent) -> None:
        layer.visible = show.value

    def on_robot(s: LabSession) -> None:
        set_value(task, differential.default_task(s.robot))
        update(s)

    update(session)
    session.on_q_change(update)
    session.on_robot_change(on_robot)
