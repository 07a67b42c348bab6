"""Browser tests of the charts' downloads (issue 16, "take results away"): every chart of ``widgets.Plots`` has a
row "⤓ <title> [CSV] [PNG]"; the CSV holds a header row with units then the samples the chart shows, the PNG
is the chart drawn on the server (viser 1.1.1 cannot read the page's canvas back)."""
from __future__ import annotations

import csv
import io

import numpy as np
from PIL import Image

from server.models.arm import dynamics
from web.panels.trajectory import AXIS_COLORS

PLANAR_2R = "Planar 2R (RR)"


def _download(page, ui, row_label: str, kind: str):
    with page.expect_download() as info:
        ui.row(page, row_label).get_by_role("button", name=kind).click()
    download = info.value
    return download.suggested_filename, open(download.path(), "rb").read()


def _generated(page, ui):
    ui.open_tab(page, "Trajectory")
    view = ui.wait_until(lambda: getattr(page.session, "trajectory_view", None), "the trajectory panel")
    page.get_by_role("button", name="Generate").click()
    return ui.wait_until(lambda: view.result, "a trajectory")


def test_the_trajectory_charts_download_as_csv_and_png(lab_page, ui):
    page, session = lab_page, lab_page.session
    result = _generated(page, ui)
    n = session.robot.dof
    name, content = _download(page, ui, "⤓ q̇(t)", "CSV")
    assert name == "qd_t.csv"
    rows = list(csv.reader(io.StringIO(content.decode("utf-8"))))
    assert rows[0] == ["t (s)"] + [f"q{j + 1} (°/s | m/s)" for j in range(n)]
    table = np.array(rows[1:], dtype=float)
    assert table.shape == (len(result.t), n + 1)
    np.testing.assert_allclose(table[:, 0], result.t)
    shown = np.where(session.robot.sigma == 0, np.degrees(result.samples.qd), result.samples.qd)
    np.testing.assert_allclose(table[:, 1:], shown, rtol=1e-12, atol=1e-12)
    name, content = _download(page, ui, "⤓ q(t)", "PNG")
    assert name == "q_t.png"
    image = np.asarray(Image.open(io.BytesIO(content)).convert("RGB"), dtype=float)
    assert image.shape[:2] == (540, 960)
    for color in AXIS_COLORS[:2]:   # the first curves are drawn in the chart's colours
        rgb = np.array([int(color[i:i + 2], 16) for i in (1, 3, 5)], dtype=float)
        assert int((np.abs(image - rgb).max(axis=2) < 30).sum()) > 200


def test_the_dynamics_torques_download_as_csv(lab_page, ui):
    page, session = lab_page, lab_page.session
    ui.open_tab(page, "Dynamics")
    row_label = "⤓ τ per joint"
    ui.row(page, row_label).wait_for(state="visible")
    name, content = _download(page, ui, row_label, "CSV")
    assert name.endswith(".csv")
    rows = list(csv.reader(io.StringIO(content.decode("utf-8"))))
    assert rows[0] == ["j", "A(q) q̈ (N·m | N)", "C(q, q̇) q̇ (N·m | N)", "g(q) (N·m | N)", "friction (N·m | N)"]
    table = np.array(rows[1:], dtype=float)
    n = session.robot.dof
    np.testing.assert_allclose(table[:, 0], np.arange(1, n + 1))
    # at rest (q̇ = q̈ = 0): τ is g(q) alone, as the model computes it at the session's q
    terms = dynamics.dynamic_terms(session.robot, session.q, np.zeros(n), np.zeros(n))
    np.testing.assert_allclose(table[:, 3], terms.g, rtol=1e-9, atol=1e-9)
    name, content = _download(page, ui, row_label, "PNG")
    assert Image.open(io.BytesIO(content)).size == (960, 540)


def _csv_rows(content: bytes) -> list[list[str]]:
    return list(csv.reader(io.StringIO(content.decode("utf-8"))))


def _png_pixels(content: bytes) -> np.ndarray:
    assert content[:8] == b"\x89PNG\r\n\x1a\n"
    return np.asarray(Image.open(io.BytesIO(content)).convert("RGB"), dtype=float)


