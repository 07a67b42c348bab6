"""The lab: a viser server whose every browser tab gets its own :class:`~web.session.LabSession`.

``create_lab(host, port)`` returns at once (viser serves from its own thread); ``robolab serve``
starts it beside the REST API. Each tab shows a title bar with the language (EN/FR) and the
presentation (large text) switches, the robot in 3D, and one GUI tab per panel of
``web.panels.PANELS``.
"""
from __future__ import annotations

import math
import threading
import weakref
from typing import Callable

import viser

from server.models.arm import geometric
from server.models.presets import list_presets, load_preset
from web.display import note_html
from web.i18n import t
from web.panels import PANELS
from web.presenter import Stage
from web.scene import RobotDrawing, characteristic_length, frame_camera
from web.session import LabSession, Language
from web.widgets import set_value

DEFAULT_PRESET = "puma560"
LANGUAGES: dict[str, Language] = {"English": "en", "Français": "fr"}
BRAND_COLOR = (40, 90, 160)
# Projector theme: the whole control panel and the scene labels grow by this factor.
PRESENTATION_ZOOM = 1.4
# Zoom the outermost panels only (a folder is a Paper inside the control panel's Paper).
_PRESENTATION_CSS = (
    "<style>.mantine-Paper-root:not(.mantine-Paper-root .mantine-Paper-root) {zoom: %s;}</style>"
    % PRESENTATION_ZOOM
)

_sessions: weakref.WeakKeyDictionary[viser.ViserServer, dict[int, LabSession]] = weakref.WeakKeyDictionary()
_stages: weakref.WeakKeyDictionary[viser.ViserServer, Stage] = weakref.WeakKeyDictionary()


def sessions(server: viser.ViserServer) -> dict[int, LabSession]:
    """The live sessions of a lab server, by viser client id (tests read them)."""
    return _sessions.setdefault(server, {})


def stage(server: viser.ViserServer) -> Stage:
    """Who presents and who follows on a lab server (presenter mode)."""
    return _stages.setdefault(server, Stage())


def create_lab(host: str = "127.0.0.1", port: int = 8080) -> viser.ViserServer:
    """Start the lab's viser server on host:port (non-blocking) and return it."""
    server = viser.ViserServer(host=host, port=port, label="Robot Modeling Lab", verbose=False)
    server.scene.set_up_direction("+z")
    list_presets()  # load (and check) every preset now, so the first browser tab opens at once
    live = sessions(server)
    lock = threading.Lock()
    presenting = stage(server)

    @server.on_client_connect
    def _connect(client: viser.ClientHandle) -> None:
        session = LabSession(client, load_preset(_default_preset()))
        session.stage = presenting
        with lock:
            live[client.client_id] = session
        build_gui(session)
        client.camera.on_update(lambda _: presenting.copy_camera(session))

    @server.on_client_disconnect
    def _disconnect(client: viser.ClientHandle) -> None:
        with lock:
            session = live.pop(client.client_id, None)
        if session is not None:
            presenting.leave(session)

    return server


def _default_preset() -> str:
    ids = [preset["id"] for preset in list_presets()]
    return DEFAULT_PRESET if DEFAULT_PRESET in ids else ids[0]


def build_gui(session: LabSession) -> None:
    """(Re)build the whole GUI and robot drawing of one browser tab, in its language."""
    with session.lock:
        client = session.client
        session.clear_callbacks()
        client.gui.reset()
        client.gui.configure_theme(
            control_width="medium",
            brand_color=BRAND_COLOR,
            show_share_button=False,
        )
        client.gui.add_markdown(f"**{t(session, 'app.title')}**")
        language = client.gui.add_dropdown(
            t(session, "app.language"),
            tuple(LANGUAGES),
            initial_value=next(k for k, v in LANGUAGES.items() if v == session.language),
        )
        presentation = client.gui.add_checkbox(t(session, "app.presentation"), session.presentation)
        frames = client.gui.add_checkbox(t(session, "app.frames"), session.show_frames)
        labels = client.gui.add_checkbox(t(session, "app.labels"), session.show_labels)
        if session.presentation:
            client.gui.add_html(_PRESENTATION_CSS)

        @language.on_update
        def _language(_: viser.GuiEvent) -> None:
            if LANGUAGES[language.value] != session.language:
                session.language = LANGUAGES[language.value]
                build_gui(session)

        @presentation.on_update
        def _presentation(_: viser.GuiEvent) -> None:
            if presentation.value != session.presentation:
                session.presentation = presentation.value
                build_gui(session)

        def _frames_or_labels(_: viser.GuiEvent) -> None:
            with session.lock:
                if (frames.value, labels.value) != (session.show_frames, session.show_labels):
                    session.show_frames, session.show_labels = frames.value, labels.value
                    redraw_robot(session)

        frames.on_update(_frames_or_labels)
        labels.on_update(_frames_or_labels)
        if session.stage is not None:
            _presenter_controls(session, session.stage)

        _attach_drawing(session)
        tabs = client.gui.add_tab_group()
        for key, build in PANELS:
            build(session, tabs.add_tab(t(session, f"tab.{key}")))


