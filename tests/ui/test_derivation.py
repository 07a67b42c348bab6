"""The Derivation panel in headless Chromium: typeset T matrices (MathML) that follow a DHM edit.

The planar 2R preset (l1 = a_1 = 0.4 m): T_{1,2} carries a_1 = 0.4 in its first row; after a_1 is
edited to 0.55 m in the Robot panel the typeset matrices show 0.55 instead.
"""
from __future__ import annotations

import pytest

pytestmark = pytest.mark.ui


def math_text(page) -> str:
    return page.locator("[data-testid='derivation-math']").first.text_content() or ""


def test_derivation_typesets_matrices_and_follows_a_dhm_edit(lab_page, ui, tmp_path):
    ui.open_tab(lab_page, "Robot")
    ui.choose(lab_page, "Preset", "Planar 2R (RR)")
    ui.wait_until(lambda: lab_page.session.robot.id == "planar_2r", "the planar 2R preset to load")

    ui.open_tab(lab_page, "Derivation")
    block = lab_page.locator("[data-testid='derivation-math'][data-kind='fk']").first
    block.wait_for(state="visible")
    ui.wait_until(lambda: "0.4" in math_text(lab_page) and "0.55" not in math_text(lab_page), "T with a_1 = 0.4")
    # typeset: real MathML elements laid out by Chromium (a matrix table with rows and cells of some size)
    table = block.locator("math mtable").first
    box = table.bounding_box()
    assert box is not None and box["width"] > 40 and box["height"] > 40
    assert block.locator("math").count() >= 2 + 2 + 1      # T_{0,1}, T_{1,2}, the steps, T_{0,2}, X
    assert "mgd(q" in (lab_page.get_by_text("def mgd").first.text_content() or "")
    lab_page.screenshot(path=str(tmp_path / "derivation.png"))

    ui.open_tab(lab_page, "Robot")
    ui.type_into(lab_page, "a1 (m)", "0.55")
    ui.wait_until(lambda: abs(lab_page.session.robot.joints[1].a - 0.55) < 1e-12, "a_1 = 0.55 m in the model")
    ui.open_tab(lab_page, "Derivation")
    ui.wait_until(lambda: "0.55" in math_text(lab_page), "the typeset matrices with a_1 = 0.55")
    assert lab_page.locator("[data-testid='derivation-math'] math mtable").first.bounding_box()["width"] > 40

    ui.choose(lab_page, "Model", "Jacobian J, det J")
    jac = lab_page.locator("[data-testid='derivation-math'][data-kind='jacobian']").first
    jac.wait_for(state="visible")
    ui.wait_until(lambda: "det" in (jac.text_content() or ""), "det J typeset")
    assert "0.165" in (jac.text_content() or "")          # det J_t = a_1·a_2·sin q2 = 0.55 × 0.3 · s2
    lab_page.screenshot(path=str(tmp_path / "jacobian.png"))


def test_paul_method_shows_the_steps_types_and_solutions_and_its_latex(lab_page, ui, tmp_path):
    """The RRP preset, split p = 0: the model's equations, each with its type, appear step by step; the LaTeX
    downloads."""
    from server.models.symbolic import derive

    ui.open_tab(lab_page, "Robot")
    ui.choose(lab_page, "Preset", "RRP (RRP)")
    ui.wait_until(lambda: lab_page.session.robot.id == "rrp", "the RRP preset to load")
    expected = derive("paul", lab_page.session.robot, p=0).answer
    assert expected is not None and any(e.type for e in expected.equations)
    ui.open_tab(lab_page, "Derivation")
    ui.choose(lab_page, "Model", "Paul's method (MGI)")
    block = lab_page.locator("[data-testid='derivation-math'][data-kind='paul']").first
    block.wait_for(state="visible", timeout=60_000)
    assert expected.matrix_equation in (block.text_content() or "")
    for k, e in enumerate(expected.equations):
        shown = block.locator(f"[data-paul-equation='{k}']")
        assert shown.get_attribute("data-type") == (e.type or "")
        assert e.lhs in (shown.text_content() or "")
    steps = sorted({e.step for e in expected.equations if e.step is not None})
    assert block.locator("[data-paul-step]").count() == len(steps)
    assert "Solutions:" in (block.text_content() or "")
    with lab_page.expect_download() as download:
        lab_page.get_by_role("button", name="Download the LaTeX").click()
    latex = (tmp_path / "paul.tex")
    download.value.save_as(latex)
    text = latex.read_text()
    assert text.startswith("\\documentclass") and expected.equations[0].latex in text
    lab_page.screenshot(path=str(tmp_path / "paul.png"))