def _count_color(image: np.ndarray, color: str) -> int:
    rgb = np.array([int(color[i:i + 2], 16) for i in (1, 3, 5)], dtype=float)
    return int((np.abs(image - rgb).max(axis=2) < 30).sum())


def test_the_ik_convergence_downloads_as_the_models_history(lab_page, ui):
    from server.models.arm.geometric import tool_transform
    from server.models.arm.inverse_geometric import solve_ik
    from web.panels.inverse import SOLVE_RESTARTS, orientation_from_display
    from web.widgets import CURVE_COLORS

    page, session = lab_page, lab_page.session
    ui.open_tab(page, "Inverse")
    ui.choose(page, "IK method", "damped least squares (J⁺_λ)")
    q0 = session.q.copy()
    goal = np.round(tool_transform(session.robot, q0)[:3, 3] + np.array([0.05, -0.04, 0.03]), 3)
    boxes = ui.row(page, "Target position").get_by_role("textbox")
    for k in range(3):
        boxes.nth(k).fill(f"{goal[k]:.3f}")
        boxes.nth(k).press("Enter")
    orientation = ui.row(page, "Target orientation").get_by_role("textbox").input_value()
    page.get_by_role("button", name="Solve").click()
    row_label = "⤓ IK convergence"
    ui.row(page, row_label).wait_for(state="visible")
    # the cursor's legend names x as the chart does (it said "t (s)")
    legend = page.locator(".u-legend").last
    assert legend.inner_text().startswith("iteration k"), legend.inner_text()
    # what the panel solved, asked of the model again: same target, same start, same restarts
    T_d = np.eye(4)
    T_d[:3, :3], T_d[:3, 3] = orientation_from_display("rpy", orientation), goal
    expected = solve_ik(session.robot, T_d, "dls", q0=q0, restarts=SOLVE_RESTARTS)
    assert expected.converged and len(expected.history) == expected.iterations >= 2
    name, content = _download(page, ui, row_label, "CSV")
    assert name == "IK_convergence.csv"
    rows = _csv_rows(content)
    assert rows[0] == ["iteration k", "‖e‖ (m | rad)"]
    table = np.array(rows[1:], dtype=float)
    np.testing.assert_array_equal(table[:, 0], np.arange(expected.iterations))
    np.testing.assert_allclose(table[:, 1], expected.history, rtol=1e-12, atol=1e-15)
    assert table[0, 1] > 0.05 and table[-1, 1] < table[0, 1] * 1e-3      # ‖e‖ falls from the typed offset
    assert ui.numbers(page, "inverse-figures")[0] == expected.iterations
    name, content = _download(page, ui, row_label, "PNG")
    assert name == "IK_convergence.png"
    image = _png_pixels(content)
    assert image.shape[:2] == (540, 960) and _count_color(image, CURVE_COLORS[0]) > 200
    # the closed form does not iterate: its Solve leaves no convergence chart
    ui.choose(page, "IK method", "analytic (closed form)")
    page.get_by_role("button", name="Solve").click()
    ui.wait_until(lambda: page.locator("label", has_text=row_label).count() == 0, "the chart removed")


