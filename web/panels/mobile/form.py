"""The Mobile panel's widgets, and what they describe: the vehicle, its initial state X_0, the slider inputs, the
controller (the same ``spec`` the REST API takes), and which widgets are shown for the chosen model and mode."""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
import viser

from server.models.mobile import KINDS, Car, Vehicle, make_vehicle
from web.i18n import t
from web.inputs import numbers
from web.inputs import points as parse_points

if TYPE_CHECKING:
    from web.session import LabSession

#: The vehicles of ``server.models.mobile.make_vehicle`` (the models offer no tuple of them).
MODELS = ("unicycle", "car")
#: The reference paths of ``server.models.mobile.make_path`` (the models offer no tuple of them).
REFERENCES = ("line", "circle", "figure_eight", "waypoints")
MODES = ("drive", "control", "steerable")


class MobileForm:
    """The panel's widgets in ``tab`` (``order`` 1 to 10), read into model inputs."""

    def __init__(self, session: LabSession, tab: viser.GuiTabHandle) -> None:
        self.session = session
        self.model_labels = {t(session, f"mobile.{m}"): m for m in MODELS}
        self.law_labels = {t(session, f"mobile.{c}"): c for c in KINDS}
        self.ref_labels = {t(session, f"mobile.{r}"): r for r in REFERENCES}
        self.mode_labels = {t(session, f"mobile.{m}"): m for m in MODES}
        self.slider_labels = {t(session, "mobile.v_omega"): "v_omega", t(session, "mobile.wheel_speeds"): "wheels"}
        gui = session.client.gui
        with tab:
            self.model = gui.add_dropdown(t(session, "mobile.model"), tuple(self.model_labels), order=1)
            self._add_params(gui)
            self.mode = gui.add_dropdown(t(session, "mobile.mode"), tuple(self.mode_labels),
                                         initial_value=t(session, "mobile.control"), order=3)
            self._add_drive(gui)
            self._add_control(gui)
            self._add_steerable(gui)
            self.stop = gui.add_button(t(session, "mobile.stop"), order=6)
            self.reset = gui.add_button(t(session, "mobile.reset"), order=7)
            self.show = gui.add_checkbox(t(session, "mobile.show"), False, order=0)   # first: the tab's own view
            self.status = gui.add_html("", order=9)
            self.lie = gui.add_html("", order=10)

    def _add_params(self, gui: viser.GuiApi) -> None:
        s = self.session
        with gui.add_folder(t(s, "mobile.params"), order=2):
            self.r_in = gui.add_number(t(s, "mobile.r"), 0.05, min=1e-3, step=0.005)
            self.l_in = gui.add_number(t(s, "mobile.l"), 0.2, min=1e-3, step=0.01)
            self.L_in = gui.add_number(t(s, "mobile.L"), 0.5, min=1e-2, step=0.05, visible=False)
            self.phimax_in = gui.add_number(t(s, "mobile.phi_max"), 30.0, min=1.0, max=89.0, step=1.0, visible=False)
            self.phidot_in = gui.add_number(t(s, "mobile.phi_dot_max"), 0.0, min=0.0, step=5.0, visible=False)
            self.x0_in = gui.add_text(t(s, "mobile.x0"), "0, -1, 0")

    def _add_drive(self, gui: viser.GuiApi) -> None:
        s = self.session
        with gui.add_folder(t(s, "mobile.drive"), order=4) as self.drive_folder:
            self.sliders = gui.add_dropdown(t(s, "mobile.sliders"), tuple(self.slider_labels))
            self.v_sl = gui.add_slider(t(s, "mobile.v"), min=-1.0, max=1.0, step=0.01, initial_value=0.3)
            self.w_sl = gui.add_slider(t(s, "mobile.omega"), min=-2.0, max=2.0, step=0.01, initial_value=0.0)
            self.wr_sl = gui.add_slider(t(s, "mobile.omega_right"), min=-20.0, max=20.0, step=0.1,
                                        initial_value=6.0, visible=False)
            self.wl_sl = gui.add_slider(t(s, "mobile.omega_left"), min=-20.0, max=20.0, step=0.1,
                                        initial_value=6.0, visible=False)
            self.phidot_sl = gui.add_slider(t(s, "mobile.phi_dot"), min=-60.0, max=60.0, step=1.0,
                                            initial_value=0.0, visible=False)
            self.start = gui.add_button(t(s, "mobile.start_drive"))

    def _add_control(self, gui: viser.GuiApi) -> None:
        s = self.session
        with gui.add_folder(t(s, "mobile.control"), order=5) as self.control_folder:
            self.law = gui.add_dropdown(t(s, "mobile.controller"), tuple(self.law_labels))
            self.reference = gui.add_dropdown(t(s, "mobile.reference"), tuple(self.ref_labels),
                                              initial_value=t(s, "mobile.circle"))
            self.line_in = gui.add_text(t(s, "mobile.line_params"), "0, 0, 0", visible=False)
            self.circle_in = gui.add_text(t(s, "mobile.circle_params"), "0, 0, 1.5")
            self.eight_in = gui.add_text(t(s, "mobile.eight_params"), "0, 0, 5", visible=False)
            self.points_in = gui.add_text(t(s, "mobile.points"), "0, 0; 2, 0; 2, 2; 0, 2", visible=False)
            self.click = gui.add_checkbox(t(s, "mobile.click"), False, visible=False)
            self.clear = gui.add_button(t(s, "mobile.clear"), visible=False)
            self.goal_in = gui.add_text(t(s, "mobile.goal"), "1, 1, 90", visible=False)
            self.speed_in = gui.add_number(t(s, "mobile.speed"), 0.5, step=0.05)
            self.point_in = gui.add_text(t(s, "mobile.point"), "0.2, 0", visible=False)
            self.lookahead_in = gui.add_number(t(s, "mobile.lookahead"), 0.5, min=0.01, step=0.05, visible=False)
            self.duration_in = gui.add_number(t(s, "mobile.duration"), 30.0, min=0.1, step=1.0)
            self.dt_in = gui.add_number(t(s, "mobile.dt"), 0.01, min=1e-4, step=0.005)
            self.run = gui.add_button(t(s, "mobile.run"))

    def _add_steerable(self, gui: viser.GuiApi) -> None:
        s = self.session
        with gui.add_folder(t(s, "mobile.steerable"), order=5.5, visible=False) as self.steer_folder:
            self.steer_wheels = gui.add_text(t(s, "mobile.steer_wheels"), "0.3, 0; -0.15, 0.26; -0.15, -0.26")
            self.steer_theta = gui.add_slider(t(s, "mobile.steer_theta"), min=0.0, max=359.0, step=1.0,
                                              initial_value=30.0)
            self.steer_v = gui.add_slider(t(s, "mobile.steer_v"), min=0.0, max=1.0, step=0.01, initial_value=0.5)
            self.steer_w = gui.add_slider(t(s, "mobile.steer_omega"), min=-1.0, max=1.0, step=0.01,
                                          initial_value=0.3)
            self.steer_table = gui.add_html("")

    # --- what the widgets describe ------------------------------------------------------------------------

    def kind(self) -> str:
        return self.model_labels.get(self.model.value, "unicycle")

    def chosen_mode(self) -> str:
        return self.mode_labels.get(self.mode.value, "control")

    def controller_kind(self) -> str:
        return self.law_labels.get(self.law.value, "path_following")

    def wheels(self) -> bool:
        """True when the unicycle is driven by its wheel speeds (ω_right, ω_left)."""
        return self.slider_labels.get(self.sliders.value) == "wheels" and self.kind() != "car"

    def vehicle(self) -> Vehicle:
        """The vehicle the parameters describe (raises ModelInputError)."""
        if self.kind() == "unicycle":
            return make_vehicle("unicycle", {"r": float(self.r_in.value), "l": float(self.l_in.value)})
        params = {"L": float(self.L_in.value), "phi_max": math.radians(float(self.phimax_in.value))}
        if float(self.phidot_in.value) > 0:
            params["phi_dot_max"] = math.radians(float(self.phidot_in.value))
        return make_vehicle("car", params)

    def x0(self, vehicle: Vehicle) -> np.ndarray:
        """X_0 typed as x, y (m), θ[, φ] (degrees) → SI; φ = 0 when a car's is not typed."""
        values = numbers(self.x0_in.value, (3, 4) if isinstance(vehicle, Car) else 3, "x0")
        X = np.array([*values[:2], *(math.radians(a) for a in values[2:])])
        if isinstance(vehicle, Car) and len(X) == 3:
            X = np.append(X, 0.0)
        return X

    def drive_input(self, vehicle: Vehicle) -> list[float]:
        """U from the driving sliders: (v, ω), or the unicycle's wheel speeds, or the car's (v, φ̇)."""
        if isinstance(vehicle, Car):
            return [float(self.v_sl.value), math.radians(float(self.phidot_sl.value))]
        if self.wheels():
            return list(vehicle.body_speeds(float(self.wr_sl.value), float(self.wl_sl.value)))
        return [float(self.v_sl.value), float(self.w_sl.value)]

    def controller_spec(self) -> dict[str, Any]:
        """The controller and its reference, as ``simulate_spec`` (and POST /v1/mobile) take them."""
        spec: dict[str, Any] = {"kind": self.controller_kind()}
        if spec["kind"] == "posture":
            g = numbers(self.goal_in.value, 3, "goal")
            spec["goal"] = [float(g[0]), float(g[1]), math.radians(g[2])]
            return spec
        spec["speed"] = float(self.speed_in.value)
        spec["reference"] = self.reference_spec()
        if spec["kind"] == "tracking":
            spec["point"] = numbers(self.point_in.value, 2, "point").tolist()
        if spec["kind"] == "pure_pursuit":
            spec["lookahead"] = float(self.lookahead_in.value)
        return spec

    def reference_spec(self) -> dict[str, Any]:
        ref = self.ref_labels.get(self.reference.value, "circle")
        if ref == "line":
            x, y, psi = numbers(self.line_in.value, 3, "reference").tolist()
            return {"kind": "line", "point": [x, y], "heading": math.radians(psi)}
        if ref == "circle":
            x, y, radius = numbers(self.circle_in.value, 3, "reference").tolist()
            return {"kind": "circle", "center": [x, y], "radius": radius}
        if ref == "figure_eight":
            x, y, size = numbers(self.eight_in.value, 3, "reference").tolist()
            return {"kind": "figure_eight", "center": [x, y], "size": size}
        return {"kind": "waypoints", "points": parse_points(self.points_in.value, 2, "waypoints").tolist()}

    # --- which widgets are shown --------------------------------------------------------------------------

    def update_visibility(self) -> None:
        """Show the widgets of the chosen model, mode, slider set, controller and reference only."""
        car, mode = self.kind() == "car", self.chosen_mode()
        self.r_in.visible = self.l_in.visible = not car
        self.L_in.visible = self.phimax_in.visible = self.phidot_in.visible = car
        self.x0_in.label = t(self.session, "mobile.x0_car" if car else "mobile.x0")
        self.drive_folder.visible, self.control_folder.visible = mode == "drive", mode == "control"
        self.steer_folder.visible = mode == "steerable"
        wheels = self.wheels()
        self.sliders.visible = not car
        self.w_sl.visible = not car and not wheels
        self.v_sl.visible = not wheels
        self.wr_sl.visible = self.wl_sl.visible = wheels
        self.phidot_sl.visible = car
        ctrl, ref = self.controller_kind(), self.ref_labels.get(self.reference.value, "circle")
        posture = ctrl == "posture"
        self.reference.visible = self.speed_in.visible = not posture
        self.goal_in.visible = posture
        self.line_in.visible = ref == "line" and not posture
        self.circle_in.visible = ref == "circle" and not posture
        self.eight_in.visible = ref == "figure_eight" and not posture
        self.points_in.visible = self.click.visible = self.clear.visible = ref == "waypoints" and not posture
        self.point_in.visible = ctrl == "tracking"
        self.lookahead_in.visible = ctrl == "pure_pursuit"
