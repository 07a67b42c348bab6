"""Presenter mode: one browser tab presents, the tabs that follow it show its robot, its configuration q
and its camera (an instructor's projector tab followed on the students' screens).

One :class:`Stage` exists per lab server. ``present(session)`` makes a tab the presenter (the previous
presenter, if any, stops); ``follow(session)`` makes a tab copy the presenter now and at each change of
its robot, q or camera. A follower stays free to move its own joints between two changes of the
presenter; at the next one it takes the presenter's robot and q again.

Threads: the presenter's callbacks only record its latest state (robot and q, camera) and return. One
worker thread per stage applies the latest state to the followers, each through its own
``set_robot`` / ``set_q`` (its own lock), holding no other tab's lock: a class of followers never slows
the presenter's thread, and two tabs never wait on each other. Intermediate states that a newer one
replaced before the worker got to them are skipped (the followers see the presenter's latest pose).
"""
from __future__ import annotations

import hmac
import logging
import os
import secrets
import threading
from typing import Any, Callable

import numpy as np

from web.session import LabSession

Listener = Callable[[], None]
_log = logging.getLogger(__name__)
#: The environment variable that holds the instructor's key (``robolab serve`` reads it).
PRESENTER_KEY_ENV = "ROBOLAB_PRESENTER_KEY"


def presenter_key_from_env() -> str:
    """The instructor's key: ``$ROBOLAB_PRESENTER_KEY`` when set (and not blank), else a new random key (print it
    for the instructor: ``create_lab(..., presenter_key=key)``)."""
    return os.environ.get(PRESENTER_KEY_ENV, "").strip() or secrets.token_urlsafe(6)


