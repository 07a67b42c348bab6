"""The state of one browser tab of the lab, and the contract every panel follows.

One :class:`LabSession` exists per connected browser tab (viser client); the app creates it in
``server.on_client_connect``. Two tabs therefore hold independent robots and configurations.

What a session holds
    ``client``    the viser ``ClientHandle``: ``client.gui`` for widgets, ``client.scene`` for 3D.
    ``robot``     the current ``server.models.robot.Robot`` (never edited in place: it is frozen;
                  build a new one with ``robot_from_dict`` / ``with_joints`` and call ``set_robot``).
    ``q``         the joint configuration, ``np.ndarray`` of shape (n,), SI units
                  (rad for a revolute joint σ_i = 0, m for a prismatic joint σ_i = 1).
    ``language``  ``"en"`` or ``"fr"``; labels come from ``web.i18n.t(session, key)``.
    ``presentation``  True when the large-text projector theme is on.
    ``show_frames``, ``show_labels``  whether the frames R_i and their labels are drawn.
    ``drawing``   the app's ``web.scene.RobotDrawing`` of the robot at q (read its ``size`` and
                  ``axes_length`` to scale your own glyphs; do not move it yourself).
    ``stage``     the lab's ``web.presenter.Stage`` (presenter mode), None outside a lab server.
    ``trajectory_view``, ``mobile_view``  set by those panels' ``build`` (None before): what they show (the
                  result, the marker, the run), read by the UI tests to compare the page with the models.

How panels talk to each other
    A panel never calls another panel. It changes the shared state with ``set_robot(robot)`` or
    ``set_q(q)`` and reacts to the others with ``on_robot_change(cb)`` / ``on_q_change(cb)``;
    a callback receives the session. ``set_robot(robot, q=None)`` sets ``q`` (default: the
    robot's home configuration, 0 where the limits allow it; the Robot panel passes the old q
    when it edits a cell) and fires only the robot callbacks: they must redraw with the new q. It is atomic: when a callback
    raises, the previous robot and q are restored (the callbacks run again) and ``RobotChangeError`` is raised.
    ``set_q`` with an unchanged ``q`` (within ``Q_ECHO_TOLERANCE``) fires nothing, so a slider that
    echoes a rounded value back cannot loop. Still, guard your own echo: assigning
    ``handle.value`` from Python runs that widget's ``on_update`` synchronously, so set a
    "syncing" flag while you copy q into your widgets (``web.widgets.JointSliders`` does it for the q sliders).
    Callbacks run synchronously in the thread that made the change, under ``session.lock``.

The open tab
    The page reports the tab it shows (``web.page``): ``open_tab`` and ``on_tab_change(cb)``. A panel whose numbers
    follow q refreshes them only while its tab is open (``shows(key)``) and once more when it opens
    (``when_shown(key, refresh)``): a slider move sends the numbers of the tab in view, not of all eleven.

Scene nodes
    Each panel draws under its own scene-name prefix, ``session.layer(key)`` (``"/<key>"``), a
    frame whose visibility hides or shows everything the panel drew. viser 1.1.1 reports no
    event when the active tab changes, so a panel that wants its drawing hidden offers its own
    "show in 3D" checkbox bound to ``session.layer(key).visible``.

Rebuilds
    Switching the language rebuilds the whole GUI: the app calls ``clear_callbacks()``, removes
    the tab group and calls every panel's ``build`` again. A panel must therefore register its
    callbacks inside ``build`` only, and must not keep module-level state about a session. A
    thread a panel starts (a replay) reads ``gui_generation`` when it starts and ends when it
    changes: the rebuilt panel's Stop could not reach it (``web.widgets.Replay`` does so).
"""
from __future__ import annotations

import contextlib
import logging
import threading
from typing import TYPE_CHECKING, Callable, ContextManager, Literal

import numpy as np

if TYPE_CHECKING:
    import viser

    from server.models.robot import Robot
    from web.panels.mobile.view import MobileView
    from web.panels.trajectory import TrajectoryView
    from web.presenter import Stage
    from web.scene import RobotDrawing

_log = logging.getLogger(__name__)
Language = Literal["en", "fr"]
#: A change of q below this (rad or m, per joint) is a widget echoing rounded values: ignored.
Q_ECHO_TOLERANCE = 1e-7
SessionCallback = Callable[["LabSession"], None]


class RobotChangeError(Exception):
    """A new robot could not be shown; the session is back on its previous robot and q."""

    def __init__(self, robot: Robot, cause: Exception) -> None:
        super().__init__(f"{robot.name or 'robot'}: {cause}")
        self.robot, self.cause = robot, cause


