"""The Inverse and Differential panels in headless Chromium (default robot: Puma 560)."""
from __future__ import annotations

import numpy as np
import pytest

from server.models.arm.geometric import tool_transform

pytestmark = pytest.mark.ui


def test_typing_a_target_moves_the_robot_and_the_shown_pose(lab_page, ui):
    page = lab_page
    ui.open_tab(page, "Inverse")
    start = tool_transform(page.session.robot, page.session.q)[:3, 3]
    boxes = ui.row(page, "Target position").get_by_role("textbox")
    goal = start + np.array([0.05, -0.04, 0.03])
    for k in range(3):
        boxes.nth(k).fill(f"{goal[k]:.3f}")
        boxes.nth(k).press("Enter")
    page.get_by_role("button", name="Solve").click()
    ui.wait_until(lambda: np.allclose(tool_transform(page.session.robot, page.session.q)[:3, 3],
                                      np.round(goal, 3), atol=1e-6), "the robot to reach the typed target")
    page.locator("[data-testid='inverse-solution']").wait_for(timeout=10_000)
    assert "solution 1 of" in page.locator("[data-testid='inverse-solution']").inner_text()
    first = page.session.q.copy()
    page.get_by_role("button", name="Next solution").click()
    ui.wait_until(lambda: not np.allclose(page.session.q, first), "the next analytic solution")
    ui.wait_until(lambda: "solution 2 of" in page.locator("[data-testid='inverse-solution']").inner_text(),
                  "the panel to say solution 2 of N")
    np.testing.assert_allclose(tool_transform(page.session.robot, page.session.q)[:3, 3], np.round(goal, 3), atol=1e-6)
    ui.open_tab(page, "Geometric")
    ui.wait_until(lambda: np.allclose(ui.numbers(page, "geometric-position"), np.round(goal, 3), atol=1e-4),
                  "the Geometric panel to show the new tool position")


def test_out_of_reach_target_is_reported(lab_page, ui):
    page = lab_page
    ui.open_tab(page, "Inverse")
    boxes = ui.row(page, "Target position").get_by_role("textbox")
    boxes.nth(0).fill("5.0")
    boxes.nth(0).press("Enter")
    page.get_by_role("button", name="Solve").click()
    ui.wait_until(lambda: "out of reach" in page.locator("[data-testid='inverse-status']").inner_text(),
                  "the out-of-reach message")


def test_ellipsoid_radii_follow_the_joints_and_the_singularity_warning(lab_page, ui):
    page = lab_page
    ui.open_tab(page, "Geometric")
    page.get_by_role("button", name="q = 0").click()          # Puma 560 at q = 0: wrist singular (q5 = 0)
    ui.open_tab(page, "Differential")
    ui.wait_until(lambda: page.locator("[data-testid='differential-singular']").count() > 0,
                  "the singularity warning at q = 0")
    before = ui.numbers(page, "differential-radii")
    png = ui.rendered_canvas(page)
    assert ui.png_std(png) > 8.0
    page.session.set_q(np.array([0.3, -0.6, 0.4, 0.5, 0.7, -0.4]))
    ui.wait_until(lambda: not np.allclose(ui.numbers(page, "differential-radii"), before, atol=1e-4),
                  "the ellipsoid radii to change")
    ui.wait_until(lambda: page.locator("[data-testid='differential-singular']").count() == 0,
                  "the warning to disappear away from the singularity")
    boxes = ui.row(page, "Force f").get_by_role("textbox")
    boxes.nth(2).fill("10")
    boxes.nth(2).press("Enter")
    ui.wait_until(lambda: np.abs(ui.numbers(page, "differential-tau")).max() > 0.1, "τ = JᵀF for f_z = 10 N")
