"""Wheeled mobile robots (chapter 10): kinematic models, nonholonomic constraints and controllability,
reference paths, feedback laws and fixed-step simulation. See each submodule's docstring for the derivations."""
from server.models.mobile.control import (
                                          KINDS,
                                          Controller,
                                          PathFollowing,
                                          Posture,
                                          PurePursuit,
                                          Tracking,
                                          make_controller,
)
from server.models.mobile.controllability import BROCKETT, MODELS, Controllability, bracket, controllability
from server.models.mobile.kinematics import (
                                          Car,
                                          H_inverse,
                                          H_matrix,
                                          Kinematics,
                                          Unicycle,
                                          Vehicle,
                                          WheelCommands,
                                          body_input,
                                          check_state,
                                          kinematics,
                                          make_vehicle,
                                          point_position,
                                          steerable_wheel_commands,
                                          wrap_angle,
)
from server.models.mobile.paths import Circle, Line, Polyline, figure_eight, make_path, sample_path
from server.models.mobile.simulation import Simulation, simulate, simulate_spec, step_count

__all__ = [
    "BROCKETT", "KINDS", "MODELS", "Car", "Circle", "Controllability", "Controller", "H_inverse", "H_matrix", "Kinematics", "Line",
    "PathFollowing", "Polyline", "Posture", "PurePursuit", "Simulation", "Tracking", "Unicycle", "Vehicle",
    "WheelCommands", "body_input", "bracket", "check_state", "kinematics", "controllability", "figure_eight", "make_controller", "make_path",
    "make_vehicle", "point_position", "sample_path", "simulate", "simulate_spec", "step_count", "steerable_wheel_commands",
    "wrap_angle",
]
