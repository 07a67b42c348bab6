"""Symbolic derivations: time per derivation (in-process and through the bounded worker), and the
generated MGD algorithm against the numeric forward model (baseline measured in the same run).

Run by hand: ``.venv/bin/python bench/bench_symbolic.py``; writes its section of bench/RESULTS.md.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from common import load_average, median_seconds, write_section  # noqa: E402

from server.models.arm.geometric import tool_transform  # noqa: E402
from server.models.presets import load_preset  # noqa: E402
from server.models.symbolic import derive  # noqa: E402
from server.models.symbolic.fk import forward_derivation  # noqa: E402
from server.models.symbolic.jacobian import jacobian_derivation  # noqa: E402
from server.models.symbolic.lagrange import dynamics_derivation  # noqa: E402


def main() -> None:
    rows = []
    for rid in ("planar_2r", "rrp", "prrrrp", "rrprrr", "puma560"):
        robot = load_preset(rid)
        fk = median_seconds(lambda: forward_derivation(robot), repeat=3)
        jac = median_seconds(lambda: jacobian_derivation(robot, determinant=False), repeat=3)
        rows.append((rid, fk, jac))
    det_2r = median_seconds(lambda: jacobian_derivation(load_preset("planar_2r")), repeat=3)
    det_rrprrr = median_seconds(lambda: jacobian_derivation(load_preset("rrprrr")), repeat=1)
    dyn_2r = median_seconds(lambda: dynamics_derivation(load_preset("planar_2r")), repeat=3)
    dyn_rrp = median_seconds(lambda: dynamics_derivation(load_preset("rrp")), repeat=3)
    derive("fk", load_preset("planar_2r"))                            # start the worker
    bounded = median_seconds(lambda: derive("fk", load_preset("prrrrp")), repeat=5)
    puma_det = derive("jacobian", load_preset("puma560"))
    gram = derive("jacobian", load_preset("prrrrp"))

    robot = load_preset("prrrrp")
    ns: dict = {}
    exec(forward_derivation(robot).algorithm(), ns)
    qs = [np.random.default_rng(k).uniform(robot.q_lower, robot.q_upper) for k in range(2000)]
    qlists = [q.tolist() for q in qs]
    algo = median_seconds(lambda: [ns["mgd"](q) for q in qlists], repeat=5) / len(qs)
    numeric = median_seconds(lambda: [tool_transform(robot, q) for q in qs], repeat=5) / len(qs)

    load = load_average()
    lines = ["## Symbolic derivations (`bench/bench_symbolic.py`)", "",
             f"sympy, Python {sys.version.split()[0]}, 2 shared cores, load average {load:.1f} (compare ratios).", "",
             "| robot | MGD with D_i (in-process) | J without det (in-process) |", "|---|---|---|"]
    lines += [f"| {rid} | {fk * 1e3:.0f} ms | {jac * 1e3:.0f} ms |" for rid, fk, jac in rows]
    lines += ["", "| measure | median |", "|---|---|",
              f"| planar 2R: J + det + singularities | {det_2r * 1e3:.0f} ms |",
              f"| RRPRRR: J + det (6×6, intermediate frame R_3) + singularities | {det_rrprrr:.1f} s |",
              f"| planar 2R: Lagrange A, c_ijk, C, g | {dyn_2r * 1e3:.0f} ms |",
              f"| RRP: Lagrange A, c_ijk, C, g | {dyn_rrp * 1e3:.0f} ms |",
              f"| PRRRRP MGD through derive (warm worker, pickling, rendering) | {bounded * 1e3:.0f} ms |",
              f"| PUMA 560 J + det through derive | timed_out={puma_det.timed_out} after "
              f"{puma_det.seconds:.1f} s (J returned: {puma_det.answer is not None}) |",
              f"| PRRRRP J + det(J_t·J_tᵀ) (rank 5: Gram determinant of 4 task rows) through derive | "
              f"timed_out={gram.timed_out} after {gram.seconds:.1f} s (J returned: {gram.answer is not None}) |",
              f"| generated PRRRRP MGD algorithm, per pose | {algo * 1e6:.1f} µs |",
              f"| baseline: numeric `geometric.tool_transform`, per pose (same run) | {numeric * 1e6:.1f} µs "
              f"(algorithm ×{numeric / algo:.1f} faster) |"]
    section = "\n".join(lines)
    write_section("symbolic", section)
    print(section)


if __name__ == "__main__":
    main()
