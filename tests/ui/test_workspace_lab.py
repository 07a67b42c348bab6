"""The Workspace tab in headless Chromium: the TX2-60's wrist-centre cloud, its section and its envelope beside
the datasheet of ch. 1 (R.M = 600 mm between axes 1 and 5), computed off the GUI thread, hidden until asked.

The figures on the page are those of ``server.models.arm.workspace.workspace`` with the same samples and seed;
a refused number of samples shows the model's reason and leaves the drawing as it was.
"""
from __future__ import annotations

import os
from pathlib import Path

import pytest

pytestmark = pytest.mark.ui

SAMPLES = 1500


def shots(tmp_path: Path) -> Path:
    """Where the screenshots go: $WORKSPACE_SHOTS when set (to look at them), else the test's tmp_path."""
    return Path(os.environ.get("WORKSPACE_SHOTS", str(tmp_path)))


def reach_cells(page, figure: str) -> list[str]:
    return page.locator(f"[data-testid='workspace-reach'] tr[data-figure='{figure}'] td").all_text_contents()


def mm(text: str) -> float:
    return float(text.replace(",", "."))


def test_tx2_60_wrist_cloud_section_and_datasheet(lab_page, ui, tmp_path):
    from server.models.arm.workspace import workspace

    page = lab_page
    ui.choose(page, "Language", "Français")
    ui.open_tab(page, "Robot")
    ui.choose(page, "Robot prédéfini", "Stäubli TX2-60")
    ui.wait_until(lambda: page.session.robot.id == "tx2_60", "the TX2-60 to load")
    ui.open_tab(page, "Espace de travail")
    layer = page.session.layer("workspace")
    assert layer.visible is False                       # hidden until the toggle is ticked
    hidden = ui.rendered_canvas(page)

    ui.choose(page, "Point", "centre du poignet O_5")
    ui.type_into(page, "Échantillons", str(SAMPLES))
    page.locator("label", has_text="Afficher l'espace de travail").click()
    status = page.locator("[data-testid='workspace-status']")
    ui.wait_until(lambda: "configurations" in (status.text_content() or ""), "the workspace computed", timeout=60)
    assert layer.visible is True

    expected = workspace(page.session.robot, "wrist", SAMPLES, 0, section=True).reach
    lab, sheet = reach_cells(page, "max_radius")[1:]
    assert mm(lab) == pytest.approx(expected.max_radius * 1000, abs=0.06)
    assert mm(lab) == pytest.approx(600, abs=1.0) and mm(sheet) == 600      # "Rayon maxi entre axes 1 et 5"
    assert mm(reach_cells(page, "min_radius")[2]) == 190                     # R.m1, printed beside the lab's
    assert mm(reach_cells(page, "max_height")[1]) == pytest.approx(expected.max_height * 1000, abs=0.06)
    assert reach_cells(page, "max_height")[2] == "—"                         # the datasheet has no height
    chart = page.locator(".uplot").first
    chart.wait_for(state="visible")
    assert "Section" in (page.get_by_text("Section passant par z_0").first.text_content() or "")
    page.set_viewport_size({"width": 1280, "height": 720})
    page.wait_for_timeout(500)
    shown = ui.rendered_canvas(page)
    assert ui.png_difference(hidden, shown) > 1.0                           # the cloud is drawn
    page.screenshot(path=str(shots(tmp_path) / "workspace_tx2_60_fr.png"))
    chart.screenshot(path=str(shots(tmp_path) / "workspace_section_fr.png"))

    ui.type_into(page, "Échantillons", "0")                                 # refused by the model
    refusal = page.locator("[data-testid='workspace-input']")
    ui.wait_until(lambda: "20000" in (refusal.text_content() or "").replace(" ", "").replace("_", ""),
                  "the model's reason")
    assert reach_cells(page, "max_radius")[1] == lab                         # nothing changed

    page.locator("label", has_text="Afficher l'espace de travail").click()
    ui.wait_until(lambda: layer.visible is False, "the workspace hidden again")


def test_planar_2r_tool_annulus_in_english(lab_page, ui):
    page = lab_page
    ui.open_tab(page, "Robot")
    ui.choose(page, "Preset", "Planar 2R")
    ui.wait_until(lambda: page.session.robot.id == "planar_2r", "the planar 2R")
    ui.open_tab(page, "Workspace")
    page.get_by_role("combobox").nth(0)  # the layout is up
    ui.row(page, "Point").get_by_role("combobox").click()
    options = page.get_by_role("option").all_text_contents()
    assert "wrist centre O_5" not in options and "tool point O_{n+1}" in options   # no spherical wrist
    page.keyboard.press("Escape")
    page.locator("label", has_text="Show the workspace").click()
    status = page.locator("[data-testid='workspace-status']")
    ui.wait_until(lambda: "configurations" in (status.text_content() or ""), "the workspace computed", timeout=60)
    assert mm(reach_cells(page, "max_radius")[1]) == pytest.approx(700.0, abs=0.05)    # l_1 + l_2
    assert mm(reach_cells(page, "min_radius")[1]) == pytest.approx(100.0, abs=0.05)    # |l_1 − l_2|
    assert reach_cells(page, "max_radius")[2] == "—"                                   # no datasheet
