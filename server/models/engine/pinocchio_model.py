"""A pinocchio model of a DHM robot: the dynamics engine (RNEA, CRBA, ABA), and an independent cross-check
of the compiled forward model and Jacobian.

Pinocchio joint i is DHM joint i (a revolute RZ or prismatic PZ joint), placed in its parent by the
constant part Rot(x, α_{i-1})·Trans(x, a_{i-1})·Rot(z, θ_i)·Trans(z, r_i), composed here with pinocchio's
own SE3 products (not with the compiled kernels, so the cross-check stays independent); the base
transform is folded into the first placement, so the configuration vector q is the same. Body i carries
the link's inertial parameters (zero where the description has none); the frame "tool" is R_{n+1}.

:func:`pinocchio_model` keeps one model per Robot (robots are immutable, see Robot.memo); its ``lock`` serialises
the use of ``data``, which pinocchio does not share between threads.
"""
from __future__ import annotations

import threading
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from server.models.robot import Robot


@dataclass(frozen=True, eq=False)
class PinocchioRobot:
    model: pin.Model
    data: pin.Data
    tool_frame_id: int
    lock: threading.Lock = field(default_factory=threading.Lock)


def _se3(T: np.ndarray) -> pin.SE3:
    return pin.SE3(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


def _dhm_placement(a: float, alpha: float, r: float, theta: float) -> pin.SE3:
    """Rot(x, α)·Trans(x, a)·Rot(z, θ)·Trans(z, r) as a product of pinocchio SE3 moves."""
    moves = (pin.SE3(pin.utils.rotate("x", alpha), np.zeros(3)), pin.SE3(np.eye(3), np.array([a, 0.0, 0.0])),
             pin.SE3(pin.utils.rotate("z", theta), np.zeros(3)), pin.SE3(np.eye(3), np.array([0.0, 0.0, r])))
    out = pin.SE3.Identity()
    for move in moves:
        out = out * move
    return out


def build_model(robot: Robot, gravity: np.ndarray | None = None) -> PinocchioRobot:
    """Build the pinocchio model of a robot (gravity in world coordinates, default [0, 0, −9.81])."""
    model = pin.Model()
    model.name = robot.name
    parent = 0
    for i, joint in enumerate(robot.joints):
        placement = _dhm_placement(joint.a, joint.alpha, joint.r, joint.theta)
        if i == 0:
            placement = _se3(robot.base) * placement
        kind = pin.JointModelPZ() if joint.is_prismatic else pin.JointModelRZ()
        parent = model.addJoint(parent, kind, placement, joint.name or f"q{i + 1}",
                                np.array([1e6]), np.array([1e6]),
                                np.array([robot.q_lower[i]]), np.array([robot.q_upper[i]]))
        if joint.has_inertia:
            assert joint.mass is not None        # has_inertia: mass, com and inertia are all given
            inertia = pin.Inertia(float(joint.mass), np.asarray(joint.com, dtype=float),
                                  np.asarray(joint.inertia, dtype=float))
        else:
            inertia = pin.Inertia.Zero()
        model.appendBodyToJoint(parent, inertia, pin.SE3.Identity())
    tool_id = model.addFrame(pin.Frame("tool", parent, _se3(robot.tool), pin.FrameType.OP_FRAME))
    if gravity is not None:
        model.gravity.linear = np.asarray(gravity, dtype=float)
    return PinocchioRobot(model, model.createData(), tool_id)


def pinocchio_model(robot: Robot) -> PinocchioRobot:
    """The pinocchio model of this robot, built once per Robot object. Hold ``.lock`` while using ``.data``."""
    return robot.memo("pinocchio", lambda: build_model(robot))
