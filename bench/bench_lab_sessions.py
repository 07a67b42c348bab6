"""What one lab process holds (issue 12, item 4): the lab (viser, ``web.app.create_lab``) runs in its own process on
its own port; real browser tabs (Playwright, the system Chromium in software rendering) are opened on it, N at a
time, each waited for until its session is built (its GUI shown, the lab counting it); the lab process's resident
memory is read from /proc at each N; then every tab is closed, and the lab must come back to no session and no
LabSession object alive. The cycle runs several times: figures are medians over cycles, and a leak would show as a
climb from one cycle to the next. Writes its section of bench/RESULTS.md.

Run by hand: .venv/bin/python bench/bench_lab_sessions.py [--levels 1,5,10,20] [--cycles 3]"""
from __future__ import annotations

import argparse
import json
import os
import platform
import socket
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from common import load_average, write_section  # noqa: E402

CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--use-gl=swiftshader", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]
#: The last tab of the lab's GUI (web.panels.PANELS, English): once it shows, the session's GUI is built.
LAST_TAB = "Exercise"
BUILD_TIMEOUT_S = 120.0
#: Memory is read once it has not moved by more than this for SETTLE_S (a tab's derivation, a mesh send…).
SETTLE_MB, SETTLE_S, SETTLE_TIMEOUT_S = 1.0, 3.0, 60.0
#: A small window, and the 3D view hidden once built: SwiftShader draws every open tab on the CPU (page script).
VIEWPORT = {"width": 480, "height": 360}
HIDE_CANVAS = "document.querySelectorAll('canvas').forEach(c => { c.style.display = 'none'; })"
#: Seconds the lab's CPU is read with the tabs open and nobody acting.
IDLE_S = 5.0


# --- the lab process ---------------------------------------------------------------------------------------------

def serve(port: int) -> None:
    """The lab process: the lab as ``robolab serve`` starts it, and a line protocol on stdin/stdout for the bench
    ("count" → its live sessions, and the LabSession objects still alive after a garbage collection)."""
    import gc

    from web.app import create_lab, sessions
    from web.session import LabSession

    server = create_lab(host="127.0.0.1", port=port)
    # as the UI tests do: in software rendering the environment map stalls every tab 4–5 s (browser side only)
    server.scene.configure_environment_map(hdri=None)
    _answer({"port": server.get_port()})
    for line in sys.stdin:
        if line.strip() == "count":
            gc.collect()
            alive = sum(isinstance(o, LabSession) for o in gc.get_objects())
            _answer({"sessions": len(sessions(server)), "alive": alive})
    server.stop()


#: What starts the lab process's answers on its stdout (the lab, viser, may print there too).
_ANSWER = "bench-lab: "


def _answer(value: dict) -> None:
    print(_ANSWER + json.dumps(value), flush=True)


