"""Panel Robot: preset choice, the DHM table as an editable grid or as typed text, the tool frame, URDF in
and out, and "save" (an id the REST API accepts like a preset's).

One folder per joint i holds its DHM row (σ_i, a_{i-1}, α_{i-1}, r_i, θ_i) and its limits
[q_min, q_max]; the whole table can also be typed or pasted, one joint per line. Lengths are shown in metres, angles in degrees (converted to radians for the
model). Every edit goes through ``server.models.robot.robot_from_dict``: a refused edit shows the
model's reason, restores the cell, and leaves the robot unchanged.
"""
from web.panels.robot.panel import build

__all__ = ["build"]
