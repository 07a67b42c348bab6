"""The lab's wire (issue 15, item 5): server time and bytes sent per slider event, before and after "send only what
changed", measured in the same run. Run by hand from the project root:

    .venv/bin/python bench/bench_lab_wire.py [--baseline <git revision>] [--events 60]

Each side runs in its own process: a lab (``web.app.create_lab``) on a free port, one websocket client speaking
viser's protocol (no browser: the bytes are those the server writes to the socket), and ``--events`` moves of the
Geometric tab's q1 slider, sent as the browser sends them (a GUI update message of the slider's value), after the
report the page's script sends when the Geometric tab is open (``web.page.add_tab_watch``; a lab that has no such
widget gets nothing). Per event:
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
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.append(str(ROOT))  # after PYTHONPATH: the "before" side finds its own web package first

from tests.lab_wire import QUIET_S, Derivations, WireClient, free_port, record_widgets  # noqa: E402

#: The "before" side: the last commit before the lab sent only the open tab's numbers.
BASELINE = "803ac93"
EVENTS = 60
SLIDER_LABEL = "q1 (°)"


def _report_open_tab(client: WireClient, widgets: dict[str, list[object]], title: str) -> None:
    """What the page's script sends when the tab ``title`` is open (nothing on a lab that does not ask)."""
    for label, handles in widgets.items():
        if label.startswith("robolab-open-tab-"):
            client.send_value(handles[-1]._impl.uuid, title)  # type: ignore[attr-defined]
            client.wait_quiet(time.perf_counter())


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

    widgets, _ = record_widgets()
    derivations = Derivations()
    server = create_lab(host="127.0.0.1", port=free_port())
    server.scene.configure_environment_map(hdri=None)
    client = WireClient(server.get_port())
    deadline = time.monotonic() + 120
    while not sessions(server) and time.monotonic() < deadline:
        time.sleep(0.05)
    session = next(iter(sessions(server).values()))
    derivations.wait()                                          # the Derivation tab's first answer is sent
    client.wait_quiet(0.0, quiet_s=2.0)                         # the first page is built and sent
    _report_open_tab(client, widgets, "Geometric")           # the slider moved is the open tab's
    slider = widgets[SLIDER_LABEL][0]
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
        client.send_value(slider._impl.uuid, value)  # type: ignore[attr-defined]
        client.wait_quiet(start)
        sizes.append(client.bytes_since(start))
    LabSession.set_q = original  # type: ignore[method-assign]
    server.stop()
    return {"events": events, "timed": len(seconds), "ms": [1000.0 * s for s in seconds], "bytes": sizes,
            "dof": session.robot.dof, "robot": session.robot.name, "web": str(Path(sys.modules["web"].__file__ or "")),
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
        assert str(before["web"]).startswith(folder), before["web"]   # the baseline's own web package ran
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
        f"{int(QUIET_S * 1000)} ms (no browser: nothing else is on the socket). The two sides run one after the "
        "other, each in its own process, after the page's first Derivation answer has gone (it is sent once, "
        "whatever the tab): the server times feel the machine's load of the moment, the bytes do not.",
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
