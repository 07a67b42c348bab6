"""The Mobile tab's first widget is its "show the mobile robot (hides the arm)" switch (issue 13: the tab showed the
arm until Run; viser 1.1.1 tells the server nothing when a tab is opened, so the tab offers the switch at its top)."""
from __future__ import annotations

import pytest

pytestmark = pytest.mark.ui

_FIRST_LABEL = """() => {
  const labels = [...document.querySelectorAll(".mantine-Paper-root label")].filter(e => e.offsetParent !== null);
  const tabs = [...document.querySelectorAll(".mantine-Paper-root [role=tab]")];
  const below = Math.max(...tabs.map(e => e.getBoundingClientRect().bottom));
  const first = labels.find(e => e.getBoundingClientRect().top >= below);
  return [first.textContent, first.getBoundingClientRect().bottom <= innerHeight];
}"""


def test_the_mobile_tab_starts_with_a_visible_switch_that_hides_the_arm(lab_page, ui):
    page = lab_page
    page.set_viewport_size({"width": 1280, "height": 720})
    ui.open_tab(page, "Mobile")
    page.wait_for_timeout(300)
    label, shown = page.evaluate(_FIRST_LABEL)
    assert label == "Show the mobile robot in 3D (hides the arm)" and shown
    assert page.session.layer("robot").visible and not page.session.layer("mobile").visible
    ui.row(page, "Show the mobile robot").get_by_role("checkbox").click()
    ui.wait_until(lambda: page.session.layer("mobile").visible and not page.session.layer("robot").visible,
                  "the mobile scene shown, the arm set aside")
    ui.row(page, "Show the mobile robot").get_by_role("checkbox").click()
    ui.wait_until(lambda: page.session.layer("robot").visible and not page.session.layer("mobile").visible,
                  "the arm back")
