"""Presenter mode in headless Chromium: a tab presents, a second tab follows its robot, joints and view."""
from __future__ import annotations

import numpy as np
import pytest

pytestmark = pytest.mark.ui


def test_a_following_tab_shows_the_presenters_robot_joints_and_camera(lab_page, second_lab_page, ui):
    teacher, student = lab_page, second_lab_page
    ui.row(teacher, "Present this tab").get_by_role("checkbox").click()
    ui.wait_until(lambda: teacher.session.stage.presenter is teacher.session, "the teacher to present")
    ui.row(student, "Follow the presenter").get_by_role("checkbox").click()
    ui.wait_until(lambda: "Following" in student.locator("[data-testid='presenter-status']").inner_text(),
                  "the student's tab to say it follows")
    ui.wait_until(lambda: "1 tab(s) follow" in teacher.locator("[data-testid='presenter-status']").inner_text(),
                  "the teacher's tab to count its follower")

    # the teacher loads another robot and moves a joint with its slider: the student's tab follows
    ui.open_tab(teacher, "Robot")
    ui.choose(teacher, "Preset", "Planar 2R (RR)")
    ui.wait_until(lambda: student.session.robot.id == "planar_2r", "the student's tab to load the planar 2R")
    ui.open_tab(teacher, "Geometric")
    ui.type_into(teacher, "q1 (°)", "90")
    ui.wait_until(lambda: np.allclose(student.session.q, [np.pi / 2, 0.0]), "the student's q to follow")
    ui.open_tab(student, "Geometric")
    ui.wait_until(lambda: np.allclose(ui.numbers(student, "geometric-position"), [0.0, 0.7, 0.0], atol=1e-4),
                  "the student's Geometric panel to show the tool point at y = l1 + l2")

    # the teacher's camera moves: the student's view follows it
    camera = teacher.session.client.camera
    camera.position = np.array(camera.look_at) + np.array([0.0, -2.0, 1.5])
    ui.wait_until(lambda: np.allclose(student.session.client.camera.position, teacher.session.client.camera.position,
                                      atol=1e-3), "the student's camera to follow")

    # a student who stops following keeps its own joints (flush: every copy asked for is applied)
    ui.row(student, "Follow the presenter").get_by_role("checkbox").click()
    ui.wait_until(lambda: student.session not in teacher.session.stage.followers, "the student to stop following")
    teacher.session.set_q(np.array([0.0, 0.5]))
    assert teacher.session.stage.flush()
    assert np.allclose(student.session.q, [np.pi / 2, 0.0])
    # the presenter's own "follow" switch does not make it follow itself
    box = ui.row(teacher, "Follow the presenter").get_by_role("checkbox")
    box.click()                                      # ticks the box in the page at once; only the server unticks it
    ui.wait_until(lambda: not box.is_checked(), "the teacher's follow switch to be set back")
    assert teacher.session.stage.flush()
    assert teacher.session not in teacher.session.stage.followers
    ui.row(teacher, "Present this tab").get_by_role("checkbox").click()
    ui.wait_until(lambda: teacher.session.stage.presenter is None, "the teacher to stop presenting")


def test_with_a_key_a_wrong_key_is_refused_and_the_right_one_presents(keyed_lab, keyed_lab_pages, ui):
    teacher, student = keyed_lab_pages
    stage = teacher.session.stage
    assert stage.key == keyed_lab.presenter_key is not None
    status = teacher.locator("[data-testid='presenter-status']")
    ui.type_into(teacher, "Instructor's key", "not-the-key")
    ui.row(teacher, "Present this tab").get_by_role("checkbox").click()
    ui.wait_until(lambda: status.count() and "Wrong key" in status.inner_text(), "the wrong key refused, and said")
    assert stage.presenter is None
    box = ui.row(teacher, "Present this tab").get_by_role("checkbox")
    ui.wait_until(lambda: not box.is_checked(), "the present switch set back")

    ui.type_into(teacher, "Instructor's key", keyed_lab.presenter_key)
    box.click()
    ui.wait_until(lambda: stage.presenter is teacher.session, "the right key to make the tab present")
    ui.wait_until(lambda: "Presenting" in status.inner_text(), "the tab to say it presents")
    ui.row(student, "Follow the presenter").get_by_role("checkbox").click()
    ui.wait_until(lambda: student.session in stage.followers, "the student to follow")
    teacher.session.set_q(teacher.session.q + 0.2)
    assert stage.flush()
    assert np.allclose(student.session.q, teacher.session.q)
    assert student.session.robot is teacher.session.robot