class LabProcess:
    """The lab in a child process; its memory from /proc, its sessions through its stdin."""

    def __init__(self) -> None:
        env = {**os.environ, "PYTHONUNBUFFERED": "1"}
        self.proc = subprocess.Popen([sys.executable, __file__, "--serve", str(_free_port())], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, text=True, env=env, cwd=Path(__file__).parents[1])
        assert self.proc.stdout is not None
        self.port = self._read()["port"]
        self.url = f"http://127.0.0.1:{self.port}/"

    def count(self) -> dict[str, int]:
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.proc.stdin.write("count\n")
        self.proc.stdin.flush()
        return self._read()

    def _read(self) -> dict:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            if line.startswith(_ANSWER):
                return json.loads(line[len(_ANSWER):])
        raise RuntimeError(f"the lab process ended (exit {self.proc.wait()})")

    def rss_mb(self) -> float:
        return _status_mb(self.proc.pid, "VmRSS")

    def workers_rss_mb(self) -> float:
        """The symbolic workers' memory (the lab's child processes: at most MAX_SYMBOLIC_WORKERS, whatever N)."""
        return sum(_status_mb(pid, "VmRSS") for pid in _children(self.proc.pid))

    def cpu_s(self) -> float:
        """CPU seconds (user + system) the lab process has used so far."""
        fields = Path(f"/proc/{self.proc.pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

    def peak_mb(self) -> float:
        return _status_mb(self.proc.pid, "VmHWM")

    def stop(self) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.close()
        try:
            self.proc.wait(20)
        except subprocess.TimeoutExpired:
            self.proc.terminate()
            self.proc.wait(20)


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _status_mb(pid: int, key: str) -> float:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith(key + ":"):
                return int(line.split()[1]) / 1024
    except FileNotFoundError:
        pass
    return 0.0


def _children(pid: int) -> list[int]:
    found: list[int] = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        try:
            found += [int(c) for c in (task / "children").read_text().split()]
        except FileNotFoundError:
            continue
    return found


def _settled_rss(lab: LabProcess) -> float:
    """The lab's RSS once it has stopped moving (within SETTLE_MB for SETTLE_S), or after SETTLE_TIMEOUT_S."""
    deadline = time.monotonic() + SETTLE_TIMEOUT_S
    window: list[tuple[float, float]] = []
    while time.monotonic() < deadline:
        now, rss = time.monotonic(), lab.rss_mb()
        window = [(t, r) for t, r in window if now - t <= SETTLE_S] + [(now, rss)]
        if now - window[0][0] >= SETTLE_S * 0.9 and max(r for _, r in window) - min(r for _, r in window) <= SETTLE_MB:
            return rss
        time.sleep(0.25)
    return lab.rss_mb()


# --- the browser -------------------------------------------------------------------------------------------------

@dataclass
class Cycle:
    rss_mb: dict[int, float] = field(default_factory=dict)       # N tabs → the lab's RSS
    workers_mb: dict[int, float] = field(default_factory=dict)   # N tabs → the symbolic workers' RSS
    open_s: dict[int, float] = field(default_factory=dict)       # N tabs → seconds to open the step's new tabs
    build_cpu_s: dict[int, float] = field(default_factory=dict)  # N tabs → the lab's CPU s per tab opened at the step
    idle_cpu: dict[int, float] = field(default_factory=dict)     # N tabs → the lab's CPU share with them open, idle
    closed_rss_mb: float = 0.0
    closed: dict[str, int] = field(default_factory=dict)         # sessions and LabSession objects after closing
    before: dict[str, int] = field(default_factory=dict)


def _wait(predicate, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.2)
    raise TimeoutError(f"timed out waiting for {what}")


def run_cycle(lab: LabProcess, context, levels: list[int]) -> Cycle:
    cycle = Cycle(before=lab.count())
    pages = []
    for n in levels:
        start, cpu, opened = time.monotonic(), lab.cpu_s(), n - len(pages)
        while len(pages) < n:
            page = context.new_page()
            page.goto(lab.url)
            pages.append(page)
        for page in pages[len(pages) - opened:]:
            page.get_by_role("tab", name=LAST_TAB).wait_for(state="attached", timeout=BUILD_TIMEOUT_S * 1000)
            page.locator("canvas").first.wait_for(state="visible", timeout=BUILD_TIMEOUT_S * 1000)
            # built: its canvas hidden from now on (as a student's tab in the background), or the software rendering
            # of every open tab takes the cores from the next ones (the lab still sends it the whole scene)
            page.evaluate(HIDE_CANVAS)
        _wait(lambda: lab.count()["sessions"] == n, BUILD_TIMEOUT_S, f"{n} lab sessions")
        cycle.open_s[n] = time.monotonic() - start
        cycle.rss_mb[n] = _settled_rss(lab)
        cycle.build_cpu_s[n] = (lab.cpu_s() - cpu) / opened
        cycle.workers_mb[n] = lab.workers_rss_mb()
        cpu, wall = lab.cpu_s(), time.monotonic()
        time.sleep(IDLE_S)
        cycle.idle_cpu[n] = (lab.cpu_s() - cpu) / (time.monotonic() - wall)
        print(f"  {n:3d} tabs: lab {cycle.rss_mb[n]:.0f} MB, symbolic workers {cycle.workers_mb[n]:.0f} MB, "
              f"{cycle.open_s[n]:.1f} s to open, {cycle.build_cpu_s[n]:.2f} CPU s per tab opened, "
              f"{100 * cycle.idle_cpu[n]:.1f} % CPU idle", flush=True)
    for page in pages:
        page.close()
    _wait(lambda: lab.count()["sessions"] == 0, 60.0, "every session to be closed")
    _wait(lambda: lab.count()["alive"] == 0, 60.0, "every LabSession to be freed")
    cycle.closed = lab.count()
    cycle.closed_rss_mb = _settled_rss(lab)
    print(f"  closed: {cycle.closed}, lab {cycle.closed_rss_mb:.0f} MB", flush=True)
    return cycle


def _slope(points: dict[int, float]) -> float:
    """Least-squares MB per tab over the (N, RSS) points."""
    xs, ys = list(points), list(points.values())
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)


