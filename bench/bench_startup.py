"""Start-up time (issue 15, item 4): cold and warm starts of ``robolab serve`` and of ``uvicorn server.api.app:app``
measured in the same run, and the time of each kernel group of ``compile_kernels``. Writes its section
(``startup``) of bench/RESULTS.md. Run by hand from the project root:

    .venv/bin/python bench/bench_startup.py [--repeat 3]

A cold start has an empty numba cache: ``NUMBA_CACHE_DIR`` is set to a fresh temporary directory (numba then
reads and writes its cache there only, never the tree's ``__pycache__``, which this bench leaves alone); the warm
start that follows uses the same directory. Each server runs on free ports of 127.0.0.1 with its own data
directory, and is stopped (SIGTERM) once measured.

- ``robolab serve``: from the command to its banner line ("Robot Modeling Lab", printed once the API answers
  /health), with the time of each "[k/18] …" progress line as it arrives (a group's time runs to the next line).
- ``uvicorn server.api.app:app``: from the command to the first 200 of /health (its lifespan has then loaded the
  kernels and started the batch and symbolic workers), today and, for comparison, with the start-up code of
  ``--baseline`` (before issue 15.4: kernels, batch workers and symbolic workers started all at once, no lock
  between processes): a copy of today's ``server`` package in a temporary folder, its ``server/api/app.py`` and
  ``server/models/warmup.py`` taken from the baseline, so that both sides compile the same kernels (and both compile
  the JSON batches' reader in the API process before the batch workers start: today's ``server/api/offload.py``).

Every cold run checks that its cache directory received every kernel the tree's ``__pycache__`` holds (by
module and function): a kernel loaded from elsewhere would make the cold figure too good.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import load_average, write_section  # noqa: E402

from tests.api.live_load import children, free_port  # noqa: E402

REPEAT = 3
#: The last commit before issue 15.4 changed the start-up (server/api/app.py's lifespan, server/models/warmup.py).
BASELINE = "bfea634"
#: The files the "before" side takes from the baseline.
START_UP_FILES = ("server/api/app.py", "server/models/warmup.py")
TIMEOUT_S = 900.0
BANNER = "Robot Modeling Lab"
PROGRESS = re.compile(r"^\s*\[(\d+)/(\d+)\] (.*), \d+ s so far$")
READY = re.compile(r"^\s*ready in ([\d.]+) s$")
#: A numba cache index file: <module>.<function>-<line>.py<version>.nbi
INDEX = re.compile(r"^(.+)-\d+\.py\d+\.nbi$")


def baseline_tree(revision: str) -> Path:
    """A temporary root holding today's ``server`` (no ``__pycache__``) with the baseline's start-up files, and
    ``robots/`` (a link): today's kernels, the start-up of before."""
    root = Path(tempfile.mkdtemp(prefix="robolab-before-"))
    shutil.copytree(ROOT / "server", root / "server", ignore=shutil.ignore_patterns("__pycache__"))
    (root / "robots").symlink_to(ROOT / "robots")
    for name in START_UP_FILES:
        text = subprocess.run(["git", "show", f"{revision}:{name}"], cwd=ROOT, check=True, capture_output=True,
                              text=True).stdout
        (root / name).write_text(text)
    return root


def _lock_of(cache: Path) -> Path:
    """The lock file compile_kernels takes for this cache (server.models.warmup.lock_path), to remove with it."""
    from server.models.warmup import lock_path

    saved = os.environ.get("NUMBA_CACHE_DIR")
    os.environ["NUMBA_CACHE_DIR"] = str(cache)
    try:
        return lock_path()
    finally:
        if saved is None:
            del os.environ["NUMBA_CACHE_DIR"]
        else:
            os.environ["NUMBA_CACHE_DIR"] = saved


def _env(cache: Path, root: Path = ROOT) -> dict[str, str]:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "ROBOLAB_DATA": tempfile.mkdtemp(prefix="robolab-start-"),
           "PYTHONUNBUFFERED": "1", "PYTHONPATH": os.pathsep.join([str(root), os.environ.get("PYTHONPATH", "")])}
    for name in ("ROBOLAB_SKIP_WARMUP", "ROBOLAB_DATABASE_URL"):
        env.pop(name, None)
    return env


def _stop(proc: subprocess.Popen) -> None:
    proc.send_signal(signal.SIGTERM)
    try:
        proc.wait(60)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(30)


def _healthy(port: int) -> bool:
    try:
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/health", timeout=2) as answer:
            return answer.status == 200
    except OSError:
        return False


