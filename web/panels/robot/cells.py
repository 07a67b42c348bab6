"""The cells of the Robot panel's DHM grid: labels in the course's indices, values in the GUI's units."""
from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from server.models.robot import robot_from_dict
from web.display import from_display, to_display

if TYPE_CHECKING:
    from server.models.robot import Robot

SIGMA_OPTIONS = ("0 (R)", "1 (P)")


def cell_label(field: str, i: int, prismatic: bool) -> str:
    """Label of the grid cell ``field`` of joint i (1-based), in the course's indices and units."""
    limit_unit = "m" if prismatic else "°"
    return {
        "sigma": f"σ{i}",
        "a": f"a{i - 1} (m)",
        "alpha": f"α{i - 1} (°)",
        "r": f"r{i} (m)",
        "theta": f"θ{i} (°)",
        "q_min": f"q{i} min ({limit_unit})",
        "q_max": f"q{i} max ({limit_unit})",
    }[field]


def is_angle(field: str, prismatic: bool) -> bool:
    """True when the cell ``field`` holds an angle (shown in degrees)."""
    return field in ("alpha", "theta") or (field in ("q_min", "q_max") and not prismatic)


def cell_values(robot: Robot, index: int) -> dict[str, Any]:
    """The grid's values of joint ``index`` (0-based): σ as its option, lengths in m, angles in degrees."""
    joint = robot.joints[index]
    p = joint.is_prismatic
    values: dict[str, Any] = {"sigma": SIGMA_OPTIONS[joint.sigma]}
    for field in ("a", "alpha", "r", "theta"):
        values[field] = to_display(getattr(joint, field), is_angle(field, p))
    values["q_min"] = to_display(float(robot.q_lower[index]), not p)
    values["q_max"] = to_display(float(robot.q_upper[index]), not p)
    return values


def file_stem(name: str) -> str:
    """A file name made of the robot's name: letters, digits, '-' and '_'."""
    stem = "".join(c if c.isalnum() or c in "-_" else "_" for c in name).strip("_")
    return stem or "robot"


def typed_robot(rows: np.ndarray, name: str) -> Robot:
    """A new robot from a typed DHM table (n, 5) "σ a α r θ" (angles in degrees): nothing of the previous robot
    is kept (no tool offset, the model's default limits); raises ModelInputError."""
    return robot_from_dict({"name": name, "joints": [
        {"sigma": int(sigma), "a": a, "alpha": from_display(alpha, True), "r": r, "theta": from_display(theta, True)}
        for sigma, a, alpha, r, theta in rows.tolist()]})