def test_the_workspace_section_downloads_in_its_tab_as_the_models_points(lab_page, ui):
    from server.models.arm.workspace import workspace
    from web.panels.workspace.view import SECTION_COLOR

    page, session = lab_page, lab_page.session
    ui.open_tab(page, "Workspace")
    ui.type_into(page, "Samples", "1500")
    page.locator("label", has_text="Show the workspace").click()
    status = page.locator("[data-testid='workspace-status']")
    ui.wait_until(lambda: "configurations" in (status.text_content() or ""), "the workspace computed", timeout=60)
    row_label = "⤓ Section through z_0"
    ui.row(page, row_label).wait_for(state="visible")
    section = workspace(session.robot, "tool", 1500, 0, section=True).sections[0].points * 1000.0
    name, content = _download(page, ui, row_label, "CSV")
    assert name.endswith(".csv") and name.startswith("Section_through_z_0")
    rows = _csv_rows(content)
    assert rows[0] == ["ρ (mm)", "h (mm)"]
    table = np.array(rows[1:], dtype=float)
    assert table.shape == section.shape and len(table) > 50
    np.testing.assert_allclose(table, section[np.argsort(section[:, 0], kind="stable")], rtol=1e-12)
    assert np.all(np.diff(table[:, 0]) >= 0)
    name, content = _download(page, ui, row_label, "PNG")
    image = _png_pixels(content)
    assert image.shape[:2] == (540, 960) and _count_color(image, SECTION_COLOR) > 4 * len(table)
    # the chart and its row belong to the Workspace tab (they were drawn from the computing thread)
    ui.open_tab(page, "Geometric")
    ui.wait_until(lambda: not ui.row(page, row_label).is_visible(), "the row hidden with its tab")
    assert not page.locator(".uplot").first.is_visible()


def test_the_dynamics_energy_downloads_as_the_simulated_run(lab_page, ui):
    page, session = lab_page, lab_page.session
    ui.open_tab(page, "Dynamics")
    page.locator("[data-testid='dynamics-tau']").first.wait_for(state="visible")
    robot, q0 = session.robot, session.q.copy()
    page.get_by_role("button", name="Simulate").click()
    page.locator("[data-testid='dynamics-sim-status']").wait_for(state="visible")
    row_label = "⤓ Energy E = K + V, K, V (J)"
    ui.row(page, row_label).wait_for(state="visible")
    name, content = _download(page, ui, row_label, "CSV")
    assert name == "Energy_E_K_V_K_V_J.csv"
    rows = _csv_rows(content)
    assert rows[0] == ["t (s)", "E = K + V (J)", "K (J)", "V (J)"]
    table = np.array(rows[1:], dtype=float)
    assert len(table) > 100 and table[0, 0] == 0.0 and abs(table[-1, 0] - 3.0) < 0.01   # the default 3 s run
    assert np.all(np.diff(table[:, 0]) > 0)
    np.testing.assert_allclose(table[:, 1], table[:, 2] + table[:, 3], rtol=1e-9, atol=1e-9)
    # it starts at rest at the session's q: K = 0 and V as the model gives it
    K0, V0 = dynamics.energy(robot, q0, np.zeros(robot.dof))
    assert table[0, 2] == K0 == 0.0 and table[0, 3] == V0
    assert table[:, 2].max() > 1.0                                  # the arm falls: K grows
    name, content = _download(page, ui, row_label, "PNG")
    assert name == "Energy_E_K_V_K_V_J.png" and _png_pixels(content).shape[:2] == (540, 960)


def test_the_mobile_errors_and_states_download_as_the_run(lab_page, ui):
    page = lab_page
    ui.open_tab(page, "Mobile")
    ui.choose(page, "Law", "Pure pursuit")
    ui.choose(page, "Reference", "waypoints")
    ui.type_into(page, "Waypoints", "0, -1; 2, -1; 2, 1")
    ui.type_into(page, "Duration", "15")
    page.get_by_role("button", name="Run").click()
    sim = ui.wait_until(lambda: page.session.mobile_view.sim, "the run")
    ui.row(page, "⤓ Errors").wait_for(state="visible")
    name, content = _download(page, ui, "⤓ Errors", "CSV")
    assert name == "Errors.csv"
    rows = _csv_rows(content)
    names = list(sim.errors)
    assert rows[0] == ["t (s)", *[header if "(" in header else f"{header} (m | rad)" for header in names]]
    table = np.array(rows[1:], dtype=float)
    assert len(table) == len(sim.t) or len(table) == 1500          # the chart's samples (at most 1500)
    at = np.searchsorted(sim.t, table[:, 0])
    np.testing.assert_array_equal(sim.t[at], table[:, 0])
    for k, key in enumerate(names):
        np.testing.assert_allclose(table[:, 1 + k], np.asarray(sim.errors[key])[at], rtol=1e-12, atol=1e-15)
    # the states: the path x(t), y(t) the robot drove
    name, content = _download(page, ui, "⤓ States X(t)", "CSV")
    rows = _csv_rows(content)
    assert rows[0][:3] == ["t (s)", "x (m)", "y (m)"]
    table = np.array(rows[1:], dtype=float)
    at = np.searchsorted(sim.t, table[:, 0])
    np.testing.assert_allclose(table[:, 1:3], sim.states[at, :2], rtol=1e-12, atol=1e-15)
    name, content = _download(page, ui, "⤓ Errors", "PNG")
    assert name == "Errors.png" and _png_pixels(content).shape[:2] == (540, 960)


