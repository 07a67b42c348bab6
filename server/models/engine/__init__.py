"""The engine: the compiled kernels (numba) and pinocchio, behind one function per quantity.

Forward model and Jacobian (:mod:`.frames`): ``dhm_transform``, ``joint_transforms``, ``tool_pose``,
``tool_poses``, ``tool_pose_and_jacobian``, ``jacobian_from_frames``, ``pose_error``, ``pseudo_inverse``;
``checked_tool_pose`` and ``checked_jacobian`` check q in the same compiled pass (:mod:`.checked`).
Numeric MGI iterations (:mod:`.kernels`: ``attempt``, ``pack``, ``project_limits``); closed-form candidates and their
check (:mod:`.closed_form`); the course's equation types (:mod:`.equations`); dynamics (:mod:`.pinocchio_model`:
``pinocchio_model``, ``build_model``). Inputs are checked by the callers (``server.models.arm``), the
``checked_`` functions' at once with the computation.
"""
from server.models.engine.frames import (
                                         checked_jacobian,
                                         checked_tool_pose,
                                         dhm_transform,
                                         jacobian_from_frames,
                                         joint_transforms,
                                         pose_error,
                                         pseudo_inverse,
                                         tool_pose,
                                         tool_pose_and_jacobian,
                                         tool_poses,
)
from server.models.engine.pinocchio_model import PinocchioRobot, build_model, pinocchio_model

__all__ = ["PinocchioRobot", "build_model", "checked_tool_pose", "checked_jacobian", "dhm_transform",
           "jacobian_from_frames", "joint_transforms", "pinocchio_model", "pose_error", "pseudo_inverse", "tool_pose", "tool_pose_and_jacobian", "tool_poses"]
