"""Helpers shared by the bench/bench_*.py scripts: timing, and writing a family's section of bench/RESULTS.md.

The scripts are run by hand from the project root (``.venv/bin/python bench/bench_x.py``) and import this
module after putting their own folder on ``sys.path``.
"""
from __future__ import annotations

import os
import re
import statistics
import time
from collections.abc import Callable, Iterable
from pathlib import Path

import numpy as np

RESULTS = Path(__file__).with_name("RESULTS.md")
TITLE = "# Benchmark results\n"


def load_average() -> float:
    """The machine's 1-minute load average during the run (NaN where the platform has none)."""
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")


def median_seconds(fn: Callable[[], object], number: int = 1, repeat: int = 5, warmup: int = 0) -> float:
    """Median over ``repeat`` runs of the mean time of ``number`` calls of ``fn()``, in seconds.

    ``warmup`` untimed calls come first (caches, lazy imports, JIT-like first-call costs).
    """
    for _ in range(warmup):
        fn()
    runs = []
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        runs.append((time.perf_counter() - start) / number)
    return statistics.median(runs)


def interleaved_medians(fns: list[Callable[[], object]], number: int = 1, repeat: int = 15) -> list[float]:
    """Like :func:`median_seconds` for several functions at once, their runs interleaved (f, g, f, g, …) so
    that a change of the machine's load during the run weighs on each alike; medians in seconds."""
    runs: list[list[float]] = [[] for _ in fns]
    for _ in range(repeat):
        for k, fn in enumerate(fns):
            start = time.perf_counter()
            for _ in range(number):
                fn()
            runs[k].append((time.perf_counter() - start) / number)
    return [statistics.median(r) for r in runs]


def call_seconds(fn: Callable[..., object], args_list: Iterable[tuple], repeat: int = 1) -> np.ndarray:
    """Seconds of one call ``fn(*args)`` for each ``args`` of ``args_list`` (best of ``repeat``): per-call
    samples, for medians and percentiles over a set of inputs."""
    out = []
    for args in args_list:
        best = float("inf")
        for _ in range(repeat):
            start = time.perf_counter()
            fn(*args)
            best = min(best, time.perf_counter() - start)
        out.append(best)
    return np.array(out)


def write_section(family: str, body: str) -> None:
    """Replace the text between ``<!-- family:start -->`` and ``<!-- family:end -->`` in RESULTS.md by ``body``
    (the markers stay, each on its own line); append the section when it is absent, and create the file, with
    its title, when it is missing."""
    start, end = f"<!-- {family}:start -->", f"<!-- {family}:end -->"
    block = f"{start}\n{body}\n{end}"
    text = RESULTS.read_text() if RESULTS.exists() else TITLE
    pattern = re.compile(re.escape(start) + ".*?" + re.escape(end), re.S)
    if pattern.search(text):
        text = pattern.sub(lambda _: block, text, count=1)
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    RESULTS.write_text(text if text.endswith("\n") else text + "\n")
