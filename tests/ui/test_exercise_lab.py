"""The Exercise tab in headless Chromium: an exercise posed with the store in the test is opened by its code,
its robot and question appear, a right answer is told "correct" and a wrong entry is named and highlighted.

The store is a fresh SQLite database (``use_store``), the one the lab's ``default_exercise_store()`` then opens.
"""
from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.ui


@pytest.fixture
def store(tmp_path: Path):
    from server.storage import RobotStore, default_exercise_store, use_store
    from server.storage.database import SQLiteDatabase

    use_store(RobotStore(SQLiteDatabase(tmp_path / "db.sqlite3")))
    yield default_exercise_store()
    use_store(None)


def shots(tmp_path: Path) -> Path:
    return Path(os.environ.get("EXERCISE_SHOTS", str(tmp_path)))


def rows_of(T) -> list[str]:
    return [", ".join(f"{x:.6f}" for x in row) for row in T]


def test_t0n_of_the_planar_2r_right_then_a_wrong_entry_named(lab_page, ui, store, tmp_path):
    from server.models.arm.geometric import forward
    from server.models.presets import load_preset

    robot = load_preset("planar_2r")
    exercise = store.create(robot, "T_0n", {"q": [0.0, math.pi / 2]}, title="MGD du 2R")
    T = forward(robot, np.array([0.0, math.pi / 2])).T_0n
    page = lab_page
    ui.choose(page, "Language", "Français")
    ui.open_tab(page, "Exercice")
    ui.type_into(page, "Code de l'exercice", exercise.code.lower())        # as a student types it
    prompt = page.locator("[data-testid='exercise-prompt']")
    ui.wait_until(lambda: "T_{0,n}(q)" in (prompt.text_content() or ""), "the question")
    assert page.session.robot.name == robot.name
    assert page.session.q == pytest.approx([0.0, math.pi / 2])             # the question's q in the session
    assert ui.numbers(page, "exercise-data-q") == pytest.approx([0.0, 90.0])  # shown in degrees

    for i, row in enumerate(rows_of(T), start=1):
        ui.type_into(page, f"T_{{0,n}}, ligne {i}", row)
    ui.type_into(page, "Votre nom", "ada")
    page.get_by_role("button", name="Vérifier").click()
    verdict = page.locator("[data-testid='exercise-verdict']")
    ui.wait_until(lambda: verdict.get_attribute("data-correct") == "true", "the answer told correct")
    assert "Juste" in (verdict.text_content() or "")
    page.set_viewport_size({"width": 1280, "height": 720})
    page.screenshot(path=str(shots(tmp_path) / "exercise_correct_fr.png"))

    wrong = T.copy()
    wrong[0, 3] = 0.7                                                        # T[1,4]: the tool point, not O_2
    ui.type_into(page, "T_{0,n}, ligne 1", rows_of(wrong)[0])
    page.get_by_role("button", name="Vérifier").click()
    ui.wait_until(lambda: verdict.get_attribute("data-correct") == "false", "the wrong answer told")
    assert "T[1,4]" in (verdict.text_content() or "")
    cells = page.locator("[data-testid='exercise-graded-T'] td[data-wrong='true']")
    assert cells.count() == 1 and cells.first.get_attribute("data-entry") == "T[1,4]"
    page.screenshot(path=str(shots(tmp_path) / "exercise_wrong_fr.png"))
    results = store.results(exercise.id)
    assert [(r.student, r.attempts, r.correct) for r in results] == [("ada", 2, True)]

    ui.type_into(page, "T_{0,n}, ligne 2", "1, 0, zéro, 0")                  # refused: nothing is sent
    page.get_by_role("button", name="Vérifier").click()
    refusal = page.locator("[data-testid='exercise-input-T-2']")
    ui.wait_until(lambda: "virgules" in (refusal.text_content() or "") or "commas" in (refusal.text_content() or ""),
                  "the reason next to the row")
    assert store.results(exercise.id)[0].attempts == 2


def test_mgi_answer_typed_in_degrees_the_other_elbow_is_right(lab_page, ui, store):
    from server.models.presets import load_preset

    robot = load_preset("planar_2r")
    exercise = store.create(robot, "mgi", {"q": [-0.6435, math.pi / 2]})
    page = lab_page
    ui.open_tab(page, "Exercise")
    ui.type_into(page, "Exercise code", "nope42")
    status = page.locator("[data-testid='exercise-status']")
    ui.wait_until(lambda: "No exercise" in (status.text_content() or ""), "an unknown code refused")
    ui.type_into(page, "Exercise code", exercise.code)
    ui.wait_until(lambda: page.locator("[data-testid='exercise-data-T']").count() == 1, "the target T shown")
    ui.type_into(page, "q (° revolute", f"{math.degrees(0.6435):.4f}, -90")   # the other elbow, in degrees
    page.get_by_role("button", name="Check").click()
    verdict = page.locator("[data-testid='exercise-verdict']")
    ui.wait_until(lambda: verdict.get_attribute("data-correct") == "true", "the other elbow told correct")
    ui.type_into(page, "q (° revolute", "0, 90")
    page.get_by_role("button", name="Check").click()
    ui.wait_until(lambda: verdict.get_attribute("data-correct") == "false", "a q missing T told")
    assert "x" in (verdict.text_content() or "")
