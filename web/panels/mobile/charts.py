"""The Mobile panel's uPlot charts: states, inputs, wheel speeds and errors over time."""
from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

import numpy as np

from server.models.mobile import Vehicle
from web.i18n import t
from web.panels.mobile.drawing import decimate
from web.widgets import CURVE_COLORS, Plots

if TYPE_CHECKING:
    from web.panels.mobile.view import DriveSample
    from web.session import LabSession

PLOT_POINTS = 1500                     # samples per plotted curve
PLOT_HEIGHT = 200
COLORS = CURVE_COLORS[:4]
STATE_NAMES = {"x": "x (m)", "y": "y (m)", "theta": "θ (rad)", "phi": "φ (rad)"}
INPUT_NAMES = {"v": "v (m/s)", "omega": "ω (rad/s)", "phi_dot": "φ̇ (rad/s)"}


def plot_run(plots: Plots, session: LabSession, vehicle: Vehicle, t_s: np.ndarray, states: np.ndarray,
             inputs: np.ndarray, wheels: np.ndarray | None, errors: dict[str, np.ndarray]) -> None:
    """Replace the charts: X(t), U(t), the wheel speeds and the errors (at most PLOT_POINTS samples each)."""
    plots.clear()
    keep = decimate(len(t_s), PLOT_POINTS)
    charts: list[tuple[str, dict[str, np.ndarray], str]] = [
        (t(session, "mobile.states"), {STATE_NAMES[n]: states[:, i] for i, n in enumerate(vehicle.state_names)},
         "m | rad"),
        (t(session, "mobile.inputs"), {INPUT_NAMES[n]: inputs[:, i] for i, n in enumerate(vehicle.input_names)},
         "m/s | rad/s")]
    if wheels is not None:
        charts.append((t(session, "mobile.wheels"), {"ω_right": wheels[:, 0], "ω_left": wheels[:, 1]}, "rad/s"))
    if errors:
        charts.append((t(session, "mobile.errors"), errors, "m | rad"))
    for k, (title, columns, unit) in enumerate(charts):
        plots.add(title, np.asarray(t_s)[keep], [np.asarray(c)[keep] for c in columns.values()], list(columns),
                  unit=unit, colors=COLORS, height=PLOT_HEIGHT, order=20 + k)


def plot_history(plots: Plots, session: LabSession, vehicle: Vehicle, history: Sequence[DriveSample]) -> None:
    """The charts of the driving history (from two samples on)."""
    if len(history) < 2:
        return
    wheels = None if history[0].wheels is None else np.array([h.wheels for h in history])
    plot_run(plots, session, vehicle, np.array([h.t for h in history]), np.array([h.X for h in history]),
             np.array([h.U for h in history]), wheels, {})
