"""Presenter mode: one browser tab presents, the tabs that follow it show its robot, its configuration q
and its camera (an instructor's projector tab followed on the students' screens).

One :class:`Stage` exists per lab server. ``present(session)`` makes a tab the presenter (the previous
presenter, if any, stops); ``follow(session)`` makes a tab copy the presenter now and at each change of
its robot, q or camera. A follower stays free to move its own joints between two changes of the
presenter. Every change runs in the presenter's thread; a follower's own lock is taken by its
``set_robot`` / ``set_q``, never the other way round, so two tabs cannot wait on each other.
"""
from __future__ import annotations

import threading
from typing import Callable

import numpy as np

from web.session import LabSession

Listener = Callable[[], None]


class Stage:
    """Who presents and who follows, on one lab server."""

    def __init__(self) -> None:
        self.presenter: LabSession | None = None
        self.followers: set[LabSession] = set()
        self._listeners: dict[LabSession, Listener] = {}
        self._lock = threading.Lock()

    # --- roles -----------------------------------------------------------------------------------

    def present(self, session: LabSession) -> None:
        """Make ``session`` the presenter; its followers copy it at once."""
        with self._lock:
            self.followers.discard(session)
            self.presenter = session
        self._announce()
        self.copy_robot(session)
        self.copy_camera(session)

    def stop_presenting(self, session: LabSession) -> None:
        with self._lock:
            if self.presenter is not session:
                return
            self.presenter = None
        self._announce()

    def follow(self, session: LabSession) -> None:
        """Make ``session`` a follower (a presenter cannot follow itself) and copy the presenter now."""
        with self._lock:
            if self.presenter is session:
                return
            self.followers.add(session)
            presenter = self.presenter
        if presenter is not None:
            _copy_robot(presenter, session)
            _copy_camera(presenter, session)
        self._announce()

    def unfollow(self, session: LabSession) -> None:
        with self._lock:
            if session not in self.followers:
                return
            self.followers.discard(session)
        self._announce()

    def leave(self, session: LabSession) -> None:
        """The tab closed: it neither presents nor follows any more."""
        with self._lock:
            self._listeners.pop(session, None)
        self.unfollow(session)
        self.stop_presenting(session)

    def on_presenter_change(self, session: LabSession, listener: Listener) -> None:
        """Call ``listener()`` whenever a tab starts or stops presenting or following (one listener per
        session: a GUI rebuild replaces it)."""
        with self._lock:
            self._listeners[session] = listener

    # --- copies ----------------------------------------------------------------------------------

    def copy_robot(self, source: LabSession) -> None:
        """``source`` changed its robot: its followers take the same robot and q."""
        for follower in self._followers_of(source):
            _copy_robot(source, follower)

    def copy_q(self, source: LabSession) -> None:
        """``source`` moved: its followers take its q."""
        for follower in self._followers_of(source):
            if follower.robot is source.robot:
                follower.set_q(source.q)
            else:                                   # the follower changed robot meanwhile: take it back
                _copy_robot(source, follower)

    def copy_camera(self, source: LabSession) -> None:
        """``source``'s camera moved: its followers look from the same place."""
        for follower in self._followers_of(source):
            _copy_camera(source, follower)

    def _followers_of(self, source: LabSession) -> list[LabSession]:
        with self._lock:
            return list(self.followers) if source is self.presenter else []

    def _announce(self) -> None:
        with self._lock:
            listeners = list(self._listeners.values())
        for listener in listeners:
            listener()


def _copy_robot(source: LabSession, follower: LabSession) -> None:
    if follower.robot is source.robot:
        follower.set_q(source.q)
    else:
        follower.set_robot(source.robot, source.q.copy())


def _copy_camera(source: LabSession, follower: LabSession) -> None:
    """Place the follower's camera where the presenter's is (nothing before both clients reported one)."""
    try:
        camera = source.client.camera
        position, look_at, up = np.array(camera.position), np.array(camera.look_at), np.array(camera.up_direction)
    except AssertionError:                          # viser: no camera state received yet
        return
    target = follower.client.camera
    try:
        with follower.client.atomic():
            target.position = position            # moves look_at along: set it after
            target.look_at = look_at
            target.up_direction = up
    except (AssertionError, ValueError):
        pass
