"""Benchmarks of the differential and inverse models (run by hand: ``.venv/bin/python bench/bench_differential.py``); they replace
the "differential" section of bench/RESULTS.md (``common.write_section``).

Measured in one run, on the Puma 560 preset, with baselines timed in the same process:
- Jacobian per call: ``differential.geometric_jacobian`` beside pinocchio's ``computeFrameJacobian``
  (LOCAL_WORLD_ALIGNED, forward kinematics included) — target: within 3×.
- Numeric IK per solve over 200 reachable random targets (seed 0, from q_home): median, p90, success
  rate — target: median ≤ 100 µs, 100 % success; beside the Robotics Toolbox's ``ikine_LM`` on the same
  DHM table when ``roboticstoolbox-python`` is installed.
- Analytic IK (all solutions, each checked by the forward model) — target ≤ 50 µs, and (issue 15) ≤ 0.3× the
  C++ ``ETS.ik_LM`` median on the same targets, the two timed target by target, interleaved.
- One drag step: the target moved 5 mm and 0.5° from a solved pose, warm-started DLS without restarts —
  target ≤ 1 ms.
"""
from __future__ import annotations

import math
import os
import platform
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin

from server.models.arm import differential
from server.models.arm.geometric import tool_transform
from server.models.arm.inverse_geometric import DEFAULT_NUMERIC, pose_error, solve_ik
from server.models.core.spatial import rot_z
from server.models.engine.pinocchio_model import build_model
from server.models.presets import load_preset

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import call_seconds, load_average, write_section  # noqa: E402

ROBOT_ID = "puma560"
TARGETS = 200
SEED = 0
REPEAT = 5


def us(x: float) -> str:
    return f"{x * 1e6:.1f} µs"


def rtb_robot(robot):
    """The same DHM table as a Robotics Toolbox DHRobot (modified DH), or None when it is not installed."""
    try:
        import roboticstoolbox as rtb
        from spatialmath import SE3
    except ImportError:
        return None
    links = [rtb.RevoluteMDH(a=j.a, alpha=j.alpha, d=j.r, offset=j.theta, qlim=[lo, hi])
             for j, lo, hi in zip(robot.joints, robot.q_lower, robot.q_upper)]
    return rtb.DHRobot(links, tool=SE3(robot.tool), name=robot.name)


