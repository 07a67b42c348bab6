"""The lab's wire (issue 15, item 5): once the page has said which tab it shows, a slider move sends the frames'
poses and the open tab's numbers, not every tab's; a hidden tab's numbers go when it opens. A websocket client
speaks viser's protocol in place of the browser (``tests/lab_wire.py``); the page's open-tab report is the message
its script sends (``web.page.add_tab_watch``)."""
from __future__ import annotations

import time

import numpy as np
import pytest

from tests.lab_wire import Derivations, WireClient, free_port, record_widgets

#: Quiet time (s) that ends an event here: longer than the bench's, a loaded machine may pause between messages.
QUIET_S = 0.8


@pytest.fixture
def wired_lab():
    from web.app import create_lab, sessions

    widgets, stop = record_widgets()
    derivations = Derivations()
    server = create_lab(host="127.0.0.1", port=free_port())
    client = WireClient(server.get_port())
    deadline = time.monotonic() + 60
    while not sessions(server) and time.monotonic() < deadline:
        time.sleep(0.05)
    derivations.wait()                                       # its answer goes at once, whatever the tab
    client.wait_quiet(0.0, quiet_s=1.0)
    stop()
    derivations.stop()
    yield client, widgets, next(iter(sessions(server).values()))
    client.close()
    server.stop()


def _move(client: WireClient, uuid: str, degrees: float) -> int:
    """Bytes the server sends for one slider move."""
    start = time.perf_counter()
    client.send_value(uuid, degrees)
    client.wait_quiet(start, quiet_s=QUIET_S)
    return client.bytes_since(start)


def _open(client: WireClient, widgets: dict, title: str) -> int:
    """The page's report that the tab ``title`` is open; the bytes the server sends for it."""
    watch = next(handles[-1] for label, handles in widgets.items() if label.startswith("robolab-open-tab-"))
    return _move(client, watch._impl.uuid, title)  # type: ignore[arg-type]


def test_a_slider_move_sends_the_open_tabs_numbers_only_and_a_hidden_tab_catches_up_when_opened(wired_lab):
    client, widgets, session = wired_lab
    slider = widgets["q1 (°)"][0]._impl.uuid               # the Geometric tab's q1
    every_tab = _move(client, slider, 10.0)                  # the page has not said which tab is open: all tabs
    assert session.open_tab is None and every_tab > 5000
    _open(client, widgets, "Geometric")
    assert session.open_tab == "geometric"
    moves = [_move(client, slider, value) for value in (12.0, 14.5, 17.0)]
    np.testing.assert_allclose(session.q[0], np.radians(17.0))
    assert max(moves) < 0.5 * every_tab, (moves, every_tab)  # the other tabs' numbers stay off the wire
    # the Dynamics tab opens: its numbers (τ, A, C, g at the new q) go now, once
    assert _open(client, widgets, "Dynamics") > 1500
    assert session.open_tab == "dynamics"
    assert _open(client, widgets, "Dynamics") == 0           # the same tab again: nothing
    assert _open(client, widgets, "no such tab") == 0 and session.open_tab == "dynamics"
