"""What the server learns from the browser page itself, and what it asks the page to do: its address, and the tab
to open (issue 16, "an 'export this lab state' link that re-opens the same robot, q and tab").

viser 1.1.1 tells the server neither the page's URL nor the open tab, and cannot select a tab: its client builds the
websocket address from the page's address without the query string, no message carries the URL, ``ClientHandle``
has no field for it, and a tab group's active tab is the client's own state (no prop, no message sets it). What it
does allow: an HTML widget's event attributes run in the page (``web.app`` sets the page title so), a text widget
sends its value to the server when its input changes, and the tab strip is a tablist whose tabs open on Enter or a
click. So a short script reads ``location.href`` and types it into a hidden text widget (the server reads it in
``on_update``), and another presses the tab to open. Both run once per page (a re-mounted panel does not replay
them) and touch nothing of viser but the page's own DOM. A third script reports the open tab each time it changes
(``add_tab_watch``): the panels keep only the open tab's numbers up to date (``LabSession.when_shown``).
"""
from __future__ import annotations

import html
import json
import secrets
from typing import TYPE_CHECKING, Callable, Mapping, Sequence
from urllib.parse import parse_qs, urlsplit, urlunsplit

import viser

if TYPE_CHECKING:
    from web.session import LabSession

#: The query parameter of a lab link that carries a lab state code (``web.lab_state``).
STATE_PARAMETER = "lab"
#: A page URL longer than this is ignored (a lab state code is refused over 20 000 characters anyway).
MAX_URL_CHARS = 24_000
#: How long (ms) a script looks for the element it needs while the page lays out (every 50 ms).
FIND_FOR_MS = 10_000
#: The hidden widgets go last in the top controls (a row shows for a moment before its script hides it).
WATCH_ORDER = 1e9


def _script_html(body: str) -> str:
    """HTML that runs the JavaScript ``body`` once in this page (an image that fails to load at once; a nonce keeps
    a re-mounted widget from running it again). ``body`` sees ``find(pick, then)``: retries ``pick()`` every 50 ms
    until it returns an element, then calls ``then(element)``."""
    nonce = secrets.token_hex(8)
    script = (
        "(function(){var d=window.__robolab_done=window.__robolab_done||{};"
        f"if(d[{json.dumps(nonce)}])return;d[{json.dumps(nonce)}]=1;"
        "function find(pick,then){var n=0;(function look(){var e=pick();"
        f"if(e)then(e);else if(n++<{FIND_FOR_MS // 50})setTimeout(look,50);}})();}}"
        f"{body}}})()"
    )
    return f"<img src='data:,' alt='' style='display:none' onerror=\"{html.escape(script, quote=True)}\">"


def url_probe_html(token: str) -> str:
    """The script that types the page's URL into the text input whose value is ``token`` (and hides its row)."""
    return _script_html(
        f"find(function(){{return [].find.call(document.querySelectorAll('input'),"
        f"function(e){{return e.value==={json.dumps(token)};}});}},function(e){{"
        "var row=e.closest('.mantine-Flex-root');if(row&&row.parentElement)row.parentElement.style.display='none';"
        "Object.getOwnPropertyDescriptor(HTMLInputElement.prototype,'value').set.call(e,location.href);"
        "e.dispatchEvent(new Event('input',{bubbles:true}));});"
    )


def open_tab_html(title: str) -> str:
    """The script that opens the lab's tab titled ``title`` (a click for a plain tab strip, Enter for viser's
    dockable one)."""
    return _script_html(
        f"find(function(){{return [].find.call(document.querySelectorAll('[role=tab]'),"
        f"function(e){{return e.textContent.trim()==={json.dumps(title)};}});}},function(e){{"
        "e.focus();e.click();e.dispatchEvent(new KeyboardEvent('keydown',{key:'Enter',bubbles:true}));});"
    )


def tab_watch_html(token: str, titles: Sequence[str]) -> str:
    """The script that types the title of the open tab (one of ``titles``) into the text input labelled ``token``
    (its row hidden) whenever the page opens another tab: a MutationObserver on the tabs' ``aria-selected``."""
    return _script_html(
        f"var T={json.dumps(token)},names={json.dumps(list(titles))},last=null,set="
        "Object.getOwnPropertyDescriptor(HTMLInputElement.prototype,'value').set;"
        "function input(){var l=[].find.call(document.querySelectorAll('label'),function(e){"
        "return e.textContent===T;});var row=l&&l.closest('.mantine-Flex-root');"
        "if(row&&row.parentElement)row.parentElement.style.display='none';return row&&row.querySelector('input');}"
        "function report(){var tab=[].find.call(document.querySelectorAll('[role=tab][aria-selected=true]'),"
        "function(e){return names.indexOf(e.textContent.trim())>=0;});var e=input();"
        "if(!tab||!e)return;var v=tab.textContent.trim();if(v===last)return;last=v;"
        "set.call(e,v);e.dispatchEvent(new Event('input',{bubbles:true}));}"
        "find(input,function(){new MutationObserver(report).observe(document.body,"
        "{subtree:true,attributes:true,attributeFilter:['aria-selected']});report();});"
    )


def add_tab_watch(session: LabSession, titles: Mapping[str, str]) -> viser.GuiTextHandle:
    """A hidden text widget the page fills with the title of its open tab (``titles``: title → key); the key goes
    to ``session.set_open_tab`` (under the session's lock). Returns the widget."""
    gui = session.client.gui
    token = f"robolab-open-tab-{secrets.token_hex(6)}"
    box = gui.add_text(token, "", order=WATCH_ORDER)
    gui.add_html(tab_watch_html(token, tuple(titles)), order=WATCH_ORDER)

    def _reported(_: viser.GuiEvent) -> None:
        key = titles.get(box.value)
        if key is not None:
            session.set_open_tab(key)

    box.on_update(_reported)
    return box


def add_url_probe(session: LabSession, on_url: Callable[[LabSession, str], None]) -> viser.GuiTextHandle:
    """A hidden text widget the page fills with its own URL; ``on_url(session, url)`` runs once it arrives (under
    the session's lock), and the widget goes. Returns the widget."""
    gui = session.client.gui
    token = f"robolab-page-url-{secrets.token_hex(6)}"
    box = gui.add_text("\u2060", token)  # an invisible label: the row is hidden by the script anyway
    script = gui.add_html(url_probe_html(token))

    def _reported(_: viser.GuiEvent) -> None:
        url = box.value
        if url == token or not url.startswith(("http://", "https://")) or len(url) > MAX_URL_CHARS:
            return
        box.visible = script.visible = False
        with session.lock:
            on_url(session, url)

    box.on_update(_reported)
    return box


def open_tab(session: LabSession, title: str) -> viser.GuiHtmlHandle:
    """Ask the page to open the tab titled ``title`` (it runs once; a rebuilt GUI forgets it)."""
    return session.client.gui.add_html(open_tab_html(title))


def state_in_url(url: str) -> str | None:
    """The lab state code a lab link carries (``?lab=<code>``), or None."""
    values = parse_qs(urlsplit(url).query).get(STATE_PARAMETER)
    return values[0] if values else None


def state_link(page_url: str, code: str) -> str:
    """The link that re-opens ``code``'s state: the lab's page address with ``?lab=<code>`` (base64url: no
    escaping), any other query or fragment dropped."""
    scheme, netloc, path, _, _ = urlsplit(page_url)
    return urlunsplit((scheme, netloc, path or "/", f"{STATE_PARAMETER}={code}", ""))