class Stage:
    """Who presents and who follows, on one lab server."""

    def __init__(self, key: str | None = None) -> None:
        #: The instructor's key: when set, only a tab that gives it may present.
        self.key = key
        self.presenter: LabSession | None = None
        self.followers: set[LabSession] = set()
        #: Followers that moved on their own since the presenter's last change (told so; the next change of the
        #: presenter brings them back).
        self.drifted: set[LabSession] = set()
        self._applying: set[LabSession] = set()     # followers the worker is updating now: not their own moves
        self._listeners: dict[LabSession, Listener] = {}
        self._lock = threading.Condition()
        self._pending: dict[str, Any] = {}          # what the worker has still to apply (latest wins)
        self._busy = False
        self._worker: threading.Thread | None = None
        self._camera_stamp = -1.0                   # viser timestamp of the newest presenter camera seen

    # --- roles -----------------------------------------------------------------------------------

    def key_accepted(self, key: str | None) -> bool:
        """True when no key is needed or ``key`` is the instructor's (compared in constant time)."""
        return self.key is None or (key is not None and hmac.compare_digest(key.strip(), self.key))

    def present(self, session: LabSession, key: str | None = None) -> bool:
        """Make ``session`` the presenter (if ``key`` is the instructor's, when the stage has one); its followers
        copy it at once. False, and nothing changes, for a wrong key."""
        if not self.key_accepted(key):
            return False
        with self._lock:
            self.followers.discard(session)
            self.drifted.discard(session)
            self.presenter = session
            self._camera_stamp = -1.0
        self._post(announce=True, join=True)
        return True

    def stop_presenting(self, session: LabSession) -> None:
        with self._lock:
            if self.presenter is not session:
                return
            self.presenter = None
        self._post(announce=True)

    def follow(self, session: LabSession) -> None:
        """Make ``session`` a follower and copy the presenter now (a presenter cannot follow itself: its
        "follow" switch is set back)."""
        with self._lock:
            if self.presenter is not session:
                self.followers.add(session)
        self._post(announce=True, join=True)

    def unfollow(self, session: LabSession) -> None:
        with self._lock:
            if session not in self.followers:
                return
            self.followers.discard(session)
            self.drifted.discard(session)
        self._post(announce=True)

    def leave(self, session: LabSession) -> None:
        """The tab closed: it neither presents nor follows any more."""
        with self._lock:
            self._listeners.pop(session, None)
        self.unfollow(session)
        self.stop_presenting(session)

    def on_presenter_change(self, session: LabSession, listener: Listener) -> None:
        """Call ``listener()`` (in the stage's worker thread) whenever a tab starts or stops presenting or
        following (one listener per session: a GUI rebuild replaces it)."""
        with self._lock:
            self._listeners[session] = listener

    # --- what the presenter does (called in its own callbacks: record and return) -----------------

    def attach(self, session: LabSession) -> None:
        """Let the stage hear ``session``'s changes of robot and q (call again after ``clear_callbacks``)."""
        session.on_robot_change(self.copy_state)
        session.on_q_change(self.copy_state)

    def copy_state(self, source: LabSession) -> None:
        """``source`` changed its robot or q (called under its lock): its followers will take both; a follower
        that changed them itself has drifted (its tab is told so)."""
        if source is self.presenter:
            self._post(state=(source.robot, source.q.copy()))
            return
        with self._lock:
            drifted = source in self.followers and source not in self._applying and source not in self.drifted
            if drifted:
                self.drifted.add(source)
            listener = self._listeners.get(source) if drifted else None
        if listener is not None:
            _guarded(listener)

    def copy_camera(self, source: LabSession) -> None:
        """``source``'s camera moved: its followers will look from the same place."""
        if source is not self.presenter:
            return
        view = _camera_view(source)
        if view is None:
            return
        with self._lock:
            if view[0] <= self._camera_stamp:        # an older message handled late: the newer one won
                return
            self._camera_stamp = view[0]
        self._post(camera=view)

    def flush(self, timeout: float = 5.0) -> bool:
        """Wait until every copy asked for so far is applied; False if that took more than ``timeout`` s."""
        with self._lock:
            return self._lock.wait_for(lambda: not self._pending and not self._busy, timeout)

    # --- the worker --------------------------------------------------------------------------------

    def _post(self, **items: Any) -> None:
        with self._lock:
            self._pending.update(items)
            if self._worker is None:
                self._worker = threading.Thread(target=self._run, name="presenter-stage", daemon=True)
                self._worker.start()
            self._lock.notify_all()

    def _run(self) -> None:
        while True:
            with self._lock:
                self._busy = False
                self._lock.notify_all()
                self._lock.wait_for(lambda: bool(self._pending))
                pending, self._pending, self._busy = self._pending, {}, True
                presenter, followers = self.presenter, list(self.followers)
                listeners = list(self._listeners.values()) if pending.get("announce") else []
            if presenter is not None and pending.get("join"):      # new roles: a full copy
                with presenter.lock:
                    pending["state"] = (presenter.robot, presenter.q.copy())
                pending["camera"] = _camera_view(presenter) or pending.get("camera")
            for follower in followers:
                with self._lock:
                    self._applying.add(follower)
                    back = follower in self.drifted and pending.get("state") is not None
                    if back:
                        self.drifted.discard(follower)
                try:
                    _apply(follower, pending.get("state"), pending.get("camera"))
                finally:
                    with self._lock:
                        self._applying.discard(follower)
                if back and not listeners and follower in self._listeners:
                    _guarded(self._listeners[follower])
            for listener in listeners:
                _guarded(listener)


def _apply(follower: LabSession, state: tuple | None, camera: tuple | None) -> None:
    """Give ``follower`` the presenter's robot and q, and its camera (each when given)."""
    if state is not None:
        robot, q = state
        _guarded(lambda: follower.set_q(q) if follower.robot is robot else follower.set_robot(robot, q))
    if camera is not None:
        _guarded(lambda: _set_camera(follower, camera))


def _guarded(action: Callable[[], object]) -> None:
    """Run one follower's update; a tab that went away meanwhile must not stop the others."""
    try:
        action()
    except Exception:                               # noqa: BLE001 - logged, the stage goes on
        _log.warning("presenter mode: a follower update failed", exc_info=True)


def _camera_view(session: LabSession) -> tuple | None:
    """(timestamp, position, look_at, up) of the tab's camera; None before the client reported one."""
    camera = session.client.camera
    try:
        return (float(camera.update_timestamp), np.array(camera.position), np.array(camera.look_at),
                np.array(camera.up_direction))
    except AssertionError:                          # viser: no camera state received yet
        return None


def _set_camera(follower: LabSession, view: tuple) -> None:
    _, position, look_at, up = view
    camera = follower.client.camera
    try:
        with follower.client.atomic():
            camera.position = position              # moves look_at along: set it after
            camera.look_at = look_at
            camera.up_direction = up
    except (AssertionError, ValueError):            # the follower has not reported its camera yet
        pass
