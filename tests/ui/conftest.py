"""Fixtures for the lab's browser tests (headless Chromium through pytest-playwright).

- ``lab``: one lab server for the whole test session (``web.app.create_lab`` in this process,
  on a free port, environment map off so software rendering does not stall).
- ``lab_page``: a new browser tab on the lab (so a fresh ``LabSession``), returned once the
  websocket is connected and the GUI is shown; tabs share one browser context (``lab_context``). ``lab_page.session`` is the server-side session
  of that tab: read ``session.robot`` / ``session.q`` to check what the page shows.
- ``ui``: helpers (:class:`LabUI`): ``ui.row(page, label)`` the GUI row whose label contains
  ``label`` (viser's inputs have no accessible names; then ``.get_by_role("textbox")``,
  ``"slider"`` or ``"combobox"``), ``ui.choose``, ``ui.type_into``, ``ui.open_tab``,
  ``ui.numbers(page, testid)`` (numbers of a ``web.display`` block), ``ui.wait_until``,
  ``ui.rendered_canvas`` / ``ui.png_std`` (is the 3D canvas blank?).

Every test here is marked ``ui``: ``pytest -m "not ui"`` skips them.
"""
from __future__ import annotations

import io
import os
import socket
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np
import pytest
import viser

CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")  # scripts/test exports the one it found
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--use-gl=swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
CONNECT_TIMEOUT_S = 30.0


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Mark every test of this directory ``ui``."""
    for item in items:
        if "tests/ui/" in str(item.fspath).replace("\\", "/"):
            item.add_marker(pytest.mark.ui)


@pytest.fixture(scope="session")
def browser_type_launch_args(browser_type_launch_args: dict) -> dict:
    """The system Chromium with WebGL through SwiftShader (Playwright's download is unavailable)."""
    return {**browser_type_launch_args, "executable_path": CHROMIUM, "args": CHROMIUM_ARGS}


@pytest.fixture(scope="session")
def browser_context_args(browser_context_args: dict) -> dict:
    return {**browser_context_args, "viewport": {"width": 1200, "height": 800}}


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@dataclass
class Lab:
    server: object  # viser.ViserServer
    url: str
    presenter_key: str | None = None  # the instructor's key the lab was started with

    def sessions(self) -> dict:
        from web.app import sessions

        return sessions(self.server)


def _start_lab(presenter_key: str | None = None) -> Lab:
    from web.app import create_lab

    server = create_lab(host="127.0.0.1", port=_free_port(), presenter_key=presenter_key)
    server.scene.configure_environment_map(hdri=None)  # no 4-5 s stall in software rendering
    server.scene.configure_default_lights(cast_shadow=False)  # shadows cost most in SwiftShader
    # viser moves on if the port was taken
    return Lab(server=server, url=f"http://127.0.0.1:{server.get_port()}/", presenter_key=presenter_key)


@pytest.fixture(scope="session")
def lab() -> Lab:
    started = _start_lab()
    yield started
    started.server.stop()


@pytest.fixture(scope="module")
def keyed_lab() -> Lab:
    """A second lab server, started with an instructor's key (``create_lab(presenter_key=…)``, in
    ``keyed_lab.presenter_key``); its tabs: ``keyed_lab_pages``."""
    started = _start_lab("prof-1234")
    yield started
    started.server.stop()


def _wait_for(predicate: Callable[[], object], timeout: float, what: str) -> object:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.05)
    raise TimeoutError(f"timed out waiting for {what}")


@pytest.fixture(scope="session")
def lab_context(browser, browser_context_args: dict):
    """One browser context for all UI tests: pages share the HTTP cache (the viser client loads once)."""
    context = browser.new_context(**browser_context_args)
    context.set_default_timeout(CONNECT_TIMEOUT_S * 1000)
    yield context
    context.close()


def open_lab_page(lab: Lab, context):
    """A new browser tab on the lab, returned once its GUI is shown, with ``.session`` its LabSession."""
    page = context.new_page()
    before = set(lab.sessions())
    page.goto(lab.url)
    new_ids = _wait_for(lambda: set(lab.sessions()) - before, CONNECT_TIMEOUT_S, "the lab session")
    page.session = lab.sessions()[max(new_ids)]
    page.locator("canvas").first.wait_for(state="visible")
    page.get_by_role("tab").first.wait_for(state="visible")
    return page


@pytest.fixture
def lab_page(lab: Lab, lab_context):
    """A new browser tab on the lab, with its GUI shown; ``lab_page.session`` is its own LabSession."""
    page = open_lab_page(lab, lab_context)
    yield page
    page.close()


@pytest.fixture
def second_lab_page(lab: Lab, lab_context, lab_page):
    """A second tab on the same lab (opened after ``lab_page``), e.g. a student following the presenter."""
    page = open_lab_page(lab, lab_context)
    yield page
    page.close()