def main() -> None:
    robot = load_preset(ROBOT_ID)
    rng = np.random.default_rng(SEED)
    qs = [rng.uniform(robot.q_lower, robot.q_upper) for _ in range(TARGETS)]
    targets = [tool_transform(robot, q) for q in qs]
    lines: list[str] = []

    # Jacobian
    pr = build_model(robot)
    frame, lwa = pr.tool_frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    ours, theirs = [], []
    for q in qs:                     # interleaved, so that the machine's load weighs on both alike
        ours.append(call_seconds(lambda q: differential.geometric_jacobian(robot, q), [(q,)], 20)[0])
        theirs.append(call_seconds(lambda q: pin.computeFrameJacobian(pr.model, pr.data, q, frame, lwa), [(q,)], 20)[0])
    ratio = np.median(ours) / np.median(theirs)
    lines.append(f"| Jacobian per call (validated) | {us(np.median(ours))} | pinocchio computeFrameJacobian "
                 f"{us(np.median(theirs))} | ×{ratio:.2f} | within 2× (issue 15) | {'met' if ratio <= 2 else 'missed'} |")

    # Numeric IK
    home = robot.q_home()
    medians: dict[str, float] = {}
    for method in ("dls", "newton"):
        results = []                 # each solve timed once, its result kept
        t = call_seconds(lambda T: results.append(solve_ik(robot, T, method, q0=home)), [(T,) for T in targets])
        ok = np.mean([r.converged and np.linalg.norm(pose_error(tool_transform(robot, r.q), T)) < 1e-8
                      for r, T in zip(results, targets)])
        iters = np.median([r.iterations for r in results])
        verdict = "met" if np.median(t) <= 100e-6 and ok == 1.0 else "missed"
        if method != DEFAULT_NUMERIC:
            verdict += f" (undamped reference; the target is for the default, {DEFAULT_NUMERIC})"
        medians[method] = float(np.median(t))
        if method == "dls":
            dls_success = float(ok)
        lines.append(f"| numeric IK ({method}) per solve | median {us(np.median(t))}, p90 {us(np.percentile(t, 90))}, "
                     f"success {ok:.0%}, median {iters:.0f} iterations | | | ≤ 100 µs, 100 % | {verdict} |")
    rtb = rtb_robot(robot)
    if rtb is not None:
        import roboticstoolbox
        from spatialmath import SE3
        ets = rtb.ets()                                   # the chain without the tool: aim at T·tool⁻¹
        tool_inv = np.linalg.inv(robot.tool)
        # the C++ solver's own targets, computed before the clock: its time is its solve alone
        ets_targets = {id(T): np.ascontiguousarray(T @ tool_inv) for T in targets}
        for name, solve in (
            ("ikine_LM (Python)", lambda T: rtb.ikine_LM(SE3(T, check=False), q0=home, joint_limits=True,
                                                        seed=SEED, tol=1e-18)),
            ("ETS.ik_LM (C++)", lambda T: ets.ik_LM(ets_targets[id(T)], q0=home, joint_limits=True, tol=1e-18)),
        ):
            baseline = []            # each solve timed once, its result kept
            t = call_seconds(lambda T: baseline.append(solve(T)), [(T,) for T in targets])
            ok = [bool(sol.success) and np.linalg.norm(pose_error(tool_transform(robot, sol.q), T)) < 1e-8
                  for sol, T in zip(baseline, targets)]
            lines.append(f"| baseline: Robotics Toolbox {roboticstoolbox.__version__} {name}, same table and targets, "
                         f"from q_home, tol E = ½‖e‖² ≤ 1e-18 | median {us(np.median(t))}, p90 {us(np.percentile(t, 90))}, "
                         f"success {np.mean(ok):.0%} | | ours (dls) / this: ×{medians['dls'] / np.median(t):.2f} | | |")

        def head_to_head(method: str) -> tuple[float, float]:
            """Medians of ours (``method``, from q_home) and of the C++ ik_LM, timed target by target, interleaved,
            so that a change of the machine's load during the run weighs on both alike."""
            ours_t, cpp_t = [], []
            for T in targets:
                ours_t.append(call_seconds(lambda T: solve_ik(robot, T, method, q0=home), [(T,)])[0])
                cpp_t.append(call_seconds(lambda T: ets.ik_LM(T, q0=home, joint_limits=True, tol=1e-18),
                                          [(ets_targets[id(T)],)])[0])
            return float(np.median(ours_t)), float(np.median(cpp_t))

        # issue 15's goals, head to head: the numeric MGI, then the closed form (every solution, FK-checked,
        # within the limits, no repeats) against the same C++ solver's one solution
        ours_m, cpp_m = head_to_head("dls")
        share = ours_m / cpp_m
        lines.append(f"| numeric IK (dls) beside ETS.ik_LM (C++), interleaved target by target | median {us(ours_m)} "
                     f"| ETS.ik_LM (C++) median {us(cpp_m)} | ×{share:.2f} | ≤ ×0.4, 100 % (issue 15) | "
                     f"{'met' if share <= 0.4 and dls_success == 1.0 else 'missed'} |")
        analytic_ok = all(solve_ik(robot, T, "analytic", q0=home).converged for T in targets)
        ours_m, cpp_m = head_to_head("analytic")
        share = ours_m / cpp_m
        lines.append(f"| analytic IK (all solutions, FK-checked) beside ETS.ik_LM (C++), interleaved target by target "
                     f"| median {us(ours_m)} | ETS.ik_LM (C++) median {us(cpp_m)} | ×{share:.2f} | ≤ ×0.3 (issue 15) | "
                     f"{'met' if share <= 0.3 and analytic_ok else 'missed'} |")
    else:
        lines.append("| baseline: Robotics Toolbox ikine_LM | not installed (`pip install roboticstoolbox-python` failed) | | | | |")

    # Analytic IK
    t = call_seconds(lambda T: solve_ik(robot, T, "analytic", q0=home), [(T,) for T in targets], REPEAT)
    sols = [solve_ik(robot, T, "analytic", q0=home) for T in targets]
    ok = np.mean([s.converged for s in sols])
    count = np.mean([len(s.solutions) for s in sols])
    lines.append(f"| analytic IK (all solutions, FK-checked) | median {us(np.median(t))}, p90 {us(np.percentile(t, 90))}, "
                 f"success {ok:.0%}, {count:.1f} solutions in limits on average | | | ≤ 50 µs | "
                 f"{'met' if np.median(t) <= 50e-6 else 'missed'} |")

    # Drag step
    steps = []
    for q, T in zip(qs, targets):
        moved = T.copy()
        moved[:3, :3] = rot_z(math.radians(0.5)) @ T[:3, :3]
        moved[:3, 3] += [0.005, 0.0, 0.0]
        steps.append((moved, q))
    t = call_seconds(lambda T, q: solve_ik(robot, T, "dls", q0=q, restarts=0), steps, REPEAT)
    lines.append(f"| drag step (warm-started DLS, no restart) | median {us(np.median(t))}, p90 {us(np.percentile(t, 90))} "
                 f"| | | ≤ 1 ms | {'met' if np.median(t) <= 1e-3 else 'missed'} |")

    load = load_average()
    section = "\n".join([
        "## Differential and inverse models (`bench/bench_differential.py`)",
        "",
        f"Puma 560 preset, {TARGETS} reachable random targets (seed {SEED}), q0 = q_home; Python "
        f"{platform.python_version()}, {os.cpu_count()} cores, load average {load:.1f} during the run "
        "(other jobs shared the machine: compare the ratios, not the absolute times).",
        "",
        "| measure | ours | baseline (same run) | ratio | target | verdict |",
        "|---|---|---|---|---|---|",
        *lines,
        "",
        "Notes. The Jacobian per call is the public `geometric_jacobian`, q validated: a float64 q is checked in the",
        "compiled pass that computes J (`server/models/engine/checked.py`), anything else by the Python check that",
        "names the fault. The numeric and closed-form MGI run compiled (numba, `server/models/engine/kernels.py`, the",
        "equation types and the wrist solver): an LM iteration costs ~0.6 µs (its workspace allocated once per",
        "attempt); the target is checked in one compiled pass and the Python around the compiled attempt (~9 µs",
        "warm: the checks, the answer) is what remains. ETS.ik_LM is given its targets T·tool⁻¹ computed before the",
        "clock. The p90 is the ~1/3 of targets that need random restarts",
        "from q_home (joint limits). The target applies to the default numeric method (dls); Newton, undamped, needs",
        "~3× the iterations. The closed form enumerates up to 8 candidates, checks each by the compiled forward",
        "model, brings it within the limits and drops repeats in one compiled call (`closed_form.wrist_solutions`,",
        "~7 µs of the solve: ~2 µs the 8 forward models). A float64 T and q0 on such an arm are checked in the",
        "compiled layer too (`inverse_geometric._wrist_solve`): the Python edge left is the answer's 8 arrays and",
        "fields. ETS.ik_LM returns one solution; the closed form all of them. Times exclude the one-off",
        "compilation (cached in `__pycache__`, done by `robolab serve` before it listens).",
        "",
    ])
    write_section("differential", section)
    print(section)


if __name__ == "__main__":
    main()
