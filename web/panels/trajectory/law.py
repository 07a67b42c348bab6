"""The Trajectory panel's typed fields turned into the models' arguments, and the models called.

Joint space: ``robot_joint_trajectory`` (cubic, quintic or trapezoid, at its minimum time or an imposed t_f),
or, when via points are typed, ``robot_via_trajectory`` (the C¹ piecewise cubic through them, minimum time or
imposed t_f). Task space: ``task_trajectory`` with the optional cruise speed V_k of each segment and the blend
distance d_1 at the via points. Every malformed or refused value raises ``ModelInputError`` naming its field;
:func:`folder_of` says which folder shows that reason.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Literal, Union, cast

import numpy as np

from server.models.arm.trajectory_cartesian import TaskTrajectory, task_trajectory
from server.models.arm.trajectory_joint import (
    JointTrajectory,
    ViaTrajectory,
    robot_joint_trajectory,
    robot_via_trajectory,
)
from server.models.core.errors import ModelInputError
from web.display import joints_from_display
from web.inputs import numbers, points

if TYPE_CHECKING:
    from server.models.arm.trajectory_joint import Profile
    from server.models.robot import Robot

#: A joint-space law: one profile q_0 → q_f, or the piecewise cubic through via points.
JointLaw = Union[JointTrajectory, ViaTrajectory]
#: The fields shown in the "Timing law" folder (joint space) and in the "Task space" folder.
LAW_FIELDS = ("tf", "kv", "ka", "joint_via")
TASK_FIELDS = ("vmax", "amax", "via", "segment_speeds", "blend_distance")


def optional_number(text: str, field: str) -> float | None:
    """The one number typed in ``text`` (None when empty)."""
    if not text.strip():
        return None
    return float(numbers(text, 1, field)[0])


def optional_numbers(text: str, field: str) -> np.ndarray | None:
    """The comma-separated numbers typed in ``text``, as many as typed (None when empty)."""
    if not text.strip():
        return None
    count = len([x for x in text.replace(";", ",").split(",") if x.strip()])
    return numbers(text, count, field)


def joint_via(robot: Robot, text: str) -> list[np.ndarray]:
    """Via points typed "q1, q2, …; q1, q2, …" in the GUI's unit (° | m) → a list of q (rad | m)."""
    return [joints_from_display(p, robot.sigma) for p in points(text, robot.dof, "joint_via")]


def joint_law(robot: Robot, q_a: np.ndarray, q_b: np.ndarray, kv: np.ndarray, ka: np.ndarray, profile: str,
              synchronize: bool, tf_text: str, via_text: str) -> JointLaw:
    """The joint-space law the fields describe: through the via points if any (then the profile is the
    piecewise cubic), at the imposed t_f if typed (refused below the minimum time, with the model's reason)."""
    tf = optional_number(tf_text, "tf")
    via = joint_via(robot, via_text)
    try:
        if via:
            return robot_via_trajectory(robot, q_a, via, q_b, kv, ka, tf)
        return robot_joint_trajectory(robot, q_a, q_b, kv, ka, cast("Profile", profile), synchronize, tf)
    except ModelInputError as exc:
        if exc.field.startswith("via["):   # the model names a via point "via[i]": here they are the joint ones
            raise ModelInputError(f"joint_{exc.field}", exc.reason) from None
        raise


def task_law(T_start: np.ndarray, T_goal: np.ndarray, via_text: str, vmax: float, amax: float, speeds_text: str,
             blend_text: str) -> TaskTrajectory:
    """The task-space path the fields describe: via points "x, y, z; …" (m), V_M, A_M, and when typed the cruise
    speed V_1, V_2, … of each segment (m/s) and the blend distance d_1 at the via points (m)."""
    return task_trajectory(T_start, T_goal, points(via_text, 3, "via"), vmax, amax,
                           blend_distance=optional_number(blend_text, "blend_distance"),
                           segment_speeds=optional_numbers(speeds_text, "segment_speeds"))


def folder_of(field: str, cartesian: bool) -> Literal["law", "task"] | None:
    """Which folder shows the reason a field was refused for: the timing law's, the task space's, or neither
    (the start or end: the panel's status line)."""
    name = field.split("[")[0]
    if cartesian:
        return "task" if name in TASK_FIELDS else None
    return "law" if name in LAW_FIELDS else None