@pytest.fixture
def keyed_lab_pages(keyed_lab: Lab, lab_context):
    """Two tabs on the ``keyed_lab`` (the instructor's and a student's), each with ``.session``."""
    pages = [open_lab_page(keyed_lab, lab_context) for _ in range(2)]
    yield pages
    for page in pages:
        page.close()


class LabUI:
    """Helpers for driving the lab's page (shared by every UI test through the ``ui`` fixture)."""

    timeout_s = CONNECT_TIMEOUT_S

    @staticmethod
    def row(page, label: str):
        """The GUI row (label + input) whose label contains ``label``."""
        return page.locator("div.mantine-Flex-root").filter(has=page.locator("label", has_text=label)).first

    @classmethod
    def wait_until(cls, predicate: Callable[[], object], what: str = "a condition", timeout: float | None = None):
        """Poll ``predicate`` until it returns a truthy value, and return it (the GUI updates asynchronously)."""
        return _wait_for(predicate, cls.timeout_s if timeout is None else timeout, what)

    @staticmethod
    def numbers(page, testid: str) -> np.ndarray:
        """The numbers in the cells of the block ``data-testid=testid`` (see ``web.display``), row-major."""
        block = page.locator(f"[data-testid='{testid}']").first
        block.wait_for(state="attached", timeout=CONNECT_TIMEOUT_S * 1000)
        return np.array([float(text.replace(",", ".")) for text in block.locator("td").all_text_contents()])

    @staticmethod
    def canvas_png(page) -> bytes:
        """Screenshot of the 3D canvas only."""
        return page.locator("canvas").first.screenshot()

    @staticmethod
    def png_std(png: bytes) -> float:
        """Standard deviation of the pixel values of a PNG (0 for a blank image)."""
        from PIL import Image

        return float(np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float).std())

    @staticmethod
    def png_difference(a: bytes, b: bytes) -> float:
        """Mean absolute difference of two same-size PNGs, per channel (0 to 255)."""
        from PIL import Image

        pixels = [np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float) for png in (a, b)]
        return float(np.abs(pixels[0] - pixels[1]).mean()) if pixels[0].shape == pixels[1].shape else 255.0

    @classmethod
    def rendered_canvas(cls, page, minimum_std: float = 8.0) -> bytes:
        """A canvas screenshot, once the canvas shows something (pixel spread above a blank page's)."""
        def shot() -> bytes | None:
            png = cls.canvas_png(page)
            return png if cls.png_std(png) > minimum_std else None

        return cls.wait_until(shot, "the 3D canvas to render")

    @staticmethod
    def open_tab(page, name: str) -> None:
        """Click the lab's tab ``name`` (e.g. "Robot", "Geometric")."""
        page.get_by_role("tab", name=name).click()

    @staticmethod
    def visible_labels(page, pattern: str) -> list[str]:
        """The texts of the shown GUI labels (of the open tab and the top controls) that match the regex."""
        import re

        return [text for text in page.locator("label:visible").all_text_contents() if re.fullmatch(pattern, text)]

    @classmethod
    def choose(cls, page, label: str, option: str) -> None:
        """Pick ``option`` in the dropdown whose label contains ``label``."""
        cls.row(page, label).get_by_role("combobox").click()
        page.get_by_role("option", name=option).click()

    @classmethod
    def type_into(cls, page, label: str, value: str) -> None:
        """Type ``value`` into the number/text input of row ``label``, press Enter, and return once the server has
        it. Viser's client sends the whole panel's inputs and clicks through one 50 ms throttle that keeps only the
        latest message, so a next entry or click sooner than that would drop this one."""
        row = cls.row(page, label)
        typed = time.time()
        box = row.get_by_role("textbox")
        box.fill(value)
        box.press("Enter")
        # the handle of the input typed into (viser labels it by the handle's uuid; viser has no public lookup),
        # read after typing: a panel rebuilt meanwhile has new handles
        uuid = row.locator("label").first.get_attribute("for")
        handle = page.session.client.gui._gui_input_handle_from_uuid.get(uuid)
        if handle is not None and _sends(handle, value):
            _wait_for(lambda: handle.update_timestamp >= typed, cls.timeout_s, f"{label!r} received by the server")


def _sends(handle, value: str) -> bool:
    """Whether typing ``value`` into ``handle``'s input sends the server an update it has not yet received: a text
    that differs from the one it holds, or such a number (viser's number inputs send nothing for a text that is no
    number)."""
    if isinstance(handle, viser.GuiTextHandle):
        return handle.value != value
    try:
        return handle.value != float(value.replace(",", "."))
    except ValueError:
        return False


@pytest.fixture
def ui() -> type[LabUI]:
    return LabUI
