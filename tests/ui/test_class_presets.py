"""Every preset of the course loads in the Robot tab and every tab then shows its joints (issue 13); a robot
that cannot be shown leaves the tab on the previous robot, whole, with the reason shown."""
from __future__ import annotations

import numpy as np
import pytest

from server.models.presets import list_presets

pytestmark = pytest.mark.ui

PRESETS = [(p["id"], f"{p['name']} ({p['joints']})", p["dof"]) for p in list_presets()]
_SLIDER = r"q\d+ \((°|m)\)"


def _robot_nodes(session) -> set[str]:
    """The scene nodes of the arm's drawing (server side: what the browser was told to draw)."""
    return {name.split("/")[2] for name in session.client.scene._handle_from_node_name if name.startswith("/robot/arm")}


def _shows_joints(page, ui, n: int) -> None:
    ui.open_tab(page, "Geometric")
    ui.wait_until(lambda: len(ui.visible_labels(page, _SLIDER)) == n, f"{n} sliders in the Geometric tab")
    assert ui.visible_labels(page, _SLIDER) == [f"q{i} ({'m' if s else '°'})" for i, s in
                                                  enumerate(page.session.robot.sigma, start=1)]
    title = page.locator("[data-testid='geometric-T0n'] div").first.text_content()
    assert title == f"T_{{0,{n}}}"
    assert ui.numbers(page, "geometric-T0n").size == 16
    ui.open_tab(page, "Dynamics")
    ui.wait_until(lambda: len(ui.visible_labels(page, _SLIDER)) == n, f"{n} sliders in the Dynamics tab")
    ui.open_tab(page, "Trajectory")
    start = ui.row(page, "q start").get_by_role("textbox")
    ui.wait_until(lambda: len(start.input_value().split(",")) == n, f"{n} values of q start")


@pytest.mark.parametrize("preset_id, option, n", PRESETS, ids=[p[0] for p in PRESETS])
def test_every_preset_loads_and_every_tab_shows_its_joints(lab_page, ui, preset_id, option, n):
    page = lab_page
    ui.wait_until(lambda: page.session.robot.id == "puma560", "the default robot")
    if preset_id == "puma560":                       # load another robot first, so that the Puma is a change
        ui.open_tab(page, "Robot")
        ui.choose(page, "Preset", "Planar 2R (RR)")
        ui.wait_until(lambda: page.session.robot.id == "planar_2r", "the planar 2R")
    ui.open_tab(page, "Robot")
    ui.choose(page, "Preset", option)
    ui.wait_until(lambda: page.session.robot.id == preset_id, f"the {preset_id} preset")
    ui.wait_until(lambda: page.session.drawing.robot is page.session.robot, "the new robot drawn")
    assert page.locator("[data-testid='robot-status']").count() == 0     # no error shown
    info = page.locator("[data-testid='robot-info']")
    ui.wait_until(lambda: f"{n} joints" in info.text_content(), "the joint count in the Robot tab")
    with page.session.lock:                          # the drawing is complete once the change is
        assert page.session.drawing.robot is page.session.robot
        assert len(_robot_nodes(page.session)) == 1, "one drawing of the arm, no stray pieces"
    _shows_joints(page, ui, n)


def test_a_robot_that_cannot_be_drawn_leaves_the_previous_robot_whole(lab_page, ui, monkeypatch):
    import web.app

    page = lab_page
    ui.wait_until(lambda: page.session.robot.id == "puma560", "the default robot")
    puma, q = page.session.robot, page.session.q.copy()
    drawing = web.app.RobotDrawing

    def fails_for_the_3r(scene, prefix, robot, *args, **kwargs):
        if robot.id == "planar_3r":
            drawing(scene, prefix, robot, *args, **kwargs)      # draws part of it, as a real failure would
            raise ValueError("no drawing for this robot")
        return drawing(scene, prefix, robot, *args, **kwargs)

    monkeypatch.setattr(web.app, "RobotDrawing", fails_for_the_3r)
    ui.open_tab(page, "Robot")
    ui.choose(page, "Preset", "Planar 3R (RRR)")
    status = page.locator("[data-testid='robot-status']")
    ui.wait_until(lambda: status.count() and "no drawing for this robot" in status.text_content(), "the reason")
    assert page.session.robot is puma and np.array_equal(page.session.q, q)
    with page.session.lock:
        assert page.session.drawing.robot is puma and len(_robot_nodes(page.session)) == 1
    assert ui.row(page, "Preset").get_by_role("combobox").input_value() == "Puma 560 (RRRRRR)"
    ui.wait_until(lambda: "6 joints" in page.locator("[data-testid='robot-info']").text_content(), "the Puma")
    _shows_joints(page, ui, 6)
