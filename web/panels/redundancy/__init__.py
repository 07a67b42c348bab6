"""Panel Redundancy (ch. 6.1–6.2 and 7): the inverse differential model q̇ = K·ẋ and the redundancy term.

The student types ẋ (the rows of a task of ``differential.TASKS``, world axes) and sees q̇ by J⁻¹, J⁺, the
weighted J⁺_W and the damped J⁺_λ side by side, with ‖q̇‖, and the null-space term (I − J⁺J)·q̇_0 of a
secondary objective (joint-limit avoidance −∇H, manipulability ∇w, or a typed q̇_0). "Play" moves the robot
by the chosen method for a few seconds: with ẋ = 0 on a redundant arm (the planar 3R for the task "planar",
the Panda) the joints move and the tool stays still (self-motion); q̇(t) and ‖q̇(t)‖ are plotted.
Every number comes from ``server.models.arm.differential`` (``solve_mdi``, ``secondary_velocity``) and the
played motion from ``server.models.arm.resolved_rate``.

Modules: ``table`` (the texts of model results), ``panel`` (the wiring, ``build``).
"""
from web.panels.redundancy.panel import build

__all__ = ["build"]
