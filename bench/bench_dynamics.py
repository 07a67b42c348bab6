"""Benchmarks of the dynamic model (run by hand: ``.venv/bin/python bench/bench_dynamics.py``); they replace
the "dynamics" section of bench/RESULTS.md (``common.write_section``).

Measured in one run, on the PUMA 560 preset (6 joints), with pinocchio's own calls timed in the same process
on the same model:
- inverse dynamics τ(q, q̇, q̈) per call beside ``pinocchio.rnea`` — target: within 3×;
- A(q) per call beside ``pinocchio.crba`` — target: within 3×;
  (each twice: the engine ``DynamicEngine`` used by loops, trusted arrays; and the validated module function);
- a 5 s simulation at 1 kHz (5001 samples, RK4 and semi-implicit, energy recorded at every sample) —
  target ≤ 0.2 s; beside the bare cost of its 4 × 5000 ``pinocchio.aba`` calls in a Python loop.
"""
from __future__ import annotations

import platform
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin

from server.models.arm import dynamics
from server.models.engine.pinocchio_model import build_model
from server.models.presets import load_preset

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import interleaved_medians, load_average, median_seconds, write_section  # noqa: E402

ROBOT_ID = "puma560"
CALLS = 20_000
REPEAT = 7
SIM_REPEAT = 5


def per_call(fn, calls: int = CALLS) -> float:
    """Median over ``REPEAT`` runs of the time per call, µs."""
    return 1e6 * median_seconds(fn, calls, REPEAT)


def main() -> None:
    robot = load_preset(ROBOT_ID)
    n = robot.dof
    rng = np.random.default_rng(0)
    q = rng.uniform(robot.q_lower, robot.q_upper)
    qd, qdd = rng.normal(size=n), rng.normal(size=n)
    g0 = np.array(dynamics.DEFAULT_GRAVITY)
    built = build_model(robot)
    model, data = built.model, built.data
    engine = dynamics.dynamic_engine(robot)
    assert np.allclose(engine.inverse(q, qd, qdd, g0), pin.rnea(model, data, q, qd, qdd), atol=1e-10)
    assert np.allclose(engine.inertia(q), pin.crba(model, data, q), atol=1e-12)

    rows = []
    baselines = {"rnea": lambda: pin.rnea(model, data, q, qd, qdd), "crba": lambda: pin.crba(model, data, q)}
    for name, fn, base_name in [
        ("τ: `DynamicEngine.inverse` (RNEA + friction)", lambda: engine.inverse(q, qd, qdd, g0), "rnea"),
        ("τ: `inverse_dynamics` (validated)", lambda: dynamics.inverse_dynamics(robot, q, qd, qdd), "rnea"),
        ("A(q): `DynamicEngine.inertia` (CRBA)", lambda: engine.inertia(q), "crba"),
        ("A(q): `inertia_matrix` (validated)", lambda: dynamics.inertia_matrix(robot, q), "crba"),
    ]:
        # ours and its baseline timed interleaved: the machine's load weighs on both alike
        ours, base = (1e6 * t for t in interleaved_medians([fn, baselines[base_name]], CALLS, 3 * REPEAT))
        ratio = ours / base
        bound = 2 if "validated" in name else 3    # issue 15: the public calls within 2× of the engine
        rows.append(f"| {name} | {ours:.2f} µs | pinocchio {base_name} {base:.2f} µs | ×{ratio:.2f} | within {bound}× | "
                    f"{'met' if ratio <= bound else 'missed'} |")
    lesson = per_call(lambda: dynamics.inertia_matrix_lesson(robot, q), calls=2000)
    crba = per_call(baselines["crba"])
    rows.append(f"| A(q): `inertia_matrix_lesson` (the course's sum, for teaching) | {lesson:.1f} µs | "
                f"pinocchio crba {crba:.2f} µs | ×{lesson / crba:.0f} | (none) | |")
    christoffel = per_call(lambda: dynamics.christoffel(robot, q), calls=2000)
    rows.append(f"| c_ijk: `christoffel` (n RNEA derivatives) | {christoffel:.1f} µs | | | (none) | |")

    h = 1e-3

    def bare_aba_loop() -> None:
        tau = np.zeros(n)
        for _ in range(4 * 5000):
            pin.aba(model, data, q, qd, tau)

    bare = median_seconds(bare_aba_loop, repeat=SIM_REPEAT)
    rows.append(f"| baseline: 4 × 5000 `pinocchio.aba` calls, bare Python loop | {bare * 1e3:.1f} ms | | | | |")
    for integrator in ("rk4", "semi_implicit"):
        for kind in ("zero", "computed_torque"):
            control = dynamics.Control(kind, q_ref=q if kind == "computed_torque" else None)
            sim_q0 = robot.q_home()
            wall = median_seconds(lambda: dynamics.simulate(robot, sim_q0, np.zeros(n), 5.0, h, control,
                                                            integrator=integrator), repeat=SIM_REPEAT)
            sim = dynamics.simulate(robot, sim_q0, np.zeros(n), 5.0, h, control, integrator=integrator)
            extra = (f"energy drift {np.ptp(sim.energy):.1e} J" if kind == "zero" else
                     f"max ‖q − q_r‖∞ {np.abs(sim.q - sim.q_ref).max():.1e} rad")
            rows.append(f"| 5 s at 1 kHz ({len(sim.t)} samples), {integrator}, control {kind} ({extra}) | "
                        f"{wall * 1e3:.1f} ms | bare aba loop {bare * 1e3:.1f} ms | ×{wall / bare:.2f} | ≤ 200 ms | "
                        f"{'met' if wall <= 0.2 else 'missed'} |")

    load = load_average()
    section = "\n".join([
        "## Dynamic model (`bench/bench_dynamics.py`)",
        "",
        f"{robot.name} preset ({n} joints), random state (seed 0); medians of {3 * REPEAT} × {CALLS} calls, each "
        f"function interleaved with its pinocchio baseline (simulations: "
        f"{SIM_REPEAT} runs); Python {platform.python_version()}, pinocchio {pin.__version__}, 2 cores, load average "
        f"{load:.1f} during the run (other jobs shared the machine: compare the ratios, not the absolute times).",
        "",
        "| measure | ours | baseline (same run) | ratio | target | verdict |",
        "|---|---|---|---|---|---|",
        *rows,
        "",
        "Notes. The engine rows are the models' own calls (pinocchio behind the lock and g₀). The validated rows are",
        "the public functions, inputs checked (sizes, finite, within ±MAX_MAGNITUDE; τ finite): for float64 arrays",
        "in one compiled pass (`server/models/engine/checked.py`; `inverse_dynamics` judges q, q̇, q̈ and τ in one",
        "pass after the RNEA), anything else by the Python checks in order, which name the field at fault. Target:",
        "within 2× of pinocchio for the validated calls (issue 15), 3× for the engine's.",
        "",
    ])
    print(section)
    write_section("dynamics", section)


if __name__ == "__main__":
    main()