def test_every_derivation_downloads_as_the_models_latex(lab_page, ui):
    from server.models.symbolic.bounded import derive

    page = lab_page
    ui.choose(page, "Preset", PLANAR_2R)
    ui.wait_until(lambda: page.session.robot.id == "planar_2r", "the planar 2R")
    robot = page.session.robot
    ui.open_tab(page, "Derivation")
    button = page.get_by_role("button", name="Download the LaTeX")
    for kind, label in (("fk", "MGD: T_{i-1,i}, D_i, T_{0,n}"), ("jacobian", "Jacobian J, det J"),
                        ("dynamics", "Dynamic model (n ≤ 3)")):
        if kind != "fk":
            ui.choose(page, "Model", label)
        page.locator(f"[data-testid='derivation-math'][data-kind='{kind}']").first.wait_for(state="visible",
                                                                                           timeout=90_000)
        ui.wait_until(lambda: button.is_enabled(), f"the {kind} LaTeX", timeout=90)
        with page.expect_download() as info:
            button.click()
        assert info.value.suggested_filename == f"{kind}_Planar_2R.tex"
        text = open(info.value.path(), encoding="utf-8").read()
        expected = derive(kind, robot).answer.latex
        assert text == expected and len(text) > 100


def test_the_redundancy_charts_download_as_the_played_motion(lab_page, ui):
    from server.models.arm import differential

    page, session = lab_page, lab_page.session
    ui.choose(page, "Preset", "Planar 3R (RRR)")
    ui.wait_until(lambda: session.robot.id == "planar_3r", "the planar 3R")
    start = np.array([0.4, 0.9, 0.7])
    session.set_q(start)
    ui.open_tab(page, "Redundancy")
    robot = session.robot
    qdot0 = differential.secondary_velocity(robot, start, "joint_limits", 40.0, "planar")
    first = differential.solve_mdi(robot, start, [0.0, 0.0], "pinv", qdot0=qdot0, task="planar").qdot
    page.get_by_role("button", name="Play the motion").click()
    qdot_row = "⤓ q̇(t) by J⁺ (pseudo-inverse)"
    ui.row(page, qdot_row).wait_for(state="visible")
    name, content = _download(page, ui, qdot_row, "CSV")
    assert name == "qd_t_by_J_pseudo_inverse.csv"
    rows = _csv_rows(content)
    assert rows[0] == ["t (s)", "q̇1 (rad/s, m/s)", "q̇2 (rad/s, m/s)", "q̇3 (rad/s, m/s)"]
    qdot = np.array(rows[1:], dtype=float)
    assert qdot[0, 0] == 0.0 and abs(qdot[-1, 0] - 3.0) < 0.05 and len(qdot) > 20   # the default 3 s motion
    np.testing.assert_allclose(qdot[0, 1:], first, rtol=1e-9, atol=1e-12)          # q̇ at the start, as the MDI
    name, content = _download(page, ui, "⤓ ‖q̇(t)‖ by J⁺ (pseudo-inverse)", "CSV")
    speed = np.array(_csv_rows(content)[1:], dtype=float)
    np.testing.assert_array_equal(speed[:, 0], qdot[:, 0])
    np.testing.assert_allclose(speed[:, 1], np.linalg.norm(qdot[:, 1:], axis=1), rtol=1e-9, atol=1e-12)
    name, content = _download(page, ui, qdot_row, "PNG")
    assert _png_pixels(content).shape[:2] == (540, 960)