def tree_cpu_seconds(pid: int) -> float:
    """CPU seconds (user + system) spent so far by pid and every process under it, alive or reaped (from /proc)."""
    total, todo = 0.0, [pid]
    while todo:
        current = todo.pop()
        try:
            fields = Path(f"/proc/{current}/stat").read_text().rsplit(")", 1)[1].split()
            total += sum(int(x) for x in fields[11:15]) / os.sysconf("SC_CLK_TCK")   # utime stime cutime cstime
            todo += children(current)
        except (OSError, ValueError):
            continue                                      # ended meanwhile
    return total


@dataclass
class Serve:
    seconds: float                                           # command → banner
    cpu_s: float                                             # CPU of the process tree by then
    compile_s: float                                         # compile_kernels, as "ready in" prints it
    groups: list[tuple[str, float]] = field(default_factory=list)   # (group, seconds)


def run_serve(cache: Path) -> Serve:
    """``robolab serve`` on free ports with ``NUMBA_CACHE_DIR=cache``, timed to its banner."""
    robolab = Path(sys.executable).with_name("robolab")
    command = [str(robolab)] if robolab.exists() else [sys.executable, "-m", "server.cli"]
    api_port, lab_port = free_port(), free_port()
    lines: list[tuple[float, str]] = []
    banner = threading.Event()
    start = time.monotonic()
    proc = subprocess.Popen([*command, "serve", "--api-port", str(api_port), "--lab-port", str(lab_port)],
                            cwd=ROOT, env=_env(cache), stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)

    def read() -> None:
        assert proc.stdout is not None
        for line in proc.stdout:
            lines.append((time.monotonic() - start, line.rstrip("\n")))
            if line.rstrip("\n") == BANNER:
                banner.set()

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    try:
        if not banner.wait(TIMEOUT_S):
            raise SystemExit(f"robolab serve printed no banner within {TIMEOUT_S:.0f} s: {lines[-5:]}")
        seconds = next(t for t, text in lines if text == BANNER)
        cpu = tree_cpu_seconds(proc.pid)
        if not _healthy(api_port):
            raise SystemExit("robolab serve printed its banner but /health does not answer")
    finally:
        _stop(proc)
        reader.join(10)
    marks = [(t, m.group(3)) for t, text in lines if (m := PROGRESS.match(text))]
    ready = [(t, float(m.group(1))) for t, text in lines if (m := READY.match(text))]
    if not marks or not ready:
        raise SystemExit(f"robolab serve printed no progress lines: {lines[:5]}")
    ends = [t for t, _ in marks[1:]] + [ready[0][0]]
    return Serve(seconds, cpu, ready[0][1], [(group, end - t) for (t, group), end in zip(marks, ends)])


