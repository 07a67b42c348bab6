"""The Mobile panel's wiring: the form's widgets to ``server.models.mobile`` calls and to the mobile scene."""
from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING, Any

import numpy as np
import viser

from server.models.core.errors import ModelInputError
from server.models.mobile import (
    Unicycle,
    check_state,
    controllability,
    simulate,
    simulate_spec,
    steerable_wheel_commands,
)
from web.display import note_html, reason_text
from web.i18n import t
from web.inputs import points as parse_points
from web.inputs import rows, vector
from web.panels.mobile.charts import plot_history, plot_run
from web.panels.mobile.drawing import MobileScene
from web.panels.mobile.form import MobileForm
from web.panels.mobile.text import controllability_html, run_html, steerable_html
from web.panels.mobile.view import DriveSample, MobileView
from web.widgets import Plots, Replay, set_value

if TYPE_CHECKING:
    from web.session import LabSession

FRAME_PERIOD = 1 / 25                  # s between two animation / driving frames
MAX_DRIVE_FRAMES = 25 * 600            # a driving session stops after 10 minutes
PLAYBACK_S = 8.0                       # a controller run is replayed in at most this many seconds
PLOT_EVERY_S = 0.5                     # s of wall time between two plots of the driving history
HISTORY = 25 * 120                     # samples kept while driving (2 minutes)


