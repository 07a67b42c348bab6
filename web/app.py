"""The lab: a viser server whose every browser tab gets its own :class:`~web.session.LabSession`.

``create_lab(host, port)`` returns at once (viser serves from its own thread); ``robolab serve``
starts it beside the REST API. Each tab shows a title bar with the language (EN/FR) and the
presentation (large text) switches, the robot in 3D, and one GUI tab per panel of
``web.panels.PANELS``.
"""
from __future__ import annotations

import html
import json
import math
import threading
import weakref
from typing import Callable

import viser

from server.models.arm import geometric
from server.models.presets import list_presets, load_preset
from web.display import note_html
from web.i18n import t
from web.page import add_tab_watch
from web.panels import PANELS
from web.presenter import Stage
from web.scene import RobotDrawing, characteristic_length, frame_camera
from web.session import LabSession, Language
from web.state_controls import add_state_controls
from web.widgets import set_value

DEFAULT_PRESET = "puma560"
LANGUAGES: dict[str, Language] = {"English": "en", "Français": "fr"}
BRAND_COLOR = (40, 90, 160)
# Projector theme: the panel's text and controls, and the scene labels, grow by this factor.
PRESENTATION_ZOOM = 1.4
# Mantine sizes its fonts, inputs and spacing in rem × --mantine-scale: scaling that variable makes every control
# larger while the page keeps its layout (a CSS zoom of the panel moved it off-screen and shifted the canvas).
# viser bounds the panel's scroll area by a height in rem, which that scale would grow past the window: bound it by
# the window instead (the element holding the panel's ScrollArea), so every control stays reachable. The number
# inputs drop their spin arrows, which took the room of their digits (a vector's three boxes read "0.0" for 0.02).
_PRESENTATION_CSS = (
    "<style>:root {--mantine-scale: %s !important;}"
    " .mantine-Paper-root div:has(> div > .mantine-ScrollArea-root) {max-height: calc(100vh - 100px) !important;}"
    " .mantine-NumberInput-controls {display: none !important;}"
    " .mantine-NumberInput-input {padding-right: 0.3em !important;}"
    "</style>" % PRESENTATION_ZOOM
)

_sessions: weakref.WeakKeyDictionary[viser.ViserServer, dict[int, LabSession]] = weakref.WeakKeyDictionary()
_stages: weakref.WeakKeyDictionary[viser.ViserServer, Stage] = weakref.WeakKeyDictionary()


def sessions(server: viser.ViserServer) -> dict[int, LabSession]:
    """The live sessions of a lab server, by viser client id (tests read them)."""
    return _sessions.setdefault(server, {})


def stage(server: viser.ViserServer) -> Stage:
    """Who presents and who follows on a lab server (presenter mode)."""
    return _stages.setdefault(server, Stage())


def create_lab(host: str = "127.0.0.1", port: int = 8080, presenter_key: str | None = None) -> viser.ViserServer:
    """Start the lab's viser server on host:port (non-blocking) and return it.

    ``presenter_key``: when set, a tab presents only once the instructor's key is typed beside "Present this tab"
    (``web.presenter.presenter_key_from_env()`` gives ``$ROBOLAB_PRESENTER_KEY`` or a new random key)."""
    server = viser.ViserServer(host=host, port=port, label="Robot Modeling Lab", verbose=False)
    server.scene.set_up_direction("+z")
    list_presets()  # load (and check) every preset now, so the first browser tab opens at once
    live = sessions(server)
    lock = threading.Lock()
    presenting = stage(server)
    presenting.key = presenter_key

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
            control_width="large" if session.presentation else "medium",   # the larger text needs the room
            brand_color=BRAND_COLOR,
            show_share_button=False,
        )
        client.gui.set_panel_label(t(session, "app.title"))
        client.gui.add_markdown(f"**{t(session, 'app.title')}**")
        client.gui.add_html(_page_title(session))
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

        session.tab_keys = [key for key, _ in PANELS]
        add_state_controls(session)
        _attach_drawing(session)
        tabs = client.gui.add_tab_group()
        for key, build in PANELS:
            build(session, tabs.add_tab(t(session, f"tab.{key}")))
        add_tab_watch(session, {t(session, f"tab.{key}"): key for key in session.tab_keys})


