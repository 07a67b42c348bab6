"""Browser tests of the Trajectory panel: a profile draws its plots, Play moves the robot."""
from __future__ import annotations

import io
import time

import numpy as np
from PIL import Image

from server.models.arm.geometric import tool_transform
from server.models.arm.trajectory_joint import joint_trajectory
from web.panels.trajectory import AXIS_COLORS

_CHARTS = "() => Object.values(window.__viserTestpoints?.uplots ?? {}).map(u => " \
          "({series: u.chart.series.map(s => s.label), n: u.chart.data[0].length, " \
          "last: u.chart.data[0][u.chart.data[0].length - 1]}))"


def _typed(ui, page, label: str) -> np.ndarray:
    """The typed configuration in SI units: the field shows degrees for a revolute joint, metres for a prismatic."""
    shown = np.array([float(x) for x in ui.row(page, label).get_by_role("textbox").input_value().split(",")])
    return np.where(page.session.robot.sigma == 0, np.radians(shown), shown)


def _color_pixels(png: bytes, hex_color: str, tol: int = 40) -> int:
    rgb = np.array([int(hex_color[i:i + 2], 16) for i in (1, 3, 5)], dtype=float)
    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float)
    return int((np.abs(img - rgb).max(axis=2) < tol).sum())


def test_choosing_a_profile_draws_the_plots(lab_page, ui):
    page, session = lab_page, lab_page.session
    ui.open_tab(page, "Trajectory")
    ui.choose(page, "Profile", "quintic")
    page.wait_for_function("() => Object.keys(window.__viserTestpoints?.uplots ?? {}).length >= 3",
                           timeout=20_000)
    charts = page.evaluate(_CHARTS)
    n = session.robot.dof
    assert len(charts) == 3
    for chart in charts:
        assert chart["series"] == ["t (s)"] + [f"q{j + 1}" for j in range(n)]   # a legend entry per axis
        assert chart["n"] > 100
    # the plotted t_f is the minimum time of the quintic law for the typed configurations
    q0, qf = _typed(ui, page, "q start"), _typed(ui, page, "q end")
    expected = joint_trajectory(q0, qf, session.robot.qd_max, session.robot.qdd_max, "quintic").tf
    assert abs(charts[0]["last"] - expected) < 1e-3 * max(1.0, expected)
    # lines are visible: the first plot holds pixels of the first axes' colours
    plot = page.locator(".uplot").first
    plot.scroll_into_view_if_needed()
    page.wait_for_timeout(300)
    png = plot.screenshot()
    assert _color_pixels(png, AXIS_COLORS[0]) > 40
    assert _color_pixels(png, AXIS_COLORS[1]) > 40


def test_pressing_play_moves_the_robot(lab_page, ui):
    page, session = lab_page, lab_page.session
    ui.open_tab(page, "Trajectory")
    ui.choose(page, "Profile", "cubic")
    assert "(° | m)" in ui.row(page, "q end").text_content()      # degrees, as in Geometric and Dynamics
    page.wait_for_function("() => Object.keys(window.__viserTestpoints?.uplots ?? {}).length >= 3",
                           timeout=20_000)
    qf = _typed(ui, page, "q end")
    q_start = session.q.copy()
    before = ui.rendered_canvas(page)
    page.get_by_role("button", name="Play").click()
    seen = []
    deadline = time.monotonic() + 15
    while time.monotonic() < deadline and not np.allclose(session.q, qf, atol=1e-9):
        seen.append(session.q.copy())
        time.sleep(0.05)
    assert np.allclose(session.q, qf, atol=1e-9), "the robot did not reach the end configuration"
    # it went through intermediate configurations (an animation, not a jump)
    assert any(not np.allclose(q, q_start) and not np.allclose(q, qf) for q in seen)
    slider = ui.row(page, "t (s)").get_by_role("textbox")
    assert float(slider.input_value()) > 0
    page.wait_for_timeout(500)
    assert ui.png_difference(before, ui.canvas_png(page)) > 0.05   # the 3D view changed
    # halfway through: the robot on the law at t, the marker at its tool point
    view = session.trajectory_view
    traj = view.result.traj
    ui.wait_until(lambda: page.session.trajectory_view is view and view.t >= traj.tf, "the replay's end")
    ui.type_into(page, "t (s)", f"{float(traj.tf) / 2:.4f}")
    ui.wait_until(lambda: 0 < view.t < traj.tf, "the time halfway")
    # the time cursor: every chart sent to the browser has a grid line at the time shown
    from web.widgets import CURSOR_COLOR
    assert view.plots.cursor_at == view.t
    cursors = [[a["splits"] for a in h.axes if a.get("stroke") == CURSOR_COLOR] for h in view.plots.handles]
    assert len(cursors) == 3 and all(c == [(view.t,)] for c in cursors)
    ui.wait_until(lambda: np.allclose(session.q, traj.evaluate([view.t])[0][0], atol=1e-9),
                  "the robot on the law at the time shown")
    tool = np.array(view.tool.position)
    np.testing.assert_allclose(tool, tool_transform(session.robot, session.q)[:3, 3], atol=1e-6)

