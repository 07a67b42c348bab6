"""The Redundancy panel (ch. 6–7) in headless Chromium: q̇ by each method as the model gives it, and the
self-motion of the planar 3R (task "planar": x, y of the tool point) with ẋ = 0 and joint-limit avoidance:
playing moves the joints while the tool point stays where it was."""
from __future__ import annotations

import numpy as np
import pytest

from server.models.arm import differential
from server.models.arm.geometric import tool_transform

pytestmark = pytest.mark.ui

START = np.array([0.4, 0.9, 0.7])
GAIN = 40.0                                     # the panel's default gain of joint-limit avoidance


def test_self_motion_moves_the_joints_and_keeps_the_tool_point(lab_page, ui):
    page = lab_page
    ui.open_tab(page, "Robot")
    ui.choose(page, "Preset", "Planar 3R (RRR)")
    ui.wait_until(lambda: page.session.robot.id == "planar_3r", "the planar 3R preset to load")
    page.session.set_q(START)
    ui.open_tab(page, "Redundancy")
    robot = page.session.robot
    qdot0 = differential.secondary_velocity(robot, START, "joint_limits", GAIN, "planar")
    expected = differential.solve_mdi(robot, START, [0.0, 0.0], "pinv", qdot0=qdot0, task="planar").qdot
    assert np.linalg.norm(expected) > 0.1       # the objective does push the joints at START

    # J⁺ is the second row (J⁻¹ is refused: J is 2×3); a row is q̇_1..q̇_3 then ‖q̇‖
    ui.wait_until(lambda: ui.numbers(page, "redundancy-compare").size == 3 * 4, "the rows of J⁺, J⁺_W and J⁺_λ")
    shown = ui.numbers(page, "redundancy-compare").reshape(-1, 4)
    np.testing.assert_allclose(shown[0, :3], expected, atol=1e-4)
    assert "J⁻¹" in page.locator("[data-testid='redundancy-refused']").first.inner_text()

    before = tool_transform(robot, page.session.q)[:3, 3]
    page.get_by_role("button", name="Play the motion").click()
    ui.wait_until(lambda: "Motion played" in page.locator("[data-testid='redundancy-status']").inner_text(),
                  "the motion to be played", timeout=30)
    after = tool_transform(robot, page.session.q)[:3, 3]
    assert np.abs(page.session.q - START).max() > 0.1, "the joints did not move"
    np.testing.assert_allclose(after, before, atol=1e-3)
    assert page.locator(".uplot").count() >= 2   # q̇(t) and ‖q̇(t)‖
