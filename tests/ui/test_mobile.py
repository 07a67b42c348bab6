"""The Mobile panel in headless Chromium: choosing a controller and pressing Run computes the run with
server.models.mobile, draws the reference and the traced path on the ground and moves the robot along it."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest

pytestmark = pytest.mark.ui


def _moved_and_finished(page):
    view = page.session.mobile_view
    sim = view.sim
    if sim is None or view.playing or view.frame != len(sim.t) - 1:
        return None
    return view


def test_choosing_a_controller_and_pressing_run_draws_the_path_and_moves_the_robot(lab_page, ui):
    page = lab_page
    ui.open_tab(page, "Mobile")
    before = ui.rendered_canvas(page)
    ui.choose(page, "Law", "Pure pursuit")
    ui.choose(page, "Reference", "waypoints")
    ui.type_into(page, "Waypoints", "0, -1; 2, -1; 2, 1; 0, 1.5")
    ui.type_into(page, "Duration", "25")
    page.get_by_role("button", name="Run").click()

    ui.wait_until(lambda: (v := page.session.mobile_view).sim is not None and v.frame > 0, "the run to start")
    first = np.array(page.session.mobile_view.drawing.robot.root.position)
    view = ui.wait_until(lambda: _moved_and_finished(page), "the replay to reach the end", timeout=60)
    sim = view.sim
    # the robot drawn where the model's last state is, near the last waypoint, after having moved
    root = view.drawing.robot.root
    np.testing.assert_allclose(root.position[:2], sim.states[-1, :2], atol=1e-9)
    assert np.linalg.norm(sim.states[-1, :2] - [0.0, 1.5]) <= sim.tolerance["distance_to_goal"]
    assert np.linalg.norm(np.array(root.position) - first) > 1.0
    assert sim.converged
    # the mobile scene is shown, the arm set aside, the status says so
    assert page.session.layer("mobile").visible and not page.session.layer("robot").visible
    assert "within tolerance" in page.locator("[data-testid='mobile-status']").first.inner_text()

    def changed():
        png = ui.canvas_png(page)
        return png if ui.png_difference(png, before) > 1.0 else None

    after = ui.wait_until(changed, "the canvas to show the path and the robot")
    assert ui.png_std(after) > 8.0


def test_car_path_following_respects_phi_max(lab_page, ui):
    page = lab_page
    ui.open_tab(page, "Mobile")
    ui.choose(page, re.compile(r"^Robot$"), "Car-like")   # not the "show the mobile robot" box above it
    ui.wait_until(lambda: page.session.mobile_view.vehicle.model == "car", "the car")
    ui.choose(page, "Reference", "line")
    ui.type_into(page, "Duration", "15")
    page.get_by_role("button", name="Run").click()
    view = ui.wait_until(lambda: _moved_and_finished(page), "the replay to reach the end", timeout=60)
    assert np.abs(view.sim.states[:, 3]).max() <= view.vehicle.phi_max + 1e-15
    assert view.sim.converged
    vehicle = view.vehicle                               # the shown r_min is L / tan φ_max of the model
    assert f"{vehicle.L / math.tan(vehicle.phi_max):.3g} m" in page.get_by_text("r_min").first.inner_text()


def _ground_hit(position, look_at) -> np.ndarray:
    """Where the camera's axis (the ray through the canvas centre) meets the ground z = 0."""
    o, a = np.asarray(position, dtype=float), np.asarray(look_at, dtype=float)
    return (o + (-o[2] / (a[2] - o[2])) * (a - o))[:2]


def test_clicking_the_ground_adds_the_waypoint_under_the_pointer(lab_page, ui):
    page = lab_page
    ui.open_tab(page, "Mobile")
    ui.choose(page, "Reference", "waypoints")
    ui.type_into(page, "Waypoints", "")
    ui.row(page, "Click the ground").get_by_role("checkbox").click()
    ui.wait_until(lambda: page.session.mobile_view.click_callback is not None, "the click mode")
    ui.rendered_canvas(page)
    camera = page.session.client.camera
    expected = _ground_hit(camera.position, camera.look_at)
    box = page.locator("canvas[data-engine]").first.bounding_box()     # the three.js view, the whole window
    page.mouse.click(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    box_text = ui.row(page, "Waypoints").get_by_role("textbox")
    ui.wait_until(lambda: box_text.input_value().strip() != "", "the clicked waypoint in the list")
    point = np.array([float(v) for v in box_text.input_value().split(",")])
    np.testing.assert_allclose(point, expected, atol=0.03)    # the list keeps 2 decimals (m)
