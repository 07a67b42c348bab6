"""Browser test of "export this lab state" (issue 16): the top controls give a link and a code for the robot, q and
a tab. The link, opened in a fresh browser tab, re-opens the same robot, q and tab; the code, pasted into another
browser tab's Robot › Restore a lab state, does the same. (viser 1.1.1 gives the server neither the page's URL nor
the open tab: the page reports its address and opens the tab itself, ``web.page``.)"""
from __future__ import annotations

import numpy as np

PLANAR_2R = "Planar 2R (RR)"


def _export(page, ui, tab_title: str, field: str = "State code") -> str:
    page.get_by_text("Lab state", exact=True).click()            # the folder is closed at first
    ui.choose(page, "Tab to re-open", tab_title)
    page.get_by_role("button", name="Export this lab state").click()
    ui.wait_until(lambda: ui.row(page, "State code").get_by_role("textbox").input_value().startswith("RML1."),
                  "the state code")
    return ui.row(page, field).get_by_role("textbox").input_value()


def _open_tab(page) -> str:
    """The title of the lab tab shown in ``page``."""
    return page.locator("[role=tab][aria-selected=true]").first.text_content().strip()


def _set_planar_2r(page, ui, q_deg: tuple[float, float]) -> None:
    ui.choose(page, "Preset", PLANAR_2R)
    ui.wait_until(lambda: page.session.robot.id == "planar_2r", "the planar 2R preset")
    # the sliders of the 2R replace the default robot's (no q3 any more) before q is typed into them
    ui.wait_until(lambda: page.locator("label", has_text="q3 (°)").count() == 0, "the 2R's sliders")
    ui.open_tab(page, "Geometric")
    ui.type_into(page, "q1 (°)", str(q_deg[0]))
    ui.type_into(page, "q2 (°)", str(q_deg[1]))
    ui.wait_until(lambda: np.allclose(page.session.q, np.radians(q_deg)), "q")


def _open_link(lab, lab_context, ui, link: str):
    """A fresh browser tab opened on ``link``, with ``.session`` its LabSession."""
    before = set(lab.sessions())
    page = lab_context.new_page()
    page.goto(link)
    new_ids = ui.wait_until(lambda: set(lab.sessions()) - before, "the new tab's session")
    page.session = lab.sessions()[max(new_ids)]
    page.get_by_role("tab").first.wait_for(state="visible")
    return page


def test_an_exported_link_reopens_the_robot_q_and_tab_in_a_fresh_browser_tab(lab, lab_context, lab_page, ui):
    page = lab_page
    _set_planar_2r(page, ui, (37.5, -20.0))
    q = page.session.q.copy()
    link = _export(page, ui, "Dynamics", field="Link")
    assert link.startswith(lab.url + "?lab=RML1.")           # the page's own address, as the page reported it
    assert page.locator("[data-testid='state-link']").get_attribute("href") == link
    fresh = _open_link(lab, lab_context, ui, link)
    try:
        ui.wait_until(lambda: fresh.session.robot.id == "planar_2r", "the link's robot")
        np.testing.assert_allclose(fresh.session.q, q, atol=1e-12)
        ui.wait_until(lambda: _open_tab(fresh) == "Dynamics", "the link's tab open")
        # the Dynamics tab's own widgets show (not the Robot tab's), and its sliders read the link's q
        ui.wait_until(lambda: fresh.get_by_text("Joint state q, q̇, q̈").first.is_visible(), "the Dynamics tab")
        assert not fresh.locator("label", has_text="Preset").first.is_visible()
        assert page.session.robot.id == "planar_2r" and fresh.session is not page.session
    finally:
        fresh.close()


def test_a_damaged_link_opens_the_lab_as_usual_and_says_why(lab, lab_context, ui):
    fresh = _open_link(lab, lab_context, ui, lab.url + "?lab=RML1.not-a-code")
    try:
        ui.wait_until(lambda: fresh.get_by_text("This lab link was not opened").first.is_visible(), "the refusal")
        assert fresh.get_by_text("this code is damaged (copy it whole)").first.is_visible()
        assert fresh.session.robot.id == "puma560" and fresh.session.page_url.endswith("?lab=RML1.not-a-code")
        assert _open_tab(fresh) == "Robot"
    finally:
        fresh.close()


def _restore(page, ui, code: str) -> None:
    ui.open_tab(page, "Robot")
    box = ui.row(page, "Code to restore").get_by_role("textbox")
    box.scroll_into_view_if_needed()
    box.fill(code)
    box.press("Enter")
    page.get_by_role("button", name="Restore", exact=True).click()


def test_an_exported_code_reopens_the_robot_q_and_tab(lab_page, second_lab_page, ui):
    page, other = lab_page, second_lab_page
    _set_planar_2r(page, ui, (37.5, -20.0))
    q = page.session.q.copy()
    code = _export(page, ui, "Dynamics")
    assert other.session.robot.id != "planar_2r"
    _restore(other, ui, code)
    ui.wait_until(lambda: other.session.robot.id == "planar_2r", "the restored robot")
    np.testing.assert_allclose(other.session.q, q, atol=1e-12)
    status = other.locator("[data-testid='robot-restore-status']")
    ui.wait_until(lambda: "Dynamics" in (status.text_content() or ""), "the tab to open named")
    assert other.session.restored_tab == "dynamics"
    ui.wait_until(lambda: _open_tab(other) == "Dynamics", "the code's tab open")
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
