"""How large a robot each symbolic derivation accepts. The expressions grow with every joint (T_{0,n},
J and Paul's equations of 32 joints take sympy minutes), so a robot over its bound is refused before
any work: by :func:`~server.models.symbolic.bounded.derive` before it takes a worker, and by
each derivation itself. Free of sympy, so that callers check without importing it."""
from __future__ import annotations

from server.models.core.errors import ModelInputError
from server.models.core.limits import MAX_SYMBOLIC_DYNAMICS_JOINTS, MAX_SYMBOLIC_JOINTS
from server.models.robot import Robot

#: Largest number of joints of each derivation ("fk", "jacobian", "paul", "dynamics").
JOINT_BOUNDS: dict[str, int] = {"fk": MAX_SYMBOLIC_JOINTS, "jacobian": MAX_SYMBOLIC_JOINTS,
                                "paul": MAX_SYMBOLIC_JOINTS, "dynamics": MAX_SYMBOLIC_DYNAMICS_JOINTS}
_WHAT = {"fk": "the symbolic forward model (T_{0,n}, the D_i) is derived",
         "jacobian": "the symbolic Jacobian is derived", "paul": "Paul's equations are written",
         "dynamics": "the symbolic dynamic model is derived"}


def require_size(task: str, robot: Robot) -> None:
    """Refuse (ModelInputError on ``robot``) a robot with more joints than derivation ``task`` accepts."""
    bound = JOINT_BOUNDS[task]
    if robot.dof > bound:
        raise ModelInputError("robot", f"{_WHAT[task]} for at most {bound} joints; "
                                       f"this robot has {robot.dof}")
