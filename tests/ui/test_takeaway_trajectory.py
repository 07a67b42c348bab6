"""Browser tests of the trajectories the course asks for (issue 16): an imposed t_f, joint-space via points,
and a t_f below the minimum time refused with the model's reason."""
from __future__ import annotations

import time

import numpy as np

_LAST_TIMES = "() => Object.values(window.__viserTestpoints?.uplots ?? {}).map(u => " \
              "u.chart.data[0][u.chart.data[0].length - 1])"


def _generate(page, ui, view, previous=None):
    """Click Generate and wait for a new result (returns it)."""
    page.get_by_role("button", name="Generate").click()
    return ui.wait_until(lambda: view.result is not None and view.result is not previous and view.result,
                         "a new trajectory")


def _typed_degrees(ui, page, label: str) -> np.ndarray:
    return np.array([float(x) for x in ui.row(page, label).get_by_role("textbox").input_value().split(",")])


def _open(page, ui):
    ui.open_tab(page, "Trajectory")
    ui.row(page, "Imposed t_f").wait_for(state="visible")
    view = ui.wait_until(lambda: getattr(page.session, "trajectory_view", None), "the trajectory panel")
    return view


def test_an_imposed_tf_ends_the_plots_there_and_a_shorter_one_is_refused(lab_page, ui):
    page = lab_page
    view = _open(page, ui)
    minimum = _generate(page, ui, view)
    tf_min = float(minimum.traj.tf)
    assert minimum.traj.case != "imposed"
    imposed = round(1.5 * tf_min, 3)
    ui.type_into(page, "Imposed t_f", f"{imposed}")
    result = _generate(page, ui, view, minimum)
    assert abs(float(result.traj.tf) - imposed) < 1e-9
    ui.wait_until(lambda: (lambda last: len(last) == 3 and all(abs(x - imposed) < 1e-6 for x in last))(
        page.evaluate(_LAST_TIMES)), "every plot ending at the imposed t_f")
    assert "minimum" in page.locator("[data-testid='trajectory-status']").text_content()
    # below the minimum time: refused, the reason next to the field, the plots unchanged
    ui.type_into(page, "Imposed t_f", f"{0.5 * tf_min:.4f}")
    page.get_by_role("button", name="Generate").click()
    error = page.locator("[data-testid='trajectory-law-error']")
    error.wait_for(state="visible")
    assert "shorter than the minimum time" in error.text_content()
    assert f"{tf_min:.6g}" in error.text_content()
    assert view.result is result
    assert all(abs(x - imposed) < 1e-6 for x in page.evaluate(_LAST_TIMES))
    # back to an allowed value: the reason goes away
    ui.type_into(page, "Imposed t_f", "")
    _generate(page, ui, view, result)
    ui.wait_until(lambda: page.locator("[data-testid='trajectory-law-error']").count() == 0, "the reason cleared")


def test_the_played_robot_passes_the_via_point(lab_page, ui):
    page, session = lab_page, lab_page.session
    view = _open(page, ui)
    start = _typed_degrees(ui, page, "q start")
    lower, upper = np.degrees(session.robot.q_lower), np.degrees(session.robot.q_upper)
    via = np.clip(start + np.where(np.arange(len(start)) % 2 == 0, 20.0, -15.0), lower + 1, upper - 1)
    ui.type_into(page, "q end", ", ".join(f"{x:g}" for x in start))          # back to the start: a round trip
    ui.type_into(page, "Via points q", ", ".join(f"{x:g}" for x in via))
    result = _generate(page, ui, view)
    assert result.traj.case == "via" and len(result.traj.via_times) == 1
    via_rad = np.where(session.robot.sigma == 0, np.radians(via), via)
    page.get_by_role("button", name="Play").click()
    closest = np.inf
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and not (view.t >= result.traj.tf and closest < np.inf):
        closest = min(closest, float(np.abs(session.q - via_rad).max()))
        time.sleep(0.01)
    assert view.t >= result.traj.tf, "the replay did not end"
    # every axis turns back at the via point (q̇ = 0 there), so the frames pass within a fraction of a degree
    assert closest < np.radians(2.0), f"the robot stayed {np.degrees(closest):.2f}° from the via point"
    home = np.where(session.robot.sigma == 0, np.radians(start), start)
    deadline = time.monotonic() + 10.0                 # the replay's last frame may still be on its way
    while not np.allclose(session.q, home, atol=1e-9) and time.monotonic() < deadline:
        time.sleep(0.1)
    # it fails rarely (q then a sample next to an end of the law), for a reason not found yet: say where
    assert np.allclose(session.q, home, atol=1e-9), (f"q = {session.q.tolist()} shown at t = {view.t!r} of "
                                                      f"t_f = {float(result.traj.tf)!r}; the same view and law: "
                                                      f"{session.trajectory_view is view and view.result is result}")
