"""The workspace (ch. 1 §1.1.7) against the course's figures and hand-derived envelopes."""
from __future__ import annotations

import math

import numpy as np
import pytest

from server.models.arm.differential import manipulability
from server.models.arm.geometric import forward
from server.models.arm.workspace import has_spherical_wrist, point_frame, workspace
from server.models.core.errors import ModelInputError
from server.models.core.limits import MAX_WORKSPACE_SAMPLES
from server.models.presets import load_preset
from server.models.robot import robot_from_dict

#: The TX2-60 datasheet printed in ch. 1 §1.3 ("Enveloppe de travail"), mm.
TX2_60_R_M = 600.0      # "Rayon maxi entre axes 1 et 5 (R. M)"
TX2_60_AXES_1_6 = 670.0  # "Rayon (entre les axes 1 et 6)"


def planar_2r(a1: float, a2: float) -> object:
    """A planar 2R with links a1, a2 and joint limits wider than a turn (every relative angle reachable)."""
    return robot_from_dict({"name": "2R", "joints": [
        {"sigma": 0, "a": 0.0, "alpha": 0.0, "r": 0.0, "theta": 0.0, "q_min": -4.0, "q_max": 4.0},
        {"sigma": 0, "a": a1, "alpha": 0.0, "r": 0.0, "theta": 0.0, "q_min": -4.0, "q_max": 4.0}],
        "tool": {"xyz": [a2, 0, 0], "rpy": [0, 0, 0]}})


@pytest.mark.parametrize("a1,a2", [(0.4, 0.3), (0.2, 0.5), (1.0, 1.0)])
def test_planar_2r_sweeps_the_annulus_between_the_difference_and_the_sum(a1, a2):
    ws = workspace(planar_2r(a1, a2), "tool", samples=200, seed=3, section=True)
    assert ws.reach.max_radius == pytest.approx(a1 + a2, abs=1e-7)
    assert ws.reach.min_radius == pytest.approx(abs(a1 - a2), abs=1e-6)
    assert ws.reach.max_height == ws.reach.min_height == 0.0
    rho = np.hypot(ws.points[:, 0], ws.points[:, 1])
    assert rho.min() >= abs(a1 - a2) - 1e-12 and rho.max() <= a1 + a2 + 1e-12    # every sample in the annulus
    np.testing.assert_allclose(ws.points[:, 2], 0.0, atol=1e-15)
    # the configuration stated for each figure does reach it (by the forward model)
    for name, value in (("max_radius", a1 + a2), ("min_radius", abs(a1 - a2))):
        p = forward(ws_robot := planar_2r(a1, a2), ws.extremes[name]).T[:3, 3]
        assert math.hypot(p[0], p[1]) == pytest.approx(value, abs=1e-6), ws_robot.name
    assert ws.sections is not None and ws.sections[0].points.shape == (200, 2)


def test_the_figures_come_from_the_optimisation_not_only_from_the_cloud():
    ws = workspace(load_preset("planar_2r"), "tool", samples=20, seed=1)
    rho = np.hypot(ws.points[:, 0], ws.points[:, 1])
    assert rho.max() < 0.7 - 1e-4 and rho.min() > 0.1 + 1e-4                   # 20 samples fall short...
    assert ws.reach.max_radius == pytest.approx(0.7, abs=1e-7)                  # ...the refinement does not
    assert ws.reach.min_radius == pytest.approx(0.1, abs=1e-7)


def test_a_joint_range_narrower_than_a_turn_shrinks_the_annulus():
    # q2 ∈ [−π/2, π/2]: the closest the tool comes is at q2 = ±π/2, ρ = √(a1² + a2²) (hand-derived)
    robot = robot_from_dict({"name": "2R", "joints": [
        {"sigma": 0, "a": 0.0, "alpha": 0.0, "r": 0.0, "theta": 0.0},
        {"sigma": 0, "a": 0.4, "alpha": 0.0, "r": 0.0, "theta": 0.0, "q_min": -math.pi / 2, "q_max": math.pi / 2}],
        "tool": {"xyz": [0.3, 0, 0], "rpy": [0, 0, 0]}})
    assert workspace(robot, "tool", samples=300).reach.min_radius == pytest.approx(0.5, abs=1e-7)