def _presenter_controls(session: LabSession, st: Stage) -> None:
    """The "present" and "follow" switches of a tab, and a line saying who presents."""
    client = session.client
    present = client.gui.add_checkbox(t(session, "app.present"), st.presenter is session)
    follow = client.gui.add_checkbox(t(session, "app.follow"), session in st.followers)
    status = client.gui.add_html("")
    syncing = {"on": False}

    def refresh() -> None:
        """Show the tab's role (the stage calls it whenever a tab starts or stops presenting or following)."""
        presenting, following = st.presenter is session, session in st.followers
        syncing["on"] = True                       # the switches' callbacks run now: not a user's click
        try:
            set_value(present, presenting)
            set_value(follow, following)
        finally:
            syncing["on"] = False
        if presenting:
            text = t(session, "app.presenting", n=len(st.followers))
        elif following:
            text = t(session, "app.following") if st.presenter is not None else t(session, "app.no_presenter")
        else:
            text = ""
        status.content = note_html(text, testid="presenter-status") if text else ""

    def switch(box: viser.GuiCheckboxHandle, on: Callable[[LabSession], None], off: Callable[[LabSession], None]) -> None:
        """A user's tick calls ``on(session)``, un-tick ``off(session)``; ``refresh``'s own updates call nothing."""
        box.on_update(lambda _: None if syncing["on"] else (on if box.value else off)(session))

    switch(present, st.present, st.stop_presenting)
    switch(follow, st.follow, st.unfollow)
    st.on_presenter_change(session, refresh)
    st.attach(session)
    refresh()


def redraw_robot(session: LabSession) -> None:
    """Draw the session's robot at q under the "robot" layer (replacing the previous drawing)."""
    if session.drawing is not None:
        session.drawing.remove()
    session.layer("robot")
    session.drawing = RobotDrawing(
        session.client.scene, "/robot/arm", session.robot, session.q,
        show_frames=session.show_frames, show_labels=session.show_labels,
        label_scale=PRESENTATION_ZOOM if session.presentation else 1.0,
    )
    size = session.drawing.size
    session.client.scene.add_grid(
        "/robot/ground", width=4 * size, height=4 * size, cell_size=_round_length(size / 10),
        section_size=_round_length(size / 2), position=(0.0, 0.0, _ground_height(session)),
    )


def _attach_drawing(session: LabSession) -> None:
    """Draw the session's robot and keep it in step with robot and q; frame it when a new robot comes."""
    framed_robot = {"key": (session.robot.id, session.robot.name, session.robot.dof)}

    def on_robot(s: LabSession) -> None:
        redraw_robot(s)
        key = (s.robot.id, s.robot.name, s.robot.dof)
        if key != framed_robot["key"]:  # a new robot, not an edited cell: show all of it
            framed_robot["key"] = key
            frame_camera(s.client, s.robot, s.q)

    first_build = session.drawing is None
    redraw_robot(session)
    if first_build:  # frame the robot as soon as the client has reported its camera
        framed = {"done": False}

        def frame_once(_: object = None) -> None:
            with session.lock:
                if not framed["done"] and _camera_reported(session.client.camera):
                    framed["done"] = True
                    frame_camera(session.client, session.robot, session.q)

        session.client.camera.on_update(frame_once)
        frame_once()
    session.on_robot_change(on_robot)
    session.on_q_change(_move_drawing)


def _move_drawing(session: LabSession) -> None:
    """Pose the robot's drawing at the session's q."""
    if session.drawing is not None:
        session.drawing.update(session.q)


def _camera_reported(camera: viser.CameraHandle) -> bool:
    """True once the client has sent its camera state (viser asserts on reads before that)."""
    try:
        return camera.update_timestamp != 0.0
    except AssertionError:
        return False


def _ground_height(session: LabSession) -> float:
    """z (m) of the ground grid: just below the base and below the robot at its current q."""
    model = geometric.forward(session.robot, session.q)
    lowest = min(float(session.robot.base[2, 3]), float(model.frames[:, 2, 3].min()), float(model.T[2, 3]))
    return lowest - 0.05 * characteristic_length(session.robot)


def _round_length(length: float) -> float:
    """The 1-2-5 grid spacing (m) nearest below ``length``."""
    decade = 10.0 ** math.floor(math.log10(length))
    return max(step * decade for step in (1.0, 2.0, 5.0) if step * decade <= length)
