"""A pinocchio model of a DHM robot: the engine used for speed and as an independent cross-check.

Pinocchio joint i is DHM joint i (a revolute RZ or prismatic PZ joint), placed in its parent by the
constant part Rot(x, α_{i-1})·Trans(x, a_{i-1})·Rot(z, θ_i)·Trans(z, r_i) (the base transform folded into
the first placement), so the configuration vector q is the same. Body i carries the link's inertial
parameters (zero where the description has none); the frame "tool" is R_{n+1}.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from server.models.geometric import dhm_transform
from server.models.robot import Robot


@dataclass(frozen=True, eq=False)
class PinocchioRobot:
    model: pin.Model
    data: pin.Data
    tool_frame_id: int


def _se3(T: np.ndarray) -> pin.SE3:
    return pin.SE3(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


def build_model(robot: Robot, gravity: np.ndarray | None = None) -> PinocchioRobot:
    """Build the pinocchio model of a robot (gravity in world coordinates, default [0, 0, −9.81])."""
    model = pin.Model()
    model.name = robot.name
    parent = 0
    for i, joint in enumerate(robot.joints):
        placement = dhm_transform(joint.a, joint.alpha, joint.r, joint.theta)
        if i == 0:
            placement = robot.base @ placement
        kind = pin.JointModelPZ() if joint.is_prismatic else pin.JointModelRZ()
        parent = model.addJoint(parent, kind, _se3(placement), joint.name or f"q{i + 1}",
                                np.array([1e6]), np.array([1e6]),
                                np.array([robot.q_lower[i]]), np.array([robot.q_upper[i]]))
        if joint.has_inertia:
            inertia = pin.Inertia(float(joint.mass), np.asarray(joint.com, dtype=float), np.asarray(joint.inertia, dtype=float))
        else:
            inertia = pin.Inertia.Zero()
        model.appendBodyToJoint(parent, inertia, pin.SE3.Identity())
    tool_id = model.addFrame(pin.Frame("tool", parent, _se3(robot.tool), pin.FrameType.OP_FRAME))
    if gravity is not None:
        model.gravity.linear = np.asarray(gravity, dtype=float)
    return PinocchioRobot(model, model.createData(), tool_id)
