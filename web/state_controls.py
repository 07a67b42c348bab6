"""The top controls' "Lab state" folder (issue 16, "export this lab state"): a code and a link for the robot, q and a
tab; the link re-opens them in a fresh browser tab, the code is pasted back in Robot › Restore a lab state.

The link is the lab page's own address (which the page reports, ``web.page``) with ``?lab=<code>``: the page that
opens it reports its address in turn, and the state is restored and its tab opened. The tab is the one picked in
the folder: viser 1.1.1 does not tell the server which tab is open.
"""
from __future__ import annotations

import html
from typing import TYPE_CHECKING

import viser

from server.models.core.errors import ModelInputError
from web.display import joints_to_display, note_html, reason_text
from web.i18n import t
from web.lab_state import LabState, decode_state, encode_state
from web.page import add_url_probe, open_tab, state_in_url, state_link
from web.session import RobotChangeError
from web.widgets import set_value

if TYPE_CHECKING:
    from web.session import LabSession


def apply_state(session: LabSession, code: str) -> LabState:
    """Set the robot and q of a lab state ``code`` and open its tab in the page; raises ``ModelInputError`` (a
    damaged code, unknown robot or tab: nothing changes) or ``RobotChangeError`` (the robot could not be shown: the
    previous one is back)."""
    with session.lock:
        state = decode_state(code, session.tab_keys)
        session.set_robot(state.robot, q=state.q)
        session.restored_tab = state.tab
        open_tab(session, t(session, f"tab.{state.tab}"))
        return state


def restored_text(session: LabSession, state: LabState) -> str:
    """"Restored: <robot>, q = (…), tab «…»" in the session's language (q in ° | m)."""
    shown = ", ".join(f"{v:.4g}" for v in joints_to_display(session.q, session.robot.sigma))
    return t(session, "robot.restored", robot=session.robot.name or "robot", q=f"({shown})",
             tab=t(session, f"tab.{state.tab}"))


def _from_page_url(session: LabSession, url: str) -> None:
    """The page reported its URL: remember it for the links, and restore the state a lab link carries."""
    session.page_url = url
    code = state_in_url(url)
    if code is None:
        return
    client = session.client
    try:
        state = apply_state(session, code)
    except ModelInputError as exc:
        client.add_notification(t(session, "app.state_link_refused"), reason_text(session, exc.reason),
                                color="red", auto_close_seconds=20.0)
        return
    except RobotChangeError as exc:
        client.add_notification(t(session, "app.state_link_refused"), str(exc.cause), color="red",
                                auto_close_seconds=20.0)
        return
    client.add_notification(t(session, "app.state_link_opened"), restored_text(session, state),
                            auto_close_seconds=10.0)


def add_state_controls(session: LabSession) -> None:
    """The folder "Lab state": the tab to re-open, Export, the code and the link; and, on the page's first build,
    the probe that learns the page's URL (and restores the state of a lab link)."""
    gui = session.client.gui
    titles = {t(session, f"tab.{key}"): key for key in session.tab_keys}
    with gui.add_folder(t(session, "app.state"), expand_by_default=False):
        restored = t(session, f"tab.{session.restored_tab}") if session.restored_tab in session.tab_keys else None
        tab = gui.add_dropdown(t(session, "app.state_tab"), tuple(titles), initial_value=restored)
        export = gui.add_button(t(session, "app.state_export"))
        code = gui.add_text(t(session, "app.state_code"), "")
        link = gui.add_text(t(session, "app.state_link"), "")
        opener = gui.add_html("")
        gui.add_html(note_html(t(session, "app.state_hint")))

    def _export(_: viser.GuiEvent) -> None:
        with session.lock:
            exported = encode_state(session.robot, session.q, titles[tab.value])
            set_value(code, exported)
            if session.page_url is None:  # the page has not reported its address (no script ran)
                set_value(link, "")
                opener.content = note_html(t(session, "app.state_no_link"), level="warning")
                return
            url = state_link(session.page_url, exported)
            set_value(link, url)
            opener.content = (f"<a data-testid='state-link' href='{html.escape(url, quote=True)}' target='_blank' "
                              f"rel='noopener'>{html.escape(t(session, 'app.state_open_link'))}</a>")

    export.on_click(_export)
    if session.page_url is None:
        add_url_probe(session, _from_page_url)
