"""The lab in headless Chromium: it renders, and the Robot and Geometric panels drive the model.

Values are checked against the planar 2R preset (l1 = 0.4 m, l2 = 0.3 m, tool point l2 along x_2,
planar in z = 0): at q = 0 the tool point is at x = l1 + l2; at q1 = 90° at y = l1 + l2; with
q2 = 180° the forearm folds back and the tool point is at distance l1 − l2.
"""
from __future__ import annotations

import numpy as np
import pytest

pytestmark = pytest.mark.ui

PLANAR_2R = "Planar 2R (RR)"


def load_planar_2r(page, ui) -> None:
    ui.open_tab(page, "Robot")
    ui.choose(page, "Preset", PLANAR_2R)
    ui.wait_until(lambda: page.session.robot.id == "planar_2r", "the planar 2R preset to load")


def shown_position(page, ui) -> np.ndarray:
    return ui.numbers(page, "geometric-position")


def shown_T0n_origin(page, ui) -> np.ndarray:
    return ui.numbers(page, "geometric-T0n")[[3, 7, 11]]


def test_lab_loads_and_its_canvas_renders(lab_page, ui):
    png = ui.rendered_canvas(lab_page)
    assert ui.png_std(png) > 8.0
    assert lab_page.get_by_role("tab", name="Robot").is_visible()
    assert lab_page.get_by_role("tab", name="Geometric").is_visible()


def test_french_labels_and_the_presentation_theme(lab_page, ui):
    ui.choose(lab_page, "Language", "Français")
    lab_page.get_by_role("tab", name="Géométrique").wait_for()
    assert lab_page.session.language == "fr"
    label = ui.row(lab_page, "Présentation").locator("label").first
    size = float(label.evaluate("e => parseFloat(getComputedStyle(e).fontSize)"))
    ui.row(lab_page, "Présentation").get_by_role("checkbox").click()
    ui.wait_until(lambda: lab_page.session.presentation, "the presentation theme")
    label = ui.row(lab_page, "Présentation").locator("label").first
    ui.wait_until(lambda: float(label.evaluate("e => parseFloat(getComputedStyle(e).fontSize)")) > 1.3 * size,
                  "the large text")   # the controls grow (no CSS zoom: test_class_theme checks the layout)
    lab_page.get_by_role("tab", name="Géométrique").click()
    ui.row(lab_page, "q1 (°)").wait_for()  # the panels were rebuilt, in French, and still work


def test_choosing_a_preset_redraws_the_robot(lab_page, ui):
    before = ui.rendered_canvas(lab_page)
    load_planar_2r(lab_page, ui)
    ui.open_tab(lab_page, "Geometric")
    ui.wait_until(lambda: np.allclose(shown_position(lab_page, ui), [0.7, 0.0, 0.0]),
                  "the tool point at x = l1 + l2")
    def changed() -> bytes | None:
        png = ui.canvas_png(lab_page)
        return png if ui.png_difference(png, before) > 1.0 else None

    after = ui.wait_until(changed, "the canvas to show the new robot")
    assert ui.png_std(after) > 8.0


def test_editing_a_dhm_cell_changes_the_shown_T0n(lab_page, ui):
    load_planar_2r(lab_page, ui)
    ui.open_tab(lab_page, "Geometric")
    ui.wait_until(lambda: np.allclose(shown_T0n_origin(lab_page, ui), [0.4, 0.0, 0.0]), "O_2 at (l1, 0, 0)")

    ui.open_tab(lab_page, "Robot")
    ui.type_into(lab_page, "a1 (m)", "0.55")
    ui.wait_until(lambda: abs(lab_page.session.robot.joints[1].a - 0.55) < 1e-12, "a_1 = 0.55 m in the model")

    ui.open_tab(lab_page, "Geometric")
    ui.wait_until(lambda: np.allclose(shown_T0n_origin(lab_page, ui), [0.55, 0.0, 0.0]),
                  "T_{0,2} with the new a_1")
    assert np.allclose(shown_position(lab_page, ui), [0.85, 0.0, 0.0])


def test_an_invalid_cell_shows_the_reason_and_changes_nothing(lab_page, ui):
    load_planar_2r(lab_page, ui)
    robot = lab_page.session.robot
    ui.type_into(lab_page, "q1 min (°)", "200")  # above q_max = 180°
    status = lab_page.locator("[data-testid='robot-status']")
    status.wait_for(state="visible")
    assert "joints[0].q_min" in status.text_content()
    assert "q_min must be smaller than q_max" in status.text_content()
    assert lab_page.session.robot is robot
    assert ui.row(lab_page, "q1 min (°)").get_by_role("textbox").input_value() == "-180"


def test_moving_a_joint_slider_changes_the_shown_position(lab_page, ui):
    load_planar_2r(lab_page, ui)
    ui.open_tab(lab_page, "Geometric")
    ui.type_into(lab_page, "q1 (°)", "90")
    ui.wait_until(lambda: np.allclose(shown_position(lab_page, ui), [0.0, 0.7, 0.0], atol=1e-4),
                  "the tool point at y = l1 + l2 for q1 = 90°")
    assert np.allclose(lab_page.session.q, [np.pi / 2, 0.0])

    slider = ui.row(lab_page, "q2 (°)").get_by_role("slider")
    slider.focus()
    slider.press("End")  # q2 = q_max = 180°
    ui.wait_until(lambda: np.allclose(shown_position(lab_page, ui), [0.0, 0.1, 0.0], atol=1e-4),
                  "the tool point at y = l1 - l2 for q2 = 180°")