def test_tx2_60_wrist_centre_reaches_the_datasheet_radius():
    robot = load_preset("tx2_60")
    ws = workspace(robot, "wrist", samples=2000, seed=0)
    # R.M of the course's table, to the millimetre...
    assert abs(ws.reach.max_radius * 1000 - TX2_60_R_M) < 1.0
    # ...and exactly the stretched arm a_2 + r_4 = 0.6 m beside the shoulder offset r_3 = 0.02 m
    assert ws.reach.max_radius == pytest.approx(math.hypot(0.29 + 0.31, 0.02), abs=1e-7)
    # upright: shoulder height 0.375 m + 0.6 m; lowest: arm at its q_2 limit (127.5° from upright, 2.2253 rad in
    # the preset), forearm straight down
    assert ws.reach.max_height == pytest.approx(0.375 + 0.6, abs=1e-7)
    assert robot.q_upper[1] == pytest.approx(math.radians(127.5), abs=1e-5)
    assert ws.reach.min_height == pytest.approx(0.375 + 0.29 * math.cos(robot.q_upper[1]) - 0.31, abs=1e-7)
    assert ws.reach.min_radius == pytest.approx(0.02, abs=1e-6)   # over the shoulder, the r_3 offset remains
    # the wrist centre is O_5 and does not depend on q_4, q_5, q_6
    q = ws.extremes["max_radius"]
    q_other = np.concatenate([q[:3], [1.0, -0.7, 2.0]])
    np.testing.assert_allclose(forward(robot, q).frames[4][:3, 3], forward(robot, q_other).frames[4][:3, 3],
                               atol=1e-12)


def test_tx2_60_flange_radius_between_axes_1_and_6():
    ws = workspace(load_preset("tx2_60"), "tool", samples=1000)
    assert abs(ws.reach.max_radius * 1000 - TX2_60_AXES_1_6) < 1.0


def test_manipulability_per_point_is_the_models_w():
    robot = load_preset("tx2_60")
    ws = workspace(robot, "tool", samples=30, seed=5)
    Q = np.random.default_rng(5).uniform(robot.q_lower, robot.q_upper, size=(30, 6))   # the same draws
    np.testing.assert_allclose(ws.manipulability, [manipulability(robot, q) for q in Q], rtol=1e-9, atol=1e-14)
    np.testing.assert_allclose(ws.points, [forward(robot, q).T[:3, 3] for q in Q], atol=1e-12)


def test_frame_index_points_and_the_seed():
    robot = load_preset("puma560")
    ws = workspace(robot, 3, samples=50, seed=9)
    Q = np.random.default_rng(9).uniform(robot.q_lower, robot.q_upper, size=(50, 6))
    np.testing.assert_allclose(ws.points, [forward(robot, q).frames[2][:3, 3] for q in Q], atol=1e-12)
    assert ws.frame == 3 and ws.point == "3"
    np.testing.assert_array_equal(workspace(robot, 3, samples=50, seed=9).points, ws.points)
    assert not np.array_equal(workspace(robot, 3, samples=50, seed=10).points, ws.points)
    assert point_frame(robot, "tool") == 7 and point_frame(robot, "wrist") == 5


def test_a_robot_without_spherical_wrist_and_bad_inputs_are_refused():
    assert has_spherical_wrist(load_preset("puma560")) and has_spherical_wrist(load_preset("tx2_60"))
    for name in ("planar_2r", "ur5", "scara"):
        assert not has_spherical_wrist(load_preset(name))
        with pytest.raises(ModelInputError, match="spherical wrist") as info:
            workspace(load_preset(name), "wrist", samples=10)
        assert info.value.field == "point"
    with pytest.raises(ModelInputError, match="frame index"):
        workspace(load_preset("planar_2r"), 4, samples=10)
    with pytest.raises(ModelInputError, match=str(MAX_WORKSPACE_SAMPLES)):
        workspace(load_preset("planar_2r"), samples=MAX_WORKSPACE_SAMPLES + 1)
    with pytest.raises(ModelInputError):
        workspace(load_preset("planar_2r"), seed=-1)
