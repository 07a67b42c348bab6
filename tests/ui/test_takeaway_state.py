"""Browser test of "export this lab state" (issue 16): the top controls give a code for the robot, q and a tab;
pasted into another browser tab's Robot › Restore a lab state, it re-opens the same robot and q and names the tab.
(viser 1.1.1 gives the server neither the page's URL nor the open tab: a code, not a link.)"""
from __future__ import annotations

import numpy as np

PLANAR_2R = "Planar 2R (RR)"


def _export(page, ui, tab_title: str) -> str:
    page.get_by_text("Lab state", exact=True).click()            # the folder is closed at first
    ui.choose(page, "Tab to re-open", tab_title)
    page.get_by_role("button", name="Export this lab state").click()
    box = ui.row(page, "State code").get_by_role("textbox")
    return ui.wait_until(lambda: box.input_value().startswith("RML1.") and box.input_value(), "the state code")


def _restore(page, ui, code: str) -> None:
    ui.open_tab(page, "Robot")
    box = ui.row(page, "Code to restore").get_by_role("textbox")
    box.scroll_into_view_if_needed()
    box.fill(code)
    box.press("Enter")
    page.get_by_role("button", name="Restore", exact=True).click()


def test_an_exported_state_reopens_the_robot_q_and_names_the_tab(lab_page, second_lab_page, ui):
    page, other = lab_page, second_lab_page
    ui.choose(page, "Preset", PLANAR_2R)
    ui.wait_until(lambda: page.session.robot.id == "planar_2r", "the planar 2R preset")
    # the sliders of the 2R replace the default robot's (no q3 any more) before q is typed into them
    ui.wait_until(lambda: page.locator("label", has_text="q3 (°)").count() == 0, "the 2R's sliders")
    ui.open_tab(page, "Geometric")
    ui.type_into(page, "q1 (°)", "37.5")
    ui.type_into(page, "q2 (°)", "-20")
    ui.wait_until(lambda: np.allclose(page.session.q, np.radians([37.5, -20])), "q")
    q = page.session.q.copy()
    code = _export(page, ui, "Dynamics")
    assert other.session.robot.id != "planar_2r"
    _restore(other, ui, code)
    ui.wait_until(lambda: other.session.robot.id == "planar_2r", "the restored robot")
    np.testing.assert_allclose(other.session.q, q, atol=1e-12)
    status = other.locator("[data-testid='robot-restore-status']")
    ui.wait_until(lambda: "Dynamics" in (status.text_content() or ""), "the tab to open named")
    assert other.session.restored_tab == "dynamics"
    # the restored q shows in the other tab's sliders
    ui.open_tab(other, "Geometric")
    ui.wait_until(lambda: abs(float(ui.row(other, "q1 (°)").get_by_role("textbox").input_value()) - 37.5) < 1e-6,
                  "q1 in the slider")


def test_a_damaged_code_is_refused_and_changes_nothing(lab_page, ui):
    page, session = lab_page, lab_page.session
    robot, q = session.robot, session.q.copy()
    _restore(page, ui, "RML1.not-a-code")
    status = page.locator("[data-testid='robot-restore-status']")
    ui.wait_until(lambda: "damaged" in (status.text_content() or ""), "the reason")
    assert session.robot is robot and np.array_equal(session.q, q)
