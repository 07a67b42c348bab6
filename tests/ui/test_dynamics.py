"""The Dynamics panel in headless Chromium: τ follows q̇, and Simulate moves the robot.

The default robot (PUMA 560, with inertial parameters) is used as loaded; the shown numbers are checked
against ``server.models.arm.dynamics`` at the session's state.
"""
from __future__ import annotations

import numpy as np
import pytest

from server.models.arm import dynamics

pytestmark = pytest.mark.ui
SHOWN = 5.1e-4  # the panel prints 3 decimals for robots of more than 4 joints


def open_dynamics(page, ui) -> None:
    ui.open_tab(page, "Dynamics")
    page.locator("[data-testid='dynamics-tau']").first.wait_for(state="visible")


def test_torques_shown_change_when_qd_changes(lab_page, ui):
    open_dynamics(lab_page, ui)
    session = lab_page.session
    n = session.robot.dof
    at_rest = ui.numbers(lab_page, "dynamics-tau")
    expected = dynamics.inverse_dynamics(session.robot, session.q, np.zeros(n), np.zeros(n))
    np.testing.assert_allclose(at_rest, expected, atol=SHOWN)

    box = ui.row(lab_page, "q̇1, q̈1").get_by_role("textbox").first
    box.fill("2")
    box.press("Enter")
    qd = np.zeros(n)
    qd[0] = 2.0
    moving = dynamics.inverse_dynamics(session.robot, session.q, qd, np.zeros(n))
    assert np.abs(moving - expected).max() > 1e-2          # q̇1 = 2 rad/s changes τ (C q̇ + friction)
    ui.wait_until(lambda: np.allclose(ui.numbers(lab_page, "dynamics-tau"), moving, atol=SHOWN),
                  "τ with q̇1 = 2 rad/s")
    parts = ui.numbers(lab_page, "dynamics-parts").reshape(4, n)
    terms = dynamics.dynamic_terms(session.robot, session.q, qd, np.zeros(n))
    np.testing.assert_allclose(parts[1], terms.coriolis, atol=SHOWN)
    assert np.abs(parts[1]).max() > 1e-3                    # the Coriolis/centrifugal row is not empty


def test_simulate_moves_the_robot(lab_page, ui):
    open_dynamics(lab_page, ui)
    session = lab_page.session
    q_start = session.q.copy()
    before = ui.rendered_canvas(lab_page)
    lab_page.get_by_role("button", name="Simulate").click()
    status = lab_page.locator("[data-testid='dynamics-sim-status']")
    status.wait_for(state="visible")
    assert "samples" in status.text_content()
    ui.wait_until(lambda: np.abs(session.q - q_start).max() > 0.05, "the robot to fall (q changes)")

    def moved() -> bytes | None:
        png = ui.canvas_png(lab_page)
        return png if ui.png_difference(png, before) > 0.5 else None

    ui.wait_until(moved, "the canvas to show the falling robot")
    assert lab_page.get_by_text("Energy E = K + V, K, V (J)").first.is_visible()


def test_a_language_switch_ends_the_running_replay(lab_page, ui):
    # the rebuilt panel's Stop cannot reach the replay thread of the old GUI: the rebuild itself must end it
    open_dynamics(lab_page, ui)
    session = lab_page.session
    ui.type_into(lab_page, "Duration (s)", "8")
    q_start = session.q.copy()
    lab_page.get_by_role("button", name="Simulate").click()
    ui.wait_until(lambda: np.abs(session.q - q_start).max() > 0.05, "the replay to move the robot")
    ui.choose(lab_page, "Language", "Français")
    ui.wait_until(lambda: lab_page.get_by_role("tab", name="Dynamique").count() > 0, "the French GUI")
    lab_page.wait_for_timeout(500)
    q_after = session.q.copy()
    lab_page.wait_for_timeout(1000)
    assert np.allclose(session.q, q_after), "the old replay thread still moves the robot"
