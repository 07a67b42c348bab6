"""The lab link's address (``web.page``): the page's own address with ``?lab=<code>``, and back."""
from __future__ import annotations

import numpy as np

from server.models.presets import load_preset
from web.lab_state import decode_state, encode_state
from web.page import open_tab_html, state_in_url, state_link, url_probe_html


def test_a_link_is_the_page_address_with_the_code_and_gives_the_code_back() -> None:
    code = encode_state(load_preset("planar_2r"), [0.5, -0.25], "dynamics")
    link = state_link("http://192.168.1.20:8080/?lab=RML1.old&websocket=x#frag", code)
    assert link == f"http://192.168.1.20:8080/?lab={code}"
    assert state_in_url(link) == code
    state = decode_state(state_in_url(link) or "", ["robot", "dynamics"])
    assert state.robot.id == "planar_2r" and state.tab == "dynamics"
    np.testing.assert_array_equal(state.q, [0.5, -0.25])
    assert state_link("https://lab.example.org/robolab", "RML1.x") == "https://lab.example.org/robolab?lab=RML1.x"
    assert state_in_url("http://127.0.0.1:8080/") is None


def test_the_page_scripts_quote_what_they_look_for_and_run_once() -> None:
    probe = url_probe_html("robolab-page-url-abc")
    assert probe.startswith("<img src='data:,'") and "&quot;robolab-page-url-abc&quot;" in probe
    opener = open_tab_html('Dyn"amique <b>')
    assert '"' not in opener.split('onerror="', 1)[1][:-2] and "&lt;b&gt;" in opener
    assert open_tab_html("Robot") != open_tab_html("Robot")      # each carries its own once-only nonce
