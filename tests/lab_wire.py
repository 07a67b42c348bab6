"""A websocket client of the lab that speaks viser's protocol without a browser, and records what the server sends
(issue 15, "the lab's wire"): used by tests/test_lab_wire.py and bench/bench_lab_wire.py."""
from __future__ import annotations

import socket
import threading
import time
from typing import Callable

#: The wire is quiet once no frame came for this long (s) after an event.
QUIET_S = 0.25


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


class WireClient:
    """A websocket client of the lab that records the size and arrival time of every frame the server sends."""

    def __init__(self, port: int) -> None:
        import viser
        from websockets.sync.client import connect

        self.socket = connect(f"ws://127.0.0.1:{port}", subprotocols=[f"viser-v{viser.__version__}"],  # type: ignore[list-item]
                              max_size=None)
        self.frames: list[tuple[float, int]] = []
        self.lock = threading.Lock()
        threading.Thread(target=self._read, daemon=True).start()
        self._send({"type": "ViewerCameraMessage", "wxyz": [1.0, 0.0, 0.0, 0.0], "position": [2.0, 2.0, 1.5],
                    "fov": 1.0, "near": 0.01, "far": 100.0, "image_height": 800, "image_width": 900,
                    "look_at": [0.0, 0.0, 0.5], "up_direction": [0.0, 0.0, 1.0]})  # viser's client is "connected"
        # once it has reported its camera

    def _send(self, message: dict) -> None:
        import msgspec

        self.socket.send(msgspec.msgpack.encode(message))

    def _read(self) -> None:
        try:
            for frame in self.socket:
                with self.lock:
                    self.frames.append((time.perf_counter(), len(frame)))
        except Exception:  # noqa: BLE001 - the socket closes at the end of the run
            return

    def bytes_since(self, start: float) -> int:
        with self.lock:
            return sum(size for at, size in self.frames if at >= start)

    def wait_quiet(self, since: float, quiet_s: float = QUIET_S, timeout_s: float = 30.0) -> None:
        """Return once a frame has come after ``since`` and none since for ``quiet_s`` (or after 2 s without any)."""
        deadline = time.perf_counter() + timeout_s
        while time.perf_counter() < deadline:
            with self.lock:
                last = self.frames[-1][0] if self.frames else 0.0
            now = time.perf_counter()
            if (0.0 < last and last >= since and now - last >= quiet_s) or (last < since and now - since >= 2.0):
                return
            time.sleep(0.02)

    def send_value(self, uuid: str, value: float | str) -> None:
        """The message the browser sends when the user moves a slider or types (viser's GuiUpdateMessage)."""
        self._send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": value}})

    def close(self) -> None:
        self.socket.close()


def record_widgets() -> tuple[dict[str, list[object]], Callable[[], None]]:
    """Every slider and text widget the lab adds from now on, by label (the first slider of a label is the
    Geometric tab's; the open-tab widget of ``web.page`` has a label "robolab-open-tab-…"), and the function that
    stops recording. (A look inside the lab from outside: it wraps viser's ``GuiApi.add_slider`` and ``add_text``.)"""
    import viser

    added: dict[str, list[object]] = {}
    originals = {name: getattr(viser.GuiApi, name) for name in ("add_slider", "add_text")}

    def recording(name: str) -> None:
        add = originals[name]

        def recorded(self: viser.GuiApi, label: str, *args: object, **kwargs: object) -> object:
            handle = add(self, label, *args, **kwargs)
            added.setdefault(label, []).append(handle)
            return handle

        setattr(viser.GuiApi, name, recorded)

    for name in originals:
        recording(name)

    def stop() -> None:
        for name, add in originals.items():
            setattr(viser.GuiApi, name, add)

    return added, stop


class Derivations:
    """Counts the Derivation panel's symbolic derivations as they finish (it derives once a page is built, on
    threads, and its answer crosses the wire seconds later: a measure of slider moves waits for it first)."""

    def __init__(self) -> None:
        import web.panels.derivation.panel as panel

        self._panel, self._derive = panel, panel.derive
        self.started = self.finished = 0
        self._lock = threading.Lock()

        def counted(*args: object, **kwargs: object) -> object:
            with self._lock:
                self.started += 1
            try:
                return self._derive(*args, **kwargs)  # type: ignore[call-overload]
            finally:
                with self._lock:
                    self.finished += 1

        panel.derive = counted  # type: ignore[assignment]

    def wait(self, timeout_s: float = 120.0) -> None:
        """Return once a derivation has started and every one started has finished."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with self._lock:
                if self.started and self.finished == self.started:
                    return
            time.sleep(0.05)

    def stop(self) -> None:
        self._panel.derive = self._derive
