"""The Mobile panel's texts made of model results: the controllability analysis and a run's summary."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from server.models.mobile import Car, Controllability, Simulation, Vehicle, WheelCommands
from web.display import decimal, matrix_html, note_html, reason_text
from web.i18n import t

if TYPE_CHECKING:
    from web.session import LabSession


def controllability_html(session: LabSession, c: Controllability) -> str:
    """The input fields, the brackets that grow the Lie algebra, its rank and Brockett's condition."""
    lines = [t(session, "mobile.lie_system", state=", ".join(c.state), inputs=", ".join(c.inputs))]
    lines += [f"{f.name} = ({', '.join(f.text)})" for f in c.fields]
    dependent = "  " + t(session, "mobile.dependent")
    lines += [f"{b.name} = ({', '.join(b.text)})" + ("" if b.adds_dimension else dependent) for b in c.brackets]
    verdict = t(session, "mobile.controllable" if c.controllable else "mobile.not_controllable")
    lines.append(t(session, "mobile.lie_rank", rank=c.rank, n=c.dimension, verdict=verdict))
    lines.append(t(session, "mobile.brockett_holds" if c.brockett_satisfied else "mobile.brockett_fails",
                   consequence=reason_text(session, c.brockett_consequence)))
    return "".join(note_html(decimal(line, session.language == "fr"), testid="mobile-lie" if k == 0 else None)
                   for k, line in enumerate(lines))


def run_html(session: LabSession, sim: Simulation, vehicle: Vehicle, posture: bool) -> str:
    """Whether the run ended within the controller's tolerances, the car's r_min and saturation, Brockett."""
    final = ", ".join(f"{n} = {abs(v[-1]):.3g} (≤ {sim.tolerance.get(n, float('nan')):.3g})"
                      if n in sim.tolerance else f"{n} = {abs(v[-1]):.3g}" for n, v in sim.errors.items())
    key = "mobile.converged" if sim.converged else "mobile.not_converged"
    comma = session.language == "fr"
    text = note_html(decimal(t(session, key, t=f"{sim.t[-1]:.3g}", errors=final), comma),
                     level="info" if sim.converged else "warning", testid="mobile-status")
    if isinstance(vehicle, Car):
        text += note_html(decimal(t(session, "mobile.r_min", r=f"{vehicle.r_min:.3g}"), comma))
        if sim.steering_saturated:
            text += note_html(t(session, "mobile.saturated", n=sim.steering_saturated), level="warning")
    if posture:
        text += note_html(t(session, "mobile.brockett"))
    return text


def steerable_html(session: LabSession, rho: np.ndarray, cmd: WheelCommands) -> str:
    """The table of (v_i, θ_i) per wheel at ρ_i = (a_i, b_i), and where the ICR is."""
    table = np.column_stack([rho, cmd.speeds, np.degrees(cmd.angles), cmd.slip])
    headers = ["a_i (m)", "b_i (m)", "v_i (m/s)", "θ_i (deg)", t(session, "mobile.slip")]
    icr = (t(session, "mobile.icr", icr=", ".join(f"{c:.3g}" for c in cmd.icr)) if cmd.icr is not None
           else t(session, "mobile.icr_infinite"))
    return matrix_html(table, t(session, "mobile.steer_table"), digits=[3, 3, 4, 2, 1], headers=headers,
                       testid="mobile-steerable") + note_html(icr)
