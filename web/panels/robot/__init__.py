"""Panel Robot: preset choice, the DHM table as an editable grid or as typed text, the tool frame, URDF in
and out, and "save" (an id the REST API accepts like a preset's); and "Restore a lab state" from a code the top
controls export (``restore``).

One folder per joint i holds its DHM row (σ_i, a_{i-1}, α_{i-1}, r_i, θ_i) and its limits
[q_min, q_max]; the whole table can also be typed or pasted, one joint per line. Lengths are shown in metres, angles in degrees (converted to radians for the
model). Every edit goes through ``server.models.robot.robot_from_dict``: a refused edit shows the
model's reason, restores the cell, and leaves the robot unchanged.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

from web.panels.robot.panel import build as build_panel
from web.panels.robot.restore import add_restore

if TYPE_CHECKING:
    import viser

    from web.session import LabSession

__all__ = ["build"]


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Robot panel into ``tab``, then its "Restore a lab state" folder."""
    build_panel(session, tab)
    add_restore(session, tab)