def run_uvicorn(cache: Path, root: Path = ROOT) -> tuple[float, float]:
    """``uvicorn server.api.app:app`` of the tree at root with ``NUMBA_CACHE_DIR=cache``: seconds from the command
    to the first 200 of /health, and the CPU seconds its processes had spent by then."""
    port = free_port()
    start = time.monotonic()
    proc = subprocess.Popen([sys.executable, "-m", "uvicorn", "server.api.app:app", "--host", "127.0.0.1",
                             "--port", str(port), "--log-level", "warning"], cwd=root, env=_env(cache, root),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        while not _healthy(port):
            if proc.poll() is not None or time.monotonic() - start > TIMEOUT_S:
                raise SystemExit(f"uvicorn ({root}) did not answer /health")
            time.sleep(0.1)
        return time.monotonic() - start, tree_cpu_seconds(proc.pid)
    finally:
        _stop(proc)


def kernels_in(folder: Path) -> set[str]:
    """The compiled functions whose numba cache index is under folder ("module.function")."""
    return {m.group(1) for path in folder.rglob("*.nbi") if (m := INDEX.match(path.name))}


_CENSUS = """
import json, sys
from numba.core.dispatcher import Dispatcher
from server.models.warmup import compile_kernels
compile_kernels()
found = {}
for name, module in list(sys.modules.items()):
    if name.startswith(("server.", "web.")):
        for value in vars(module).values():
            if isinstance(value, Dispatcher):
                found[id(value)] = value
rows = [(d.py_func.__module__.rsplit(".", 1)[-1] + "." + d.py_func.__qualname__, len(d.signatures),
         sum(d.stats.cache_hits.values()), sum(d.stats.cache_misses.values())) for d in found.values()]
print(json.dumps(rows))
"""


@dataclass
class Census:
    """What a cold compile_kernels did, from its dispatchers' statistics (numba's own count of cache hits)."""
    reached: set[str]          # functions compiled for at least one signature
    uncalled: set[str]         # compiled functions that compile_kernels never calls (compiled at first use)
    signatures: int
    compiled: int              # cache misses: compiled here
    loaded: dict[str, int]     # cache hits, by function: each must be one this same run compiled and wrote


def census() -> Census:
    """Run compile_kernels in a fresh process with a fresh NUMBA_CACHE_DIR and count what it compiled and what it
    loaded. A function loaded must be one this run compiled too (through another dispatcher of the same Python
    function): then nothing came from the tree's ``__pycache__`` and the cold figures are cold."""
    cache = Path(tempfile.mkdtemp(prefix="robolab-numba-"))
    try:
        answer = subprocess.run([sys.executable, "-c", _CENSUS], cwd=ROOT, env=_env(cache), check=True,
                                capture_output=True, text=True)
    finally:
        shutil.rmtree(cache, ignore_errors=True)
    rows = json.loads(answer.stdout.strip().splitlines()[-1])
    reached = {name for name, signatures, _, _ in rows if signatures}
    compiled_here = {name for name, _, _, misses in rows if misses}
    loaded: dict[str, int] = {}
    for name, _, hits, _ in rows:
        if hits:
            loaded[name] = loaded.get(name, 0) + hits
    if set(loaded) - compiled_here:
        raise SystemExit(f"a cold compile_kernels loaded kernels it did not compile: {sorted(set(loaded) - compiled_here)}"
                         " (NUMBA_CACHE_DIR does not isolate the cache)")
    return Census(reached, {name for name, signatures, _, _ in rows if not signatures} - reached,
                  sum(r[1] for r in rows), sum(r[3] for r in rows), loaded)


def check_cold(cache: Path, expected: set[str], missing: set[str]) -> None:
    """Add to missing the kernels compile_kernels reaches that a cold run did not compile into its own cache."""
    lost = expected - kernels_in(cache)
    if lost - missing:
        print(f"  not compiled into the fresh cache: {sorted(lost - missing)}", flush=True)
    missing |= lost


def median(xs: list[float]) -> float:
    return statistics.median(xs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=REPEAT)
    parser.add_argument("--baseline", default=BASELINE, help="the revision whose start-up is 'before'")
    args = parser.parse_args()
    before = baseline_tree(args.baseline)
    assert before.joinpath("server/api/app.py").read_text() != ROOT.joinpath("server/api/app.py").read_text()
    found = census()
    expected = found.reached
    print(f"cold compile_kernels: {len(found.reached)} functions, {found.signatures} signatures, {found.compiled} "
          f"compiled, loaded {found.loaded} (compiled earlier in the same run); never called: "
          f"{sorted(found.uncalled)}", flush=True)
    serve_cold: list[Serve] = []
    serve_warm: list[Serve] = []
    uv_before: list[tuple[float, float]] = []          # (seconds, CPU seconds)
    uv_cold: list[tuple[float, float]] = []
    uv_warm: list[tuple[float, float]] = []
    uv_before_warm: list[tuple[float, float]] = []
    loads: list[float] = []
    caches: list[Path] = []
    missing: set[str] = set()
    try:
        for r in range(args.repeat):
            for kind in ("serve", "uvicorn before", "uvicorn"):
                cache = Path(tempfile.mkdtemp(prefix="robolab-numba-"))
                caches.append(cache)
                loads.append(load_average())
                if kind == "serve":
                    serve_cold.append(run_serve(cache))
                    check_cold(cache, expected, missing)
                    serve_warm.append(run_serve(cache))
                    print(f"[{r + 1}/{args.repeat}] robolab serve: cold {serve_cold[-1].seconds:.1f} s "
                          f"({serve_cold[-1].cpu_s:.0f} s CPU) "
                          f"(compile {serve_cold[-1].compile_s:.1f} s), warm {serve_warm[-1].seconds:.1f} s "
                          f"(compile {serve_warm[-1].compile_s:.1f} s), load {loads[-1]:.1f}", flush=True)
                elif kind == "uvicorn before":
                    uv_before.append(run_uvicorn(cache, before))
                    check_cold(cache, expected, missing)
                    uv_before_warm.append(run_uvicorn(cache, before))
                    print(f"[{r + 1}/{args.repeat}] uvicorn, start-up of {args.baseline}: cold {uv_before[-1][0]:.1f} s "
                          f"({uv_before[-1][1]:.0f} s CPU), warm {uv_before_warm[-1][0]:.1f} s, "
                          f"load {loads[-1]:.1f}", flush=True)
                else:
                    uv_cold.append(run_uvicorn(cache))
                    check_cold(cache, expected, missing)
                    uv_warm.append(run_uvicorn(cache))
                    print(f"[{r + 1}/{args.repeat}] uvicorn: cold {uv_cold[-1][0]:.1f} s ({uv_cold[-1][1]:.0f} s CPU), "
                          f"warm {uv_warm[-1][0]:.1f} s, "
                          f"load {loads[-1]:.1f}", flush=True)
        loads.append(load_average())
    finally:
        for folder in [*caches, before]:
            shutil.rmtree(folder, ignore_errors=True)
        for cache in caches:
            _lock_of(cache).unlink(missing_ok=True)

    n = args.repeat
    group_names = [g for g, _ in serve_cold[0].groups]
    group_cold = [median([s.groups[k][1] for s in serve_cold]) for k in range(len(group_names))]
    group_warm = [median([s.groups[k][1] for s in serve_warm]) for k in range(len(group_names))]
    lines = [
        f"Cold and warm starts, medians of {n} runs (each cold run with a fresh, empty `NUMBA_CACHE_DIR`, checked "
        f"to receive {_received(expected, missing)}; the warm run then reuses it). {_census_text(found)} "
        f"{os.cpu_count()} cores "
        f"({_cpu()}), 1-minute load average {min(loads):.1f}–{max(loads):.1f} during the run (median "
        f"{median(loads):.1f}). `robolab serve` is timed from the command to its banner (printed once /health "
        f"answers), uvicorn to its first /health 200 (kernels loaded, batch and symbolic workers started). CPU: "
        f"user + system seconds of the server's processes (the API, its batch and symbolic workers) by then.",
        "",
        "| start | cold (empty numba cache) | CPU, cold | warm | CPU, warm | runs, cold |",
        "|---|---|---|---|---|---|",
        f"| `robolab serve` (banner) | {median([s.seconds for s in serve_cold]):.1f} s | "
        f"{median([s.cpu_s for s in serve_cold]):.0f} s | {median([s.seconds for s in serve_warm]):.1f} s | "
        f"{median([s.cpu_s for s in serve_warm]):.0f} s | {_runs([s.seconds for s in serve_cold])} |",
        f"| … of which `compile_kernels` | {median([s.compile_s for s in serve_cold]):.1f} s | | "
        f"{median([s.compile_s for s in serve_warm]):.2f} s | | {_runs([s.compile_s for s in serve_cold])} |",
        f"| `uvicorn server.api.app:app` (/health): kernels first, then the workers | "
        f"{median([x[0] for x in uv_cold]):.1f} s | {median([x[1] for x in uv_cold]):.0f} s | "
        f"{median([x[0] for x in uv_warm]):.1f} s | {median([x[1] for x in uv_warm]):.0f} s | "
        f"{_runs([x[0] for x in uv_cold])} |",
        f"| the same, start-up of {args.baseline} (before issue 15.4: kernels, batch and symbolic workers at once) "
        f"| {median([x[0] for x in uv_before]):.1f} s | {median([x[1] for x in uv_before]):.0f} s | "
        f"{median([x[0] for x in uv_before_warm]):.1f} s | {median([x[1] for x in uv_before_warm]):.0f} s | "
        f"{_runs([x[0] for x in uv_before])} |",
        "",
        "`compile_kernels`' groups in the cold `robolab serve` (from one progress line to the next, medians):",
        "",
        "| group | cold | warm |",
        "|---|---|---|",
    ]
    lines += [f"| {name} | {c:.1f} s | {w:.2f} s |" for name, c, w in zip(group_names, group_cold, group_warm)
              if c >= 0.05]
    rest = [k for k, c in enumerate(group_cold) if c < 0.05]
    if rest:
        lines.append(f"| the other {len(rest)} groups (loads of what the first ones compiled), together | "
                     f"{sum(group_cold[k] for k in rest):.2f} s | {sum(group_warm[k] for k in rest):.2f} s |")
    body = "## Start-up: cold and warm (`bench/bench_startup.py`)\n\n" + "\n".join(lines)
    write_section("startup", body)
    print(body)


def _received(expected: set[str], missing: set[str]) -> str:
    if not missing:
        return f"every one of the {len(expected)} functions `compile_kernels` compiles"
    return (f"{len(expected) - len(missing)} of the {len(expected)} functions `compile_kernels` compiles, not "
            f"{', '.join(sorted(missing))}")


def _census_text(found: Census) -> str:
    loaded = ", ".join(f"`{name}`" for name in sorted(found.loaded)) or "none"
    uncalled = ", ".join(f"`{name}`" for name in sorted(found.uncalled)) or "none"
    return (f"Counted by numba in a cold `compile_kernels` (fresh cache, fresh process): {found.compiled} "
            f"signatures of {len(found.reached)} functions compiled, {sum(found.loaded.values())} loaded from the "
            f"cache ({loaded}: each a second dispatcher of a function this run had just compiled, so nothing "
            f"came from the tree's `__pycache__`); compiled functions it never calls (compiled at their first call, if "
            f"any request makes one): {uncalled}.")


def _runs(xs: list[float]) -> str:
    return ", ".join(f"{x:.1f}" for x in xs)


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "CPU unknown"


if __name__ == "__main__":
    main()
