"""The page tells the lab which tab it shows (issue 15, "the lab's wire"): a slider move refreshes the open tab's
numbers only, and a tab opened later shows the numbers at the current q (the models' figures, read on the page)."""
from __future__ import annotations

import numpy as np

from server.models.arm import dynamics
from server.models.arm.geometric import tool_transform

SHOWN = 5.1e-4   # the Dynamics tab prints 3 decimals for robots of more than 4 joints


def test_a_tab_opened_after_a_slider_move_shows_the_numbers_at_the_new_q(lab_page, ui):
    page, session = lab_page, lab_page.session
    ui.wait_until(lambda: session.open_tab == "robot", "the page's report of its open tab")
    ui.open_tab(page, "Geometric")
    ui.wait_until(lambda: session.open_tab == "geometric", "the Geometric tab reported open")
    ui.type_into(page, "q1 (°)", "40")
    ui.type_into(page, "q2 (°)", "-25")
    ui.wait_until(lambda: np.allclose(session.q[:2], np.radians([40, -25])), "q")
    ui.open_tab(page, "Dynamics")
    ui.wait_until(lambda: session.open_tab == "dynamics", "the Dynamics tab reported open")
    n = session.robot.dof
    expected = dynamics.inverse_dynamics(session.robot, session.q, np.zeros(n), np.zeros(n))
    ui.wait_until(lambda: np.allclose(ui.numbers(page, "dynamics-tau"), expected, atol=SHOWN), "τ at the new q")
    # a move from the Dynamics tab's own sliders, then back to Geometric: its position is the tool's at that q
    rows = page.locator("div.mantine-Flex-root").filter(has=page.locator("label", has_text="q3 (°)")).all()
    box = next(row for row in rows if row.is_visible()).get_by_role("textbox")    # the Dynamics tab's q3
    box.fill("15")
    box.press("Enter")
    ui.wait_until(lambda: abs(session.q[2] - np.radians(15)) < 1e-9, "q3")
    ui.open_tab(page, "Geometric")
    position = tool_transform(session.robot, session.q)[:3, 3]
    ui.wait_until(lambda: np.allclose(ui.numbers(page, "geometric-position"), position, atol=1e-4),
                  "the tool position at the new q")
    # the French tabs are reported too, by their French titles
    ui.choose(page, "Language", "Français")
    ui.wait_until(lambda: page.get_by_role("tab", name="Dynamique").count() > 0, "the French GUI")
    ui.open_tab(page, "Dynamique")
    ui.wait_until(lambda: session.open_tab == "dynamics", "the Dynamique tab reported open")
