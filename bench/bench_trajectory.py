"""Benchmark: a 6-axis synchronised trapezoid (t_f = 5 s) sampled at 1 kHz (5001 samples of t, q, q̇, q̈).

Three ways in the same run: server.models.arm.trajectory_joint (vectorised numpy), a plain Python loop over the
samples (the same piecewise law, scalar math), and ruckig with max_jerk = ∞ (the same second-order limits),
sampled with Trajectory.at_time at each sample time and, separately, stepped by its online update at 1 kHz.
Prints medians and writes them into this family's section of bench/RESULTS.md.

    .venv/bin/python bench/bench_trajectory.py
"""
from __future__ import annotations

import math
import sys
from importlib.metadata import version
from pathlib import Path

import numpy as np
from ruckig import InputParameter, OutputParameter, Result, Ruckig, Trajectory

from server.models.arm.trajectory_joint import joint_trajectory

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import median_seconds, write_section  # noqa: E402

DT = 1e-3
N_AXES = 6
KV = np.array([1.0, 1.2, 1.5, 2.0, 2.5, 3.0])   # rad/s
KA = np.array([2.0, 3.0, 4.0, 5.0, 6.0, 8.0])   # rad/s²
Q0 = np.zeros(N_AXES)
# axis 1 is the slowest: t_f = K_v/K_a + D/K_v = 0.5 + 4.5 = 5 s; the others move less
QF = np.array([4.5, -3.0, 2.0, 1.0, -0.5, 0.0])
REPEATS = 30


def ours():
    traj = joint_trajectory(Q0, QF, KV, KA, "trapezoid", synchronize=True)
    s = traj.sample(DT)
    return traj, s


def python_loop(traj):
    """Baseline: the same law, one sample and one axis at a time in pure Python."""
    rows = []
    m = int(round(traj.tf / DT)) + 1
    axes = [(float(q0), a.delta, a.tau, a.tf, a.lam * a.kv, a.gamma * a.ka) for q0, a in zip(traj.q0, traj.axes)]
    for k in range(m):
        t = min(k * DT, traj.tf)
        q_row, qd_row, qdd_row = [], [], []
        for q0, d, tau, tf, v, a in axes:
            sg = math.copysign(1.0, d) if d else 0.0
            if t < tau:
                u, du, ddu = 0.5 * a * t * t, a * t, a
            elif t < tf - tau:
                u, du, ddu = v * (t - 0.5 * tau), v, 0.0
            elif t < tf:
                r = tf - t
                u, du, ddu = abs(d) - 0.5 * a * r * r, a * r, -a
            else:
                u, du, ddu = abs(d), 0.0, 0.0
            q_row.append(q0 + sg * u), qd_row.append(sg * du), qdd_row.append(sg * ddu)
        rows.append((t, q_row, qd_row, qdd_row))
    return rows


def ruckig_input() -> InputParameter:
    inp = InputParameter(N_AXES)
    inp.current_position, inp.current_velocity, inp.current_acceleration = Q0.tolist(), [0.0] * 6, [0.0] * 6
    inp.target_position, inp.target_velocity, inp.target_acceleration = QF.tolist(), [0.0] * 6, [0.0] * 6
    inp.max_velocity, inp.max_acceleration = KV.tolist(), KA.tolist()
    inp.max_jerk = [math.inf] * N_AXES
    return inp


def ruckig_at_time():
    """ruckig: compute the trajectory once, then sample it at every 1 ms with at_time."""
    otg, traj = Ruckig(N_AXES), Trajectory(N_AXES)
    otg.calculate(ruckig_input(), traj)
    m = int(math.floor(traj.duration / DT)) + 1
    return traj, [traj.at_time(k * DT) for k in range(m)]


def ruckig_online():
    """ruckig: the online interface, one update per 1 ms control cycle until Finished."""
    otg, inp, out = Ruckig(N_AXES, DT), ruckig_input(), OutputParameter(N_AXES)
    samples = []
    while otg.update(inp, out) == Result.Working:
        samples.append(out.new_position)
        out.pass_to_input(inp)
    return samples


def main() -> None:
    traj, s = ours()
    loop = python_loop(traj)
    q_loop = np.array([row[1] for row in loop])
    qd_loop = np.array([row[2] for row in loop])
    agree = max(np.abs(q_loop - s.q).max(), np.abs(qd_loop - s.qd).max())
    rk_traj, rk_samples = ruckig_at_time()
    rk_q = np.array([p for p, _, _ in rk_samples])
    k = min(len(rk_q), len(s.q))
    ruckig_gap = np.abs(rk_q[:k] - s.q[:k]).max()

    # milliseconds per full sampling: medians of single calls, after one untimed warm-up call
    t_ours = 1e3 * median_seconds(ours, repeat=REPEATS, warmup=1)
    t_eval = 1e3 * median_seconds(lambda: traj.evaluate(s.t), repeat=REPEATS, warmup=1)
    t_loop = 1e3 * median_seconds(lambda: python_loop(traj), repeat=5, warmup=1)
    t_rk = 1e3 * median_seconds(ruckig_at_time, repeat=10, warmup=1)
    t_rk_online = 1e3 * median_seconds(ruckig_online, repeat=10, warmup=1)
    lines = [
        "## Trajectory generation (`bench/bench_trajectory.py`)",
        "",
        f"6-axis synchronised trapezoid, t_f = {traj.tf:.3f} s, sampled at 1 kHz: {len(s.t)} samples of t, q, q̇, q̈ "
        f"(numpy {np.__version__}, ruckig {version('ruckig')}, max_jerk = inf; medians; "
        "2 shared cores, other jobs running).",
        "",
        "| method | median per full sampling | ratio to ours |",
        "|---|---|---|",
        f"| ours: `joint_trajectory` + `sample(1 ms)` (vectorised) | {t_ours:.3f} ms | 1 |",
        f"| ours: `evaluate(t)` only (plan reused) | {t_eval:.3f} ms | {t_eval / t_ours:.2f} |",
        f"| plain Python loop (same law, scalar) | {t_loop:.1f} ms | {t_loop / t_ours:.0f}× slower |",
        f"| ruckig: `calculate` + `at_time` every 1 ms | {t_rk:.2f} ms | {t_rk / t_ours:.0f}× slower |",
        f"| ruckig: online `update` at 1 kHz | {t_rk_online:.2f} ms | {t_rk_online / t_ours:.0f}× slower |",
        "",
        f"Target ≤ 2 ms and faster than ruckig: {'met' if t_ours <= 2.0 and t_ours < t_rk else 'NOT met'}. "
        f"Python loop agrees with the vectorised samples to {agree:.1e}; ruckig's duration "
        f"{rk_traj.duration:.4f} s (ours {traj.tf:.4f} s), max |q_ruckig − q_ours| = {ruckig_gap:.2e} rad "
        "(ruckig synchronises the durations only; the course's profile also shares τ, so the shapes differ).",
    ]
    text = "\n".join(lines)
    print(text)
    write_section("trajectory", text)


if __name__ == "__main__":
    main()