def report(idle_mb: float, cycles: list[Cycle], levels: list[int], peak_mb: float, loads: list[float]) -> str:
    def med(values) -> float:
        return statistics.median(list(values))

    top = levels[-1]
    # the first cycle takes new memory for its tabs; the later ones reuse what the closed tabs freed
    fresh = _slope(cycles[0].rss_mb)
    reused = med(_slope(c.rss_mb) for c in cycles[1:]) if len(cycles) > 1 else float("nan")
    base = cycles[0].rss_mb[levels[0]] - fresh * levels[0]
    climb = cycles[-1].rss_mb[top] - cycles[0].rss_mb[top]
    freed = all(c.closed == {"sessions": 0, "alive": 0} for c in cycles)
    rows = [f"| {n} | {' / '.join(f'{c.rss_mb[n]:.0f}' for c in cycles)} MB | {cycles[0].rss_mb[n] - idle_mb:+.0f} MB | "
            f"{med(c.workers_mb[n] for c in cycles):.0f} MB | "
            f"{med(c.open_s[n] for c in cycles):.1f} s | {med(c.build_cpu_s[n] for c in cycles):.2f} s | "
            f"{100 * med(c.idle_cpu[n] for c in cycles):.1f} % |" for n in levels]
    gigabyte = {target: int((target - base) // fresh) if fresh > 0 else 0 for target in (1024, 2048)}
    lines = [
        "## Tabs per lab process (`bench/bench_lab_sessions.py`)",
        "",
        "The lab alone in its own process (`web.app.create_lab`; its environment map off, as in the UI tests: it "
        "stalls only the browser), real tabs of one headless Chromium (`/usr/bin/chromium`, SwiftShader; "
        f"{VIEWPORT['width']}×{VIEWPORT['height']}, each tab's 3D view hidden once built, or the software rendering "
        "of the open tabs starves the next ones of CPU), each waited for until its GUI is built (its last tab and "
        "its canvas shown) and the lab counts its session. The lab's RSS "
        f"(/proc VmRSS) is read once steady (within {SETTLE_MB:g} MB for {SETTLE_S:g} s); its CPU from /proc. "
        f"{len(cycles)} cycles of {', '.join(map(str, levels))} tabs opened, then all closed; medians over the "
        f"cycles but for the RSS, shown per cycle. {os.cpu_count()} cores shared with the browser and other work (load average "
        f"{med(loads):.1f}, median over the cycles), {platform.machine()}, Python {platform.python_version()}, "
        "viser 1.1.1. Each tab shows the default robot (Puma 560, with its meshes) and starts a symbolic derivation "
        "of its MGD, run by the symbolic workers (other processes, two at most whatever the tabs).",
        "",
        f"| tabs open | lab RSS, cycle {' / '.join(str(k + 1) for k in range(len(cycles)))} | cycle 1 over the idle "
        f"lab ({idle_mb:.0f} MB) | symbolic workers' RSS | time to open the "
        "step's new tabs | lab CPU per tab opened | lab CPU, tabs open, idle |",
        "|---|---|---|---|---|---|---|",
        *rows,
        "",
        f"- Memory per tab (least squares over N): **{fresh:.1f} MB per tab** the first time {top} tabs open "
        f"({cycles[0].rss_mb[levels[0]]:.0f} → {cycles[0].rss_mb[top]:.0f} MB), over {base:.0f} MB for the lab "
        f"and its first tab's one-off costs; {reused:.1f} MB per tab in the later cycles, which reuse the memory the "
        "closed tabs freed.",
        f"- Closing every tab: {'0 sessions and 0 LabSession objects alive after every cycle' if freed else 'NOT freed: ' + str([c.closed for c in cycles])}; "
        f"the lab's RSS then {', '.join(f'{c.closed_rss_mb:.0f}' for c in cycles)} MB (Python keeps freed memory "
        f"for reuse rather than returning it), and the {top}-tab figure {climb:+.0f} MB from the first cycle to the "
        f"last (against {cycles[0].rss_mb[top] - cycles[0].rss_mb[levels[0]]:+.0f} MB for the first {top} tabs): "
        f"closed sessions are freed, not leaked. Peak (VmHWM) {peak_mb:.0f} MB.",
        f"- The time to open is the browser's: its tabs rendered in software on the {os.cpu_count()} cores it "
        "shares with the lab and other work; the lab itself spent the CPU per tab above, and none while the tabs "
        "stayed open.",
        f"- Extrapolation, linear at the first-time rate, not measured beyond {top} tabs: a class of 30 tabs ≈ "
        f"{base + 30 * fresh:.0f} MB, 60 ≈ {base + 60 * fresh:.0f} MB, 100 ≈ {base + 100 * fresh:.0f} MB; by memory "
        f"alone 1 GB would hold ≈ {gigabyte[1024]} tabs. Memory is not what bounds a lab process first: every tab's "
        "GUI is built by this one Python process (the CPU per tab above, under the GIL), and each of its actions "
        "(a slider, an IK drag) is computed there too, so a class acting at once shares one core's worth.",
    ]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--serve", type=int, help=argparse.SUPPRESS)
    parser.add_argument("--levels", default="1,5,10,20", help="tabs open at each step (increasing)")
    parser.add_argument("--cycles", type=int, default=3)
    parser.add_argument("--no-write", action="store_true", help="print only, leave bench/RESULTS.md")
    args = parser.parse_args()
    if args.serve is not None:
        serve(args.serve)
        return
    from playwright.sync_api import sync_playwright

    levels = sorted({int(n) for n in args.levels.split(",")})
    lab = LabProcess()
    try:
        time.sleep(2.0)
        idle = _settled_rss(lab)
        print(f"idle lab: {idle:.0f} MB", flush=True)
        cycles, loads = [], []
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
            context = browser.new_context(viewport=VIEWPORT)
            for k in range(args.cycles):
                print(f"cycle {k + 1}/{args.cycles}", flush=True)
                cycles.append(run_cycle(lab, context, levels))
                loads.append(load_average())
            context.close()
            browser.close()
        peak = lab.peak_mb()
    finally:
        lab.stop()
    body = report(idle, cycles, levels, peak, loads)
    print(body)
    if not args.no_write:
        write_section("lab_sessions", body)


if __name__ == "__main__":
    main()
