"""The lab's wire (issue 15, item 5): server time and bytes sent per slider event, before and after "send only what
changed", measured in the same run. Run by hand from the project root:

    .venv/bin/python bench/bench_lab_wire.py [--baseline <git revision>] [--events 60]

Each side runs in its own process: a lab (``web.app.create_lab``) on a free port, one websocket client speaking
viser's protocol (no browser: the bytes are those the server writes to the socket), and ``--events`` moves of the
Geometric tab's q1 slider, sent as the browser sends them (a GUI update message of the slider's value). Per event:
the server's time in the slider's callbacks (``session.set_q`` and everything it fires: models, drawing, every
tab's numbers) and the bytes of the websocket frames it sends until the wire is quiet. The "before" side runs the
``web`` package of ``--baseline`` (extracted with ``git archive`` into a temporary folder, the rest of the tree as
it is); "after" the working tree. The figures go to the ``lab_wire`` section of bench/RESULTS.md.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))

#: The "before" side: the last commit before the lab sends only what changed (none has landed yet: until one does,
#: both sides run the same lab and the table is the measurement of today's wire).
BASELINE = "HEAD"
EVENTS = 60
#: The wire is quiet once no frame came for this long (s) after an event.
QUIET_S = 0.25
SLIDER_LABEL = "q1 (°)"


def _free_port() -> int:
    import socket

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

    def send_slider(self, uuid: str, value: float) -> None:
        """The message the browser sends when the user moves a slider (viser's GuiUpdateMessage)."""
        self._send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": value}})


def _record_sliders() -> dict[str, list[object]]:
    """Every slider the lab adds from now on, by label (the first one of a label is the Geometric tab's)."""
    import viser

    added: dict[str, list[object]] = {}
    add_slider = viser.GuiApi.add_slider

    def recorded(self: viser.GuiApi, label: str, *args: object, **kwargs: object) -> object:
        handle = add_slider(self, label, *args, **kwargs)  # type: ignore[arg-type,type-var]
        added.setdefault(label, []).append(handle)
        return handle

    viser.GuiApi.add_slider = recorded  # type: ignore[assignment,method-assign]
    return added


def _kind(message: object) -> str:
    """What a queued message carries, in the lab's words."""
    name, updates = type(message).__name__, getattr(message, "updates", None)
    if name in ("SetPositionMessage", "SetOrientationMessage"):
        return "scene poses (frames, glyphs)"
    if name == "SceneNodeUpdateMessage":
        return "scene nodes' other props (ellipsoid, segments)"
    if name == "GuiUpdateMessage" and isinstance(updates, dict):
        return {"content": "HTML blocks (the tabs' numbers)", "data": "chart data",
                "value": "widget values"}.get(next(iter(updates), ""), "other GUI props")
    return name


def _record_kinds() -> dict[str, list[int]]:
    """Count and msgpack bytes (before zstd) of every message queued for a client, by kind (a bench's look inside
    viser's wire: the lab never does this)."""
    import msgspec
    from viser import infra

    tally: dict[str, list[int]] = {}
    queue = infra.WebsockClientConnection.queue_message

    def recorded(self: object, message: object) -> None:
        buffers: list[memoryview] = []
        body = msgspec.msgpack.encode(message.as_serializable_dict(buffers))  # type: ignore[attr-defined]
        entry = tally.setdefault(_kind(message), [0, 0])
        entry[0] += 1
        entry[1] += len(body) + sum(b.nbytes for b in buffers)
        queue(self, message)  # type: ignore[arg-type]

    infra.WebsockClientConnection.queue_message = recorded  # type: ignore[method-assign]
    return tally


def measure(events: int) -> dict[str, object]:
    """One side of the comparison, in this process: median server ms and bytes per slider event."""
    import numpy as np

    from web.app import create_lab, sessions
    from web.session import LabSession

    sliders = _record_sliders()
    server = create_lab(host="127.0.0.1", port=_free_port())
    server.scene.configure_environment_map(hdri=None)
    client = WireClient(server.get_port())
    deadline = time.monotonic() + 120
    while not sessions(server) and time.monotonic() < deadline:
        time.sleep(0.05)
    session = next(iter(sessions(server).values()))
    client.wait_quiet(0.0, quiet_s=2.0)                         # the first page is built and sent
    slider = sliders[SLIDER_LABEL][0]
    seconds: list[float] = []
    original = LabSession.set_q

    def timed_set_q(self: LabSession, q: np.ndarray) -> None:
        start = time.perf_counter()
        original(self, q)
        seconds.append(time.perf_counter() - start)

    LabSession.set_q = timed_set_q  # type: ignore[method-assign]
    kinds = _record_kinds()
    sizes: list[int] = []
    for k in range(events):
        value = round(float(20.0 * np.sin(0.37 * (k + 1))), 1)   # degrees, as the slider sends them
        start = time.perf_counter()
        client.send_slider(slider._impl.uuid, value)  # type: ignore[attr-defined]
        client.wait_quiet(start)
        sizes.append(client.bytes_since(start))
    LabSession.set_q = original  # type: ignore[method-assign]
    server.stop()
    return {"events": events, "timed": len(seconds), "ms": [1000.0 * s for s in seconds], "bytes": sizes,
            "dof": session.robot.dof, "robot": session.robot.name,
            "kinds": {k: [n / events, b / events] for k, (n, b) in kinds.items()}}


def _baseline_tree(revision: str, into: Path) -> None:
    """The ``web`` package of ``revision`` under ``into``."""
    archive = subprocess.run(["git", "archive", revision, "web"], cwd=ROOT, check=True, capture_output=True).stdout
    with tarfile.open(fileobj=__import__("io").BytesIO(archive)) as tar:
        tar.extractall(into, filter="data")


def _side(events: int, web_root: Path | None) -> dict[str, object]:
    """Run :func:`measure` in a child process whose ``web`` package is ``web_root``'s (None: the tree's)."""
    env = dict(os.environ, ROBOLAB_SKIP_WARMUP="1")
    env["PYTHONPATH"] = os.pathsep.join(([str(web_root)] if web_root else []) + [str(ROOT)])
    out = subprocess.run([sys.executable, __file__, "--child", str(events)], cwd=web_root or ROOT, env=env,
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def _row(name: str, before: list[float], after: list[float], unit: str, digits: int) -> str:
    b, a = statistics.median(before), statistics.median(after)
    return f"| {name} | {b:.{digits}f} {unit} | {a:.{digits}f} {unit} | {a / b:.2f}× |"


def _kind_rows(kinds: dict[str, list[float]]) -> list[str]:
    rows = sorted(kinds.items(), key=lambda item: -item[1][1])
    total = sum(b for _, (_, b) in rows) or 1.0
    return [f"| {kind} | {n:.0f} | {b:.0f} B ({100 * b / total:.0f} %) |" for kind, (n, b) in rows]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default=BASELINE)
    parser.add_argument("--events", type=int, default=EVENTS)
    parser.add_argument("--child", type=int)
    args = parser.parse_args()
    if args.child is not None:
        print(json.dumps(measure(args.child)))
        return
    from common import load_average, write_section

    with tempfile.TemporaryDirectory() as folder:
        _baseline_tree(args.baseline, Path(folder))
        before = _side(args.events, Path(folder))
    after = _side(args.events, None)
    body = "\n".join([
        "## The lab's wire: one slider move (issue 15, item 5)",
        f"Run: `.venv/bin/python bench/bench_lab_wire.py`, {time.strftime('%Y-%m-%d %H:%M')}, "
        f"{os.cpu_count()}-core machine (load average {load_average():.1f}), {after['robot']} (default robot), "
        f"{args.events} moves of the Geometric tab's q1 slider sent as the browser sends them, medians. "
        f"Before: the `web` package of {args.baseline}; after: the working tree; both in this run.",
        "",
        "| per slider event | before | after | after / before |",
        "|---|---|---|---|",
        _row("server time in the callbacks", before["ms"], after["ms"], "ms", 1),  # type: ignore[arg-type]
        _row("bytes sent on the websocket", before["bytes"], after["bytes"], "B", 0),  # type: ignore[arg-type]
        "",
        "Server time: `LabSession.set_q` and every callback it fires (models, the robot's drawing, the numbers of "
        "the tabs). Bytes: the websocket frames the server sends until the wire is quiet for "
        f"{int(QUIET_S * 1000)} ms (no browser: nothing else is on the socket).",
        "",
        "What one event queues (after), by kind: messages and msgpack bytes before viser's zstd compression.",
        "",
        "| kind | messages | bytes before compression |",
        "|---|---|---|",
        *_kind_rows(after["kinds"]),  # type: ignore[arg-type]
    ])
    write_section("lab_wire", body)
    print(body)


if __name__ == "__main__":
    main()
