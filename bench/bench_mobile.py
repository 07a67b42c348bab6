"""Benchmark: fixed-step simulation of the wheeled robots (server.models.mobile), 10 000 steps of dt = 1 ms.

Open loop (unicycle at constant v, ω, whose exact path is a circle): ours (RK4 with held inputs, its stages
vectorised over the steps), the same RK4 step by step, and scipy's solve_ivp (RK45, rtol = 1e-10, same 10 001 output times) in the same run, with each one's
largest distance to the exact circle. Closed loop: per-step cost of each controller (the law, the projection on
the reference, RK4). Prints medians and writes them into this family's section of bench/RESULTS.md.

    .venv/bin/python bench/bench_mobile.py
"""
from __future__ import annotations

import sys
import time
from importlib.metadata import version
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from server.models.mobile import Car, Unicycle, controllability, simulate, simulate_spec
from server.models.mobile.simulation import rk4_step

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import load_average, median_seconds, write_section  # noqa: E402

DT, STEPS = 1e-3, 10_000
REPEATS = 5
UNI, CAR = Unicycle(0.05, 0.2), Car(1.0, 0.5)
V, W = 0.8, 0.4


def circle_error(states: np.ndarray, t: np.ndarray) -> float:
    th = W * t
    exact = np.column_stack([V / W * np.sin(th), V / W * (1 - np.cos(th))])
    return float(np.abs(states[:, :2] - exact).max())


def ours():
    return simulate(UNI, [0, 0, 0], DT, STEPS * DT, inputs=[[V, W]])


def scalar_loop():
    X, out = [0.0, 0.0, 0.0], [[0.0, 0.0, 0.0]]
    for _ in range(STEPS):
        X = rk4_step(UNI, X, (V, W), DT)
        out.append(X)
    return np.array(out)


def scipy_rk45():
    t = np.arange(STEPS + 1) * DT
    return solve_ivp(lambda _, X: UNI.state_dot(X, (V, W)), (0, t[-1]), [0, 0, 0], t_eval=t, rtol=1e-10,
                     atol=1e-12, method="RK45")


CONTROLLERS = {
    "path following (circle)": (UNI, {"kind": "path_following", "speed": 1.0,
                                      "reference": {"kind": "circle", "center": [0, 0], "radius": 2}}),
    "path following (figure-eight polyline)": (UNI, {"kind": "path_following", "speed": 1.0,
                                                     "reference": {"kind": "figure_eight", "size": 6}}),
    "tracking (circle, P and H⁻¹)": (UNI, {"kind": "tracking", "speed": 0.5,
                                          "reference": {"kind": "circle", "center": [0, 0], "radius": 2}}),
    "posture": (UNI, {"kind": "posture", "goal": [1, 1, 0.5]}),
    "pure pursuit (waypoints)": (UNI, {"kind": "pure_pursuit", "speed": 0.5,
                                       "reference": {"kind": "waypoints", "points": [[0, 0], [2, 0], [2, 2], [4, 3]]}}),
    "car path following (line)": (CAR, {"kind": "path_following", "speed": 1.0,
                                        "reference": {"kind": "line", "point": [0, 0], "heading": 0.3}}),
}


def main() -> None:
    controllability.cache_clear()
    t0 = time.perf_counter()
    for model in ("unicycle", "car", "wheel"):
        controllability(model)
    lie_ms = 1e3 * (time.perf_counter() - t0)
    # milliseconds: medians of single runs, after one untimed warm-up run
    ours_ms, loop_ms, scipy_ms = (1e3 * median_seconds(fn, repeat=REPEATS, warmup=1)
                                  for fn in (ours, scalar_loop, scipy_rk45))
    sim, ref = ours(), scipy_rk45()
    err_ours, err_scipy = circle_error(sim.states, sim.t), circle_error(ref.y.T, ref.t)
    err_loop = circle_error(scalar_loop(), sim.t)
    rows = [f"| open loop, ours: `simulate` (RK4 stages vectorised over the steps) | {ours_ms:.2f} ms | 1 | "
            f"{err_ours:.1e} m |",
            f"| open loop, the same RK4 step by step (`rk4_step` loop) | {loop_ms:.1f} ms "
            f"({1e3 * loop_ms / STEPS:.1f} µs/step) | {loop_ms / ours_ms:.0f} | {err_loop:.1e} m |",
            f"| open loop, scipy solve_ivp RK45 (rtol 1e-10), 10 001 outputs | {scipy_ms:.2f} ms | "
            f"{scipy_ms / ours_ms:.1f} | {err_scipy:.1e} m |"]
    for name, (vehicle, spec) in CONTROLLERS.items():
        x0 = [0, -1, 0.5] if isinstance(vehicle, Unicycle) else [0, -1, 0.5, 0]
        ms = 1e3 * median_seconds(lambda: simulate_spec(vehicle, x0, DT, STEPS * DT, controller=spec),
                                  repeat=3, warmup=1)
        rows.append(f"| closed loop: {name} | {ms:.0f} ms ({1e3 * ms / STEPS:.1f} µs/step) | {ms / ours_ms:.0f} | |")
    load = load_average()
    text = "\n".join([
        "## Mobile robots (`bench/bench_mobile.py`)", "",
        f"Unicycle r = 0.05 m, l = 0.2 m; car L = 1 m, φ_max = 0.5 rad; {STEPS} steps of dt = {DT * 1e3:g} ms; "
        f"medians of {REPEATS} (closed loop: 3); numpy {version('numpy')}, scipy {version('scipy')}, "
        f"load average {load:.1f} on 2 shared cores (compare ratios, not absolute times).", "",
        "| run | median | ratio to ours (open loop, vectorised) | max distance to the exact circle |", "|---|---|---|---|",
        *rows, "",
        f"Lie brackets and ranks (sympy, unicycle + car + wheel, first call, then cached): {lie_ms:.0f} ms. "
        "A closed loop is inherently step by step (the law reads the state): a request at the bound "
        "(MAX_SAMPLES = 200 000 steps) costs ≈ 20× its 10 000-step figure.",
    ])
    print(text)
    write_section("mobile", text)


if __name__ == "__main__":
    main()