class LabSession:
    """Robot, configuration q and display preferences of one browser tab."""

    def __init__(self, client: viser.ClientHandle, robot: Robot, language: Language = "en") -> None:
        self.client = client
        self.robot = robot
        self.q = robot.q_home()
        self.language: Language = language
        self.presentation = False
        self.show_frames = True
        self.show_labels = True
        self.drawing: RobotDrawing | None = None
        self.stage: Stage | None = None
        self.lock = threading.RLock()
        self._robot_callbacks: list[SessionCallback] = []
        self._q_callbacks: list[SessionCallback] = []
        self._layers: dict[str, viser.FrameHandle] = {}
        #: Counts the GUI builds: a replay loop started by one build stops when it changes (a rebuild).
        self.gui_generation = 0
        #: The keys of the lab's tabs in their order (``web.panels.PANELS``), for the lab state codes.
        self.tab_keys: list[str] = []
        #: The tab the last restored lab state code names (viser 1.1.1 cannot select a tab from the server).
        self.restored_tab: str | None = None
        #: The page's address as the page reported it (``web.page``; None until it does): the base of lab links.
        self.page_url: str | None = None
        #: The key of the tab the page shows, as the page reports it (``web.page``); None until it does.
        self.open_tab: str | None = None
        self._tab_callbacks: list[SessionCallback] = []
        #: What the Trajectory panel shows (its result, time and marker); the UI tests read it.
        self.trajectory_view: TrajectoryView | None = None
        #: What the Mobile panel shows (vehicle, run, frame, drawing); the panel's rebuild and the UI tests read it.
        self.mobile_view: MobileView | None = None

    def set_robot(self, robot: Robot, q: np.ndarray | None = None) -> None:
        """Replace the robot and set q (default: its home configuration); fire the robot callbacks.

        The change is all or nothing: if a callback raises (a panel or the drawing cannot show the new robot),
        the previous robot and q come back, every callback runs again for them, and :class:`RobotChangeError`
        (carrying the cause) is raised for the caller to show."""
        with self.lock:
            previous_robot, previous_q = self.robot, self.q
            home = robot.q_home()
            if q is not None and np.size(q) == robot.dof:
                home = np.clip(np.asarray(q, dtype=float).reshape(-1), robot.q_lower, robot.q_upper)
            self.robot, self.q = robot, home
            try:
                for callback in list(self._robot_callbacks):
                    callback(self)
            except Exception as error:  # noqa: BLE001 - undone, then reported to the caller
                self.robot, self.q = previous_robot, previous_q
                for callback in list(self._robot_callbacks):
                    try:
                        callback(self)
                    except Exception:  # noqa: BLE001 - the previous robot was shown before: keep going
                        _log.warning("restoring the previous robot: a callback failed", exc_info=True)
                raise RobotChangeError(robot, error) from error

    def set_q(self, q: np.ndarray) -> None:
        """Set the configuration q (n,) in SI units, clipped into the joint limits; fire the q callbacks."""
        with self.lock:
            q = np.asarray(q, dtype=float).reshape(-1)
            if q.shape != self.q.shape:
                raise ValueError(f"q has {q.size} values, the robot has {self.robot.dof} joints")
            q = np.clip(q, self.robot.q_lower, self.robot.q_upper)
            if np.allclose(q, self.q, rtol=0.0, atol=Q_ECHO_TOLERANCE):
                return
            self.q = q
            with self._atomic():        # one window for the frames' poses and the numbers: one wake-up, one frame
                for callback in list(self._q_callbacks):
                    callback(self)

    def _atomic(self) -> ContextManager[None]:
        """viser's ``client.atomic()``: the messages queued inside go out together (a stand-in client has none)."""
        atomic = getattr(self.client, "atomic", None)
        return atomic() if callable(atomic) else contextlib.nullcontext()

    def shows(self, key: str) -> bool:
        """True when the tab ``key`` is the page's open tab, or the page has not said which one is (then every tab
        is kept up to date, as if all were open)."""
        return self.open_tab is None or self.open_tab == key

    def set_open_tab(self, key: str) -> None:
        """The page now shows the tab ``key``: fire the tab callbacks (once per change)."""
        with self.lock:
            if key == self.open_tab:
                return
            self.open_tab = key
            for callback in list(self._tab_callbacks):
                callback(self)

    def on_tab_change(self, callback: SessionCallback) -> SessionCallback:
        """Register ``callback(session)``, called when the page opens another tab (``open_tab``)."""
        self._tab_callbacks.append(callback)
        return callback

    def when_shown(self, key: str, refresh: SessionCallback) -> SessionCallback:
        """``refresh`` as a q callback that runs it now when the tab ``key`` is open (``shows``), else once that
        tab opens: the numbers of a hidden tab cross the wire only when looked at (issue 15, "the lab's wire")."""
        stale = {"on": False}

        def now_or_when_opened(session: LabSession) -> None:
            stale["on"] = not session.shows(key)
            if not stale["on"]:
                refresh(session)

        def opened(session: LabSession) -> None:
            if stale["on"] and session.shows(key):
                stale["on"] = False
                refresh(session)

        self.on_tab_change(opened)
        return now_or_when_opened

    def on_robot_change(self, callback: SessionCallback) -> SessionCallback:
        """Register ``callback(session)``, called after each ``set_robot``. Usable as a decorator."""
        self._robot_callbacks.append(callback)
        return callback

    def on_q_change(self, callback: SessionCallback) -> SessionCallback:
        """Register ``callback(session)``, called after each change of q. Usable as a decorator."""
        self._q_callbacks.append(callback)
        return callback

    def clear_callbacks(self) -> None:
        """Forget every registered callback and end the loops of the old GUI (before the GUI is rebuilt)."""
        self._robot_callbacks.clear()
        self._q_callbacks.clear()
        self._tab_callbacks.clear()
        self.gui_generation += 1

    def layer_keys(self) -> tuple[str, ...]:
        """The keys of the layers drawn so far (``"robot"`` and each panel's that called :meth:`layer`)."""
        return tuple(self._layers)

    def layer(self, key: str) -> viser.FrameHandle:
        """The scene node ``"/<key>"`` under which panel ``key`` draws; toggle its ``visible``."""
        handle = self._layers.get(key)
        if handle is None:
            handle = self.client.scene.add_frame(f"/{key}", show_axes=False)
            self._layers[key] = handle
        return handle
