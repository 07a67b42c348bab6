"""Panel Trajectory (chapter 8): joint-space profiles (with an imposed t_f and via points) and Cartesian paths
(with segment speeds V_k and a blend distance d_1), plotted and played on the robot.

``panel`` holds the widgets and their wiring; ``law`` turns the typed fields into the models' arguments.
"""
from web.panels.trajectory.panel import AXIS_COLORS, TrajectoryPanel, TrajectoryView, build

__all__ = ["AXIS_COLORS", "TrajectoryPanel", "TrajectoryView", "build"]