def _presenter_controls(session: LabSession, st: Stage) -> None:
    """The "present" and "follow" switches of a tab (and the instructor's key, when the lab has one), and a line
    saying who presents, or that this follower has drifted from the presenter."""
    client = session.client
    key = _key_input(session) if st.key is not None else None
    present = client.gui.add_checkbox(t(session, "app.present"), st.presenter is session)
    follow = client.gui.add_checkbox(t(session, "app.follow"), session in st.followers)
    status = client.gui.add_html("")
    syncing = {"on": False, "refused": False}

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
        elif following and session in st.drifted:
            text = t(session, "app.drifted")
        elif following:
            text = t(session, "app.following") if st.presenter is not None else t(session, "app.no_presenter")
        else:
            text = t(session, "app.wrong_key") if syncing["refused"] else ""
        level = "error" if syncing["refused"] and not presenting else "warning" if session in st.drifted else "info"
        status.content = note_html(text, level=level, testid="presenter-status") if text else ""

    def start_presenting(s: LabSession) -> None:
        syncing["refused"] = not st.present(s, None if key is None else key.value)
        if syncing["refused"]:
            refresh()

    def switch(box: viser.GuiCheckboxHandle, on: Callable[[LabSession], None], off: Callable[[LabSession], None]) -> None:
        """A user's tick calls ``on(session)``, un-tick ``off(session)``; ``refresh``'s own updates call nothing."""
        box.on_update(lambda _: None if syncing["on"] else (on if box.value else off)(session))

    switch(present, start_presenting, st.stop_presenting)
    switch(follow, st.follow, st.unfollow)
    st.on_presenter_change(session, refresh)
    st.attach(session)
    refresh()


def _key_input(session: LabSession) -> viser.GuiTextHandle:
    """The instructor's key: a text input whose characters are masked like a password's."""
    box = session.client.gui.add_text(t(session, "app.presenter_key"), "", hint=t(session, "app.key_needed"))
    session.client.gui.add_html(f"<style>[id='{box._impl.uuid}'] {{-webkit-text-security: disc;}}</style>")
    return box


def _page_title(session: LabSession) -> str:
    """HTML that sets the browser tab's title to the lab's, in the session's language (viser's page says "Viser")."""
    title = html.escape(json.dumps(t(session, "app.title")), quote=True)
    return f"<img src='data:,' alt='' style='display:none' onerror=\"document.title = {title}\">"


def redraw_robot(session: LabSession) -> None:
    """Draw the session's robot at q under the "robot" layer (replacing the previous drawing).

    Everything is computed and drawn before the previous drawing goes: if drawing the robot fails, the nodes
    already added are removed (``RobotDrawing`` cleans up after itself) and the previous drawing stays."""
    size = characteristic_length(session.robot)
    ground = dict(width=4 * size, height=4 * size, cell_size=_round_length(size / 10),
                  section_size=_round_length(size / 2), position=(0.0, 0.0, _ground_height(session)))
    session.layer("robot")
    previous = session.drawing
    prefix = "/robot/arm_b" if previous is not None and previous.prefix == "/robot/arm" else "/robot/arm"
    drawing = RobotDrawing(  # on failure it removes its own nodes and raises: the previous drawing stays, whole
        session.client.scene, prefix, session.robot, session.q,
        show_frames=session.show_frames, show_labels=session.show_labels,
        label_scale=PRESENTATION_ZOOM if session.presentation else 1.0,
    )
    if previous is not None:
        previous.remove()
    session.drawing = drawing
    session.client.scene.add_grid("/robot/ground", **ground)  # type: ignore[arg-type]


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
    """The 1-2-5 grid spacing (m) nearest below ``length`` (> 0), robust to float noise: 0.0999…9 gives 0.1."""
    length = max(float(length), 1e-6)
    exponent = math.floor(math.log10(length))
    candidates = [step * 10.0 ** e for e in (exponent - 1, exponent, exponent + 1) for step in (1.0, 2.0, 5.0)]
    return max(c for c in candidates if c <= length * (1.0 + 1e-9))