class MobilePanel:
    """The Mobile panel of one session."""

    def __init__(self, session: LabSession, tab: viser.GuiTabHandle) -> None:
        if session.mobile_view is not None:      # a rebuild (language switch)
            session.mobile_view.end(session)
        self.session = session
        self.form = MobileForm(session, tab)
        self.plots = Plots(session.client.gui, tab)
        drawing = MobileScene(session)
        drawing.layer.visible = False
        session.client.scene.add_grid("/mobile/ground", width=20.0, height=20.0, cell_size=0.5, section_size=2.5,
                                      position=(0.0, 0.0, 0.0))
        self.view = session.mobile_view = MobileView(vehicle=Unicycle(0.05, 0.2), X=np.array([0.0, -1.0, 0.0]),
                                                     drawing=drawing, replay=Replay(session, FRAME_PERIOD))
        self.drawing = drawing
        self._last_plot = 0.0
        self._wire()
        self.layout()
        self.show_controllability()
        self.apply_vehicle()
        self.form.status.content = ""

    def _wire(self) -> None:
        f, session = self.form, self.session
        f.model.on_update(lambda _: self.on_model())
        for widget in (f.mode, f.sliders, f.law, f.reference):
            widget.on_update(lambda _: self.layout())
        for number in (f.r_in, f.l_in, f.L_in, f.phimax_in, f.phidot_in):
            number.on_update(lambda _: self.on_params())
        for steer in (f.steer_wheels, f.steer_theta, f.steer_v, f.steer_w):
            steer.on_update(lambda _: self.draw_steerable())
        f.run.on_click(lambda _: self.run_controller())
        f.start.on_click(lambda _: self.start_drive())
        f.stop.on_click(lambda _: self.stop())
        f.reset.on_click(lambda _: self.reset())
        f.show.on_update(lambda _: self.display(f.show.value))
        f.click.on_update(lambda _: self.click_mode())
        f.clear.on_click(lambda _: self.clear_waypoints())
        session.on_q_change(self.other_panel)
        session.on_robot_change(self.other_panel)

    # --- showing, the vehicle, the status -----------------------------------------------------------------

    def display(self, on: bool) -> None:
        """Show (or hide) the mobile scene, the arm's layers set aside meanwhile; tick the "show" box."""
        self.drawing.display(on)
        if self.form.show.value != on:
            set_value(self.form.show, on)

    def stop(self) -> None:
        self.view.replay.stop()
        self.form.start.label = t(self.session, "mobile.start_drive")

    def refused(self, exc: ModelInputError) -> None:
        self.form.status.content = note_html(f"{t(self.session, 'mobile.refused')} — {exc.field}: "
                                             f"{reason_text(self.session, exc.reason)}",
                                             level="error", testid="mobile-status")

    def apply_vehicle(self) -> bool:
        """Take the vehicle and X_0 from the widgets; False (reason shown) if refused."""
        try:
            vehicle = self.form.vehicle()
            X = check_state(vehicle, vector(self.form.x0(vehicle)), "x0")
        except ModelInputError as exc:
            self.refused(exc)
            return False
        self.view.vehicle, self.view.X = vehicle, X
        self.drawing.draw_vehicle(vehicle, X, visible=self.form.chosen_mode() != "steerable")
        return True

    def show_controllability(self) -> None:
        """The Lie-algebra rank test of the chosen model (the same function as the REST answer's)."""
        self.form.lie.content = controllability_html(self.session, controllability(self.form.kind()))

    # --- a controller run ---------------------------------------------------------------------------------

    def run_controller(self) -> None:
        """Simulate the chosen controller from X_0, draw its reference, plot it and replay it."""
        self.stop()
        with self.session.lock:
            self.display(True)
            if not self.apply_vehicle():
                return
            try:
                spec = self.form.controller_spec()
                sim = simulate_spec(self.view.vehicle, vector(self.view.X), float(self.form.dt_in.value),
                                    float(self.form.duration_in.value), controller=spec)
            except ModelInputError as exc:
                self.refused(exc)
                return
            view = self.view
            view.sim = sim
            path = sim.reference_path if sim.reference_path is not None else np.zeros((0, 2))
            posture = len(path) == 1             # a posture's reference is its goal point
            goal = [*path[0].tolist()[:2], spec["goal"][2]] if posture else None
            self.drawing.draw_reference(None if posture else path, goal)
            plot_run(self.plots, self.session, view.vehicle, sim.t, sim.states, sim.inputs, sim.wheel_speeds,
                     sim.errors)
            self.form.status.content = run_html(self.session, sim, view.vehicle,
                                                self.form.controller_kind() == "posture")
            self.drawing.frame_camera(np.vstack([sim.states[:, :2], path]))
            self.show_frame(0)
            duration = float(sim.t[-1])
            view.replay.start(lambda now: self.show_frame(min(int(np.searchsorted(sim.t, now)), len(sim.t) - 1)),
                              duration, speed=max(1.0, duration / PLAYBACK_S))

    def show_frame(self, k: int) -> None:
        """The run's state k: the vehicle, the path travelled so far, the moving reference point."""
        view, sim, robot = self.view, self.view.sim, self.drawing.robot
        if sim is None or robot is None:
            return
        view.frame, view.X = k, sim.states[k]
        robot.update(view.X)
        self.drawing.draw_trace(sim.states[: k + 1, :2])
        if sim.reference_points is not None:
            self.drawing.draw_ref_point(sim.reference_points[k])

    # --- driving with the sliders -------------------------------------------------------------------------

    def start_drive(self) -> None:
        """Start (or stop) driving: one RK4 step of FRAME_PERIOD per frame under the sliders' input."""
        view = self.view
        if view.playing:
            self.stop()
            return
        self.stop()
        with self.session.lock:
            self.display(True)
            if view.sim is not None or self.drawing.robot is None or not view.history:
                if not self.apply_vehicle():
                    return
                view.sim = None
                view.history.clear()
                self.drawing.draw_reference(None, None)
            self.form.start.label = t(self.session, "mobile.stop")
            self._last_plot = 0.0
            view.replay.start(self.drive_step, MAX_DRIVE_FRAMES * FRAME_PERIOD)

    def drive_step(self, _now: float) -> bool:
        """One driving frame; False (the drive ends) when the model refuses the input."""
        view = self.view
        try:
            sim = simulate(view.vehicle, vector(view.X), FRAME_PERIOD, FRAME_PERIOD,
                           inputs=rows(np.array([self.form.drive_input(view.vehicle)])))
        except ModelInputError as exc:
            self.refused(exc)
            return False
        view.X = sim.states[-1]
        t_now = (view.history[-1].t + FRAME_PERIOD) if view.history else 0.0
        view.history.append(DriveSample(t_now, view.X.copy(), sim.inputs[0].copy(),
                                        None if sim.wheel_speeds is None else sim.wheel_speeds[0].copy()))
        del view.history[:-HISTORY]
        if self.drawing.robot is not None:
            self.drawing.robot.update(view.X)
        self.drawing.draw_trace(np.array([h.X[:2] for h in view.history]))
        if time.monotonic() - self._last_plot > PLOT_EVERY_S:
            self._last_plot = time.monotonic()
            plot_history(self.plots, self.session, view.vehicle, view.history)
            self.form.status.content = note_html(t(self.session, "mobile.driving",
                                                   x=", ".join(f"{v:.3g}" for v in view.X)), testid="mobile-status")
        return True

    # --- the steerable-wheel robot (the course's last example) -------------------------------------------

    def draw_steerable(self) -> None:
        """Wheel speeds and angles (v_i, θ_i) for (θ, v, ω), drawn at the origin and tabulated."""
        f = self.form
        try:
            rho = parse_points(f.steer_wheels.value, 2, "wheels")
            cmd = steerable_wheel_commands(rows(rho), math.radians(float(f.steer_theta.value)),
                                           float(f.steer_v.value), float(f.steer_w.value))
        except ModelInputError as exc:
            f.steer_table.content = note_html(f"{exc.field}: {exc.reason}", level="error")
            return
        self.drawing.draw_steerable(rho, cmd)
        f.steer_table.content = steerable_html(self.session, rho, cmd)

    # --- the other widgets --------------------------------------------------------------------------------

    def layout(self) -> None:
        """Show the widgets of the chosen mode; the steerable robot replaces the vehicle in its mode."""
        self.form.update_visibility()
        steerable = self.form.chosen_mode() == "steerable"
        if self.drawing.robot is not None:
            self.drawing.robot.root.visible = not steerable
        if steerable:
            self.stop()
            with self.session.lock:
                self.display(True)
                self.draw_steerable()
        else:
            self.drawing.remove_steerable()

    def on_model(self) -> None:
        """Another vehicle: X_0 gains (car) or loses (unicycle) its φ, the analysis and drawing follow."""
        self.stop()
        x0 = self.form.x0_in
        commas = x0.value.count(",")
        if self.form.kind() == "car" and commas == 2:
            set_value(x0, x0.value + ", 0")
        elif self.form.kind() == "unicycle" and commas == 3:
            set_value(x0, x0.value.rsplit(",", 1)[0])
        self.layout()
        self.show_controllability()
        with self.session.lock:
            self.display(True)
            self.apply_vehicle()

    def on_params(self) -> None:
        self.stop()
        with self.session.lock:
            self.display(True)
            self.apply_vehicle()

    def reset(self) -> None:
        self.stop()
        with self.session.lock:
            self.view.history.clear()
            self.apply_vehicle()
            self.drawing.clear_trace()

    def on_ground_click(self, event: Any) -> None:
        """A click on the scene: the ray meets the ground z = 0 at the new waypoint."""
        o, d = np.asarray(event.ray_origin, dtype=float), np.asarray(event.ray_direction, dtype=float)
        if abs(d[2]) < 1e-9 or -o[2] / d[2] <= 0:
            return
        p = o - o[2] / d[2] * d
        with self.session.lock:
            box = self.form.points_in
            text = box.value.strip()
            set_value(box, (text + "; " if text else "") + f"{p[0]:.2f}, {p[1]:.2f}")
            self.drawing.draw_reference(parse_points(box.value, 2, "waypoints"), None)

    def click_mode(self) -> None:
        """While "click the ground" is ticked, a click on the scene adds a waypoint."""
        view, scene = self.view, self.session.client.scene
        if self.form.click.value and view.click_callback is None:
            self.display(True)
            view.click_callback = scene.on_click()(self.on_ground_click)
        elif not self.form.click.value and view.click_callback is not None:
            scene.remove_click_callback(view.click_callback)
            view.click_callback = None

    def clear_waypoints(self) -> None:
        set_value(self.form.points_in, "")
        self.drawing.draw_reference(None, None)

    def other_panel(self, _: LabSession) -> None:
        """Another panel changed the arm: it is in use, so the mobile robot steps aside."""
        if self.drawing.layer.visible:
            self.stop()
            self.display(False)


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Mobile panel into ``tab``."""
    MobilePanel(session, tab)
