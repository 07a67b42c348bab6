"""Admission under load (issue 12): a live uvicorn on 127.0.0.1 serves 40 symbolic derivations and 4 batches of
100 000 configurations at once while /health is timed; the figures (p50/p99/max of /health, what was admitted or
refused, the server's peak RSS) are written in its section of bench/RESULTS.md. Run by hand: .venv/bin/python bench/bench_admission.py"""
from __future__ import annotations

import os
import sys
import time
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from common import write_section  # noqa: E402

from tests.api.live_load import (  # noqa: E402
    BATCH_CONFIGURATIONS,
    BATCHES,
    HEALTH_PROBES,
    SYMBOLIC_REQUESTS,
    children,
    peak_rss_mb,
    run_load,
    start_api,
)


def main() -> None:
    proc, port = start_api()
    try:
        result = run_load(port)
        rss = peak_rss_mb(proc.pid)
        workers = [peak_rss_mb(child) for child in children(proc.pid)]
    finally:
        proc.terminate()
        proc.wait(30)
    load = os.getloadavg()[0]
    lines = [
        f"## Admission under load (bench/bench_admission.py, {time.strftime('%Y-%m-%d')})",
        "",
        f"One uvicorn process on 127.0.0.1, {os.cpu_count()} cores (load average {load:.1f} when it ended); "
        f"{SYMBOLIC_REQUESTS} × `/v1/symbolic/jacobian` (puma560) and {BATCHES} × `/v1/fk/batch` of "
        f"{BATCH_CONFIGURATIONS} configurations ({result.batch_body_mb:.1f} MB each) sent at once, "
        f"{HEALTH_PROBES} `/health` probes meanwhile (one keep-alive connection).",
        "",
        "| figure | value |",
        "|---|---|",
        f"| /health p50 | {result.p(0.50):.1f} ms |",
        f"| /health p99 | {result.p(0.99):.1f} ms |",
        f"| /health max | {max(result.health_ms):.1f} ms |",
        f"| symbolic answers | {dict(sorted(Counter(result.statuses['symbolic']).items()))} |",
        f"| batch answers | {dict(sorted(Counter(result.statuses['batch']).items()))} |",
        f"| 503 without Retry-After | {result.refusals_without_retry_after} |",
        f"| wall time of the load | {result.wall_s:.1f} s |",
        f"| server peak RSS (VmHWM) | {rss:.0f} MB |",
        f"| its {len(workers)} worker processes (batch, symbolic), peak RSS each | "
        f"{', '.join(f'{w:.0f}' for w in workers)} MB (shared pages counted in each) |",
        "",
    ]
    write_section("admission", "\n".join(lines).rstrip("\n"))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
