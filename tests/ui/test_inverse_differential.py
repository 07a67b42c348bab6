"""The Inverse and Differential panels in headless Chromium (default robot: Puma 560)."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from server.models.arm import differential, inverse_geometric
from server.models.arm.geometric import tool_transform
from server.models.core import spatial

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
    assert "∞" in page.locator("[data-testid='differential-indices']").inner_text()   # κ = ∞, not a number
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


def test_a_typed_orientation_in_degrees_is_reached_and_the_gizmo_shows_on_solve(lab_page, ui):
    page = lab_page
    robot = page.session.robot
    assert not page.session.layer("inverse").visible and not page.session.layer("differential").visible
    goal = tool_transform(robot, np.array([0.4, -0.5, 0.6, 0.3, 0.8, -0.2]))
    p = np.round(goal[:3, 3], 3)
    angles = np.round(np.degrees(spatial.matrix_to("bryant", goal[:3, :3]).value), 3)
    ui.open_tab(page, "Inverse")
    ui.choose(page, "Orientation as", "Bryant (λ, μ, ν)")
    ui.wait_until(lambda: "degrees" in page.locator("label", has_text="Target orientation").first.inner_text(),
                  "the label to say the angles are in degrees")
    boxes = ui.row(page, "Target position").get_by_role("textbox")
    for k in range(3):
        boxes.nth(k).fill(f"{p[k]:.3f}")
        boxes.nth(k).press("Enter")
    ui.type_into(page, "Target orientation", ", ".join(f"{a:.3f}" for a in angles))
    page.get_by_role("button", name="Solve").click()
    typed = spatial.to_matrix("bryant", np.radians(angles))
    ui.wait_until(lambda: np.allclose(tool_transform(robot, page.session.q)[:3, :3], typed, atol=1e-6) and
                  np.allclose(tool_transform(robot, page.session.q)[:3, 3], p, atol=1e-6), "the typed pose")
    assert page.session.layer("inverse").visible       # Solve shows the gizmo; the other tabs' view stays clear
    ui.wait_until(lambda: np.allclose(ui.numbers(page, "inverse-reached-orientation"), angles, atol=2e-3),
                  "the reached orientation shown in degrees")
    counts = page.locator("[data-testid='inverse-solution']").inner_text()
    if "within_limits" in {f.name for f in dataclasses.fields(inverse_geometric.IKResult)}:
        assert "within the joint limits" in counts and "outside" in counts


def test_the_jacobian_cells_match_the_model_in_r0_in_rk_and_analytic(lab_page, ui):
    page = lab_page
    robot, q = page.session.robot, np.array([0.3, -0.6, 0.4, 0.5, 0.7, -0.4])
    page.session.set_q(q)
    ui.open_tab(page, "Differential")
    task = differential.default_task(robot)
    world = differential.jacobian_report(robot, q, task=task).J
    ui.wait_until(lambda: np.allclose(ui.numbers(page, "differential-J"), world.ravel(), atol=6e-5), "J in R_0")
    ui.choose(page, "Axes of J", "R_3")
    in_r3 = differential.jacobian_report(robot, q, frame=3, task=task).J
    assert not np.allclose(in_r3, world, atol=1e-3)
    ui.wait_until(lambda: np.allclose(ui.numbers(page, "differential-J"), in_r3.ravel(), atol=6e-5), "J in R_3")
    assert page.session.layer("differential").visible     # a choice in the tab shows the ellipsoids
    ui.choose(page, "Jacobian", "analytic J_a (position, orientation rates)")
    J_a = differential.analytic_jacobian(robot, q, "rpy").J
    ui.wait_until(lambda: np.allclose(ui.numbers(page, "differential-J"), J_a.ravel(), atol=6e-5), "J_a (rpy)")
    block = page.locator("[data-testid='differential-J']").first
    container = block.locator("xpath=..")
    assert container.evaluate("e => getComputedStyle(e).overflowX") == "auto"   # a wide J scrolls, not clipped