def test_two_browser_tabs_hold_independent_robots(lab, lab_page, ui):
    load_planar_2r(lab_page, ui)
    before = set(lab.sessions())
    other = lab_page.context.new_page()
    other.goto(lab.url)
    new_ids = ui.wait_until(lambda: set(lab.sessions()) - before, "the second tab's session")
    other.get_by_role("tab", name="Robot").wait_for()
    assert lab.sessions()[max(new_ids)].robot.id != "planar_2r"
    assert lab_page.session.robot.id == "planar_2r"
    other.close()


def test_urdf_export_then_upload_gives_the_same_forward_model(lab_page, ui, tmp_path):
    from server.models.core.limits import MAX_URDF_BYTES

    load_planar_2r(lab_page, ui)
    lab_page.get_by_text("URDF", exact=True).click()
    with lab_page.expect_download() as download:
        lab_page.get_by_role("button", name="Download URDF").click()
    exported = tmp_path / download.value.suggested_filename
    download.value.save_as(exported)
    assert exported.name == "Planar_2R.urdf"
    assert exported.read_text().count('type="revolute"') == 2

    lab_page.locator("input[type=file]").first.set_input_files(exported)
    ui.wait_until(lambda: lab_page.session.robot.source == "urdf", "the uploaded URDF robot")
    assert lab_page.session.robot.dof == 2
    ui.open_tab(lab_page, "Geometric")
    ui.wait_until(lambda: np.allclose(shown_position(lab_page, ui), [0.7, 0.0, 0.0]),
                  "the uploaded robot's tool point at x = l1 + l2")

    too_large = tmp_path / "huge.urdf"
    too_large.write_text("<robot>" + " " * MAX_URDF_BYTES + "</robot>")
    robot = lab_page.session.robot
    ui.open_tab(lab_page, "Robot")
    lab_page.locator("input[type=file]").first.set_input_files(too_large)
    status = lab_page.locator("[data-testid='robot-status']")
    ui.wait_until(lambda: status.count() and "bytes" in status.text_content(), "the size refusal")
    assert lab_page.session.robot is robot


def test_a_typed_table_builds_the_robot_and_save_gives_a_rest_id(lab_page, ui):
    from fastapi.testclient import TestClient

    from server.api.app import create_app
    from server.models.arm.geometric import tool_transform

    page = lab_page
    ui.open_tab(page, "Robot")
    page.get_by_text("Type or paste the table").click()
    box = ui.row(page, "DHM rows").get_by_role("textbox")
    box.fill("1 0 0 0 0\n0 0.2 90 0 0")                     # σ a α r θ: a prismatic then a revolute joint
    page.get_by_role("button", name="Apply the table").click()
    ui.wait_until(lambda: page.session.robot.structure == "PR", "the typed PR robot")
    robot = page.session.robot
    assert robot.joints[1].a == 0.2 and abs(robot.joints[1].alpha - np.pi / 2) < 1e-12

    box.fill("0 0 0 0\n0 0.2 90 0 0")                       # 4 numbers in row 1: refused, nothing changes
    page.get_by_role("button", name="Apply the table").click()
    typed_status = page.locator("[data-testid='robot-typed-status']")   # next to "Apply", not at the top
    ui.wait_until(lambda: "row 1" in typed_status.text_content(), "the reason of the refusal")
    assert page.session.robot is robot
    status = page.locator("[data-testid='robot-status']")

    page.get_by_role("button", name="Save for the REST API").click()
    ui.wait_until(lambda: page.session.robot.id is not None, "the saved id")
    saved = page.session.robot.id
    ui.wait_until(lambda: saved in status.text_content(), "the status to give the saved id")
    q = [0.3, 0.7]
    answer = TestClient(create_app()).post("/v1/fk", json={"robot": saved, "q": q})
    assert answer.status_code == 200
    np.testing.assert_allclose(answer.json()["T"], tool_transform(robot, q), atol=1e-12)



def test_a_typed_table_is_a_new_robot_and_takes_french_decimal_commas(lab_page, ui):
    from server.models.presets import load_preset

    page = lab_page
    ui.wait_until(lambda: page.session.robot.id == "puma560", "the default Puma 560")
    prrrrp = load_preset("prrrrp")
    ui.open_tab(page, "Robot")
    page.get_by_text("Type or paste the table").click()
    rows = [f"{j.sigma} {j.a:g} {np.degrees(j.alpha):g} {j.r:g} {np.degrees(j.theta):g}".replace(".", ",")
            for j in prrrrp.joints]                         # "0,3": the French decimal comma
    ui.row(page, "DHM rows").get_by_role("textbox").fill("\n".join(rows))
    page.get_by_role("button", name="Apply the table").click()
    ui.wait_until(lambda: page.session.robot.structure == "PRRRRP", "the typed PRRRRP")
    robot = page.session.robot
    assert robot.name == "typed robot" and robot.id is None      # not "Puma 560"
    np.testing.assert_allclose([j.a for j in robot.joints], [j.a for j in prrrrp.joints])
    np.testing.assert_array_equal(robot.tool, np.eye(4))         # the Puma's tool frame is not inherited
    np.testing.assert_allclose(page.session.q, robot.q_home())  # q at its home, not the Puma's clipped q
    assert robot.q_upper[1] > 3.0                                # not the Puma's 2nd joint limit (0.785 rad)
    info = page.locator("[data-testid='robot-info']")
    ui.wait_until(lambda: "typed robot" in info.text_content(), "the new name shown")
