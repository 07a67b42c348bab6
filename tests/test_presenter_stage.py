"""The presenter stage without a browser: followers end at the presenter's latest state, and tabs that
switch roles while they move never deadlock (each tab's lock is taken by its own thread or the worker)."""
import contextlib
import random
import threading

import numpy as np

from server.models.presets import load_preset
from web.presenter import Stage
from web.session import LabSession


class _Camera:
    @property
    def update_timestamp(self):
        raise AssertionError("no camera state yet")   # as viser before the client reports its camera


class _Client:
    camera = _Camera()

    def atomic(self):
        return contextlib.nullcontext()


def _tab(stage: Stage) -> LabSession:
    session = LabSession(_Client(), load_preset("planar_2r"))
    stage.attach(session)
    return session


def test_followers_take_the_presenters_latest_robot_and_q():
    stage = Stage()
    teacher, students = _tab(stage), [_tab(stage) for _ in range(5)]
    stage.present(teacher)
    for s in students:
        stage.follow(s)
    teacher.set_robot(load_preset("puma560"))
    for k in range(200):
        teacher.set_q(np.full(6, 0.01 * k))
    assert stage.flush()
    for s in students:
        assert s.robot is teacher.robot
        np.testing.assert_array_equal(s.q, teacher.q)


def test_role_switches_while_moving_never_deadlock():
    stage = Stage()
    tabs = [_tab(stage) for _ in range(3)]
    stop = threading.Event()

    def user(tab: LabSession, seed: int) -> None:
        rng = random.Random(seed)
        while not stop.is_set():
            action = rng.random()
            if action < 0.1:
                stage.present(tab)
            elif action < 0.3:
                stage.follow(tab)
            elif action < 0.4:
                stage.unfollow(tab)
            else:
                tab.set_q(np.array([rng.uniform(-1, 1), rng.uniform(-1, 1)]))

    threads = [threading.Thread(target=user, args=(tab, k), daemon=True) for k, tab in enumerate(tabs)]
    for th in threads:
        th.start()
    stop.wait(1.5)
    stop.set()
    for th in threads:
        th.join(timeout=5)
    assert not any(th.is_alive() for th in threads), "a tab's thread is stuck"
    assert stage.flush(timeout=5)


def test_with_a_key_only_the_instructor_presents():
    stage = Stage(key="s3cret")
    teacher, student = _tab(stage), _tab(stage)
    assert not stage.present(student)                  # no key
    assert not stage.present(student, "guess")
    assert stage.presenter is None
    assert stage.present(teacher, " s3cret ")
    assert stage.presenter is teacher


def test_the_key_comes_from_the_environment_or_is_new(monkeypatch):
    from web.presenter import PRESENTER_KEY_ENV, presenter_key_from_env

    monkeypatch.setenv(PRESENTER_KEY_ENV, "from-env")
    assert presenter_key_from_env() == "from-env"
    monkeypatch.delenv(PRESENTER_KEY_ENV)
    first, second = presenter_key_from_env(), presenter_key_from_env()
    assert len(first) >= 8 and first != second


def test_a_follower_that_moves_on_its_own_is_told_it_drifted_and_comes_back():
    stage = Stage()
    teacher, student = _tab(stage), _tab(stage)
    told = []
    stage.on_presenter_change(student, lambda: told.append(student in stage.drifted))
    stage.present(teacher)
    stage.follow(student)
    assert stage.flush()
    assert student not in stage.drifted
    student.set_q(np.array([0.4, -0.3]))               # the student's own slider
    assert student in stage.drifted and told[-1] is True
    teacher.set_q(np.array([0.1, 0.1]))                # the presenter's next change brings it back
    assert stage.flush()
    assert student not in stage.drifted and told[-1] is False
    np.testing.assert_array_equal(student.q, teacher.q)
