"""Workspace of a serial arm (ch. 1, §1.1.7): the positions a point of the arm reaches when the joints take
every allowed value, and the datasheet's envelope figures (ch. 1 §1.3, the TX2-60's "enveloppe de travail").

The point is the origin O_k of a DHM frame R_k (k = 0..n), the tool point O_{n+1}, or the wrist centre of an
arm with a spherical wrist: when joints 4, 5, 6 are revolute with a_4 = a_5 = 0 and r_5 = 0 (and α_4, α_5 not
0 or π), O_5 = O_4 + a_4·x_4 + r_5·z_5 = O_4 lies on z_4 and z_5, and O_6 = O_5 + r_6·z_6 puts z_6 through it
too: the three wrist axes meet at O_5, which depends on q_1, q_2, q_3 only (ch. 1 §1.2, "découplage").

Sampling: q drawn uniformly in [q_min, q_max] (a seeded generator, so a figure can be reproduced), the point
of each sample by the batched forward model (``engine.tool_poses`` on the chain cut at R_k).

Envelope, in R_0 (the base transform removed): the radius ρ = √(x² + y²) is the distance from the axis z_0
of the first joint, the height h = z is measured along z_0 from O_0. Sampled extremes are biased inwards (a
random cloud rarely hits the stretched arm exactly), so each figure is refined by a bounded local optimisation
(L-BFGS-B within the joint limits) started from the best samples: max ρ², min ρ², max h, min h.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from server.models import engine
from server.models.arm.differential import task_rows
from server.models.core.errors import ModelInputError
from server.models.core.limits import (
    MAX_WORKSPACE_SAMPLES,
    WORKSPACE_OPTIMIZER_ITERATIONS,
    WORKSPACE_OPTIMIZER_STARTS,
    WORKSPACE_SECTION_BINS,
)
from server.models.robot import Robot

#: Samples drawn when the request names none.
DEFAULT_SAMPLES = 4_000
#: The named points; any other is a frame index.
POINTS = ("tool", "wrist")
#: The four envelope figures, each an objective (sign, value) on the point in R_0.
_OBJECTIVES = {
    "max_radius": (-1.0, lambda p: p[0] * p[0] + p[1] * p[1]),
    "min_radius": (1.0, lambda p: p[0] * p[0] + p[1] * p[1]),
    "max_height": (-1.0, lambda p: p[2]),
    "min_height": (1.0, lambda p: p[2]),
}


@dataclass(frozen=True)
class Reach:
    """The envelope, in R_0: radii (m) are distances from z_0, heights (m) along z_0 from O_0."""

    max_radius: float
    min_radius: float
    max_height: float
    min_height: float


@dataclass(frozen=True)
class Section:
    """The vertical half-plane through z_0: each sample as (ρ, h) (m), and an outline of the cloud there: for
    each of ``WORKSPACE_SECTION_BINS`` height bands the outermost ρ going up, then the innermost coming down."""

    plane: str
    points: np.ndarray
    outline: np.ndarray


@dataclass(frozen=True)
class Workspace:
    """The sampled workspace of one point: ``points`` (m, 3) in world coordinates, ``manipulability`` (m,) the
    w = √det(J·Jᵀ) of the robot's default task at each sample, the envelope ``reach`` (refined) with the
    configuration reaching each figure (``extremes``), and the section through z_0 when asked."""

    point: str
    frame: int
    samples: int
    seed: int
    points: np.ndarray
    manipulability: np.ndarray
    reach: Reach
    extremes: dict[str, np.ndarray]
    sections: tuple[Section, ...] | None


def has_spherical_wrist(robot: Robot) -> bool:
    """Six joints whose last three are revolute axes meeting at O_5 (a_4 = a_5 = r_5 = 0, α_4, α_5 ∉ {0, π})."""
    if robot.dof != 6:
        return False
    j4, j5, j6 = robot.joints[3:]
    tol = 1e-9
    return (all(j.sigma == 0 for j in (j4, j5, j6)) and abs(j5.a) < tol and abs(j5.r) < tol and abs(j6.a) < tol
            and abs(np.sin(j5.alpha)) > 1e-6 and abs(np.sin(j6.alpha)) > 1e-6)


def point_frame(robot: Robot, point: str | int) -> int:
    """The frame index k whose origin is ``point``: n + 1 for "tool", 5 for "wrist", k itself for 0..n+1."""
    n = robot.dof
    if point == "tool":
        return n + 1
    if point == "wrist":
        if not has_spherical_wrist(robot):
            raise ModelInputError("point", f"{robot.name} ({robot.structure}) has no spherical wrist: 'wrist' is the "
                                           "centre O_5 of a 6-joint arm whose joints 4, 5, 6 are revolute axes meeting "
                                           "at a point (a_4 = a_5 = 0, r_5 = 0); give a frame index 0.."
                                           f"{n + 1} or 'tool' instead")
        return 5
    if isinstance(point, (int, np.integer)) and not isinstance(point, bool) and 0 <= int(point) <= n + 1:
        return int(point)
    raise ModelInputError("point", f"give 'tool', 'wrist' or a frame index 0..{n + 1} (the origin of R_k; "
                                   f"{n + 1} is the tool frame), got {point!r}")


def _chain(robot: Robot, k: int) -> Robot:
    """The robot cut at R_k: its tool pose is world → R_k (the whole robot for k = n + 1)."""
    if k == robot.dof + 1:
        return robot
    return robot.memo(f"workspace_chain_{k}",
                      lambda: Robot(robot.name, robot.joints[:k], robot.base, np.eye(4)))


def point_positions(robot: Robot, k: int, Q: np.ndarray) -> np.ndarray:
    """World coordinates (m, 3) of the origin of R_k (k = 0..n, n + 1 the tool) for each row of Q (m, n)."""
    if k == 0:
        return np.repeat(robot.base[None, :3, 3], Q.shape[0], axis=0)
    chain = _chain(robot, k)
    return engine.tool_poses(chain, np.ascontiguousarray(Q[:, :chain.dof]))[:, :3, 3]


def manipulabilities(robot: Robot, Q: np.ndarray) -> np.ndarray:
    """w = √det(J·Jᵀ) (m,) of the tool Jacobian's default-task rows at each row of Q (as ``manipulability``)."""
    rows = list(task_rows(None, robot))
    J = np.empty((Q.shape[0], len(rows), robot.dof))
    for i, q in enumerate(Q):
        J[i] = engine.tool_pose_and_jacobian(robot, q)[1][rows]
    if len(rows) > robot.dof:
        return np.zeros(Q.shape[0])
    return np.sqrt(np.abs(np.linalg.det(J @ J.transpose(0, 2, 1))))


def _refine(robot: Robot, k: int, Q: np.ndarray, local: np.ndarray, name: str) -> tuple[float, np.ndarray]:
    """The figure ``name`` (ρ² or h) refined from the best samples by L-BFGS-B within the joint limits, and
    the configuration reaching it; never worse than the best sample."""
    sign, value = _OBJECTIVES[name]
    base_inv = np.linalg.inv(robot.base)
    m = 0 if k == 0 else _chain(robot, k).dof        # only the joints before R_k move the point
    scores = sign * np.array([value(p) for p in local])
    order = np.argsort(scores)[:WORKSPACE_OPTIMIZER_STARTS]
    best_q, best = Q[order[0]].copy(), float(scores[order[0]])
    if m == 0:
        return sign * best, best_q
    chain = _chain(robot, k)
    bounds = list(zip(robot.q_lower[:m], robot.q_upper[:m]))

    def objective(x: np.ndarray) -> float:
        p = base_inv @ engine.tool_pose(chain, x)[:, 3]
        return float(sign * value(p))

    for i in order:
        res = minimize(objective, Q[i, :m], method="L-BFGS-B", bounds=bounds,
                       options={"maxiter": WORKSPACE_OPTIMIZER_ITERATIONS})
        x = np.clip(res.x, robot.q_lower[:m], robot.q_upper[:m])
        f = objective(x)
        if f < best:
            best, best_q = f, np.concatenate([x, Q[i, m:]])
    return sign * best, best_q


def _section(local: np.ndarray) -> Section:
    rho, h = np.hypot(local[:, 0], local[:, 1]), local[:, 2]
    points = np.column_stack([rho, h])
    lo, hi = float(h.min()), float(h.max())
    if hi - lo < 1e-12:
        outline = np.array([[rho.min(), lo], [rho.max(), lo]])
    else:
        band = np.minimum(((h - lo) / (hi - lo) * WORKSPACE_SECTION_BINS).astype(int), WORKSPACE_SECTION_BINS - 1)
        outer, inner = [], []
        for b in range(WORKSPACE_SECTION_BINS):
            sel = band == b
            if sel.any():
                hb = lo + (b + 0.5) * (hi - lo) / WORKSPACE_SECTION_BINS
                outer.append([rho[sel].max(), hb])
                inner.append([rho[sel].min(), hb])
        outline = np.array(outer + inner[::-1])
    return Section("radial", points, outline)


def workspace(robot: Robot, point: str | int = "tool", samples: int = DEFAULT_SAMPLES, seed: int = 0,
              section: bool = False) -> Workspace:
    """The workspace of ``point`` ("tool", "wrist" or a frame index k: the origin of R_k) from ``samples``
    configurations drawn uniformly within the joint limits, its envelope refined by optimisation.

    Examples:
        The planar 2R of chapters 3–9 (l_1 = 0.4 m, l_2 = 0.3 m, |q_i| ≤ π): its tool point sweeps the annulus
        |l_1 − l_2| ≤ ρ ≤ l_1 + l_2 in the plane z = 0, whatever the few samples say:

        >>> from server.models.presets import load_preset
        >>> ws = workspace(load_preset("planar_2r"), "tool", samples=50)
        >>> round(ws.reach.max_radius, 6), round(ws.reach.min_radius, 6), ws.reach.max_height
        (0.7, 0.1, 0.0)
        >>> bool(np.hypot(ws.points[:, 0], ws.points[:, 1]).max() < 0.7 - 1e-6)   # the cloud alone falls short
        True

        The TX2-60's wrist centre (datasheet of ch. 1: "rayon maxi entre axes 1 et 5", R.M = 600 mm): the stretched
        arm a_2 + r_4 = 0.6 m, beside the r_3 = 0.02 m offset, gives √(0.6² + 0.02²) = 0.6003 m:

        >>> round(workspace(load_preset("tx2_60"), "wrist", samples=500).reach.max_radius, 4)
        0.6003
    """
    k = point_frame(robot, point)
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or not (
            1 <= samples <= MAX_WORKSPACE_SAMPLES):
        raise ModelInputError("samples", f"give 1 to {MAX_WORKSPACE_SAMPLES} samples, got {samples!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ModelInputError("seed", f"the seed is an integer ≥ 0, got {seed!r}")
    rng = np.random.default_rng(int(seed))
    Q = rng.uniform(robot.q_lower, robot.q_upper, size=(int(samples), robot.dof))
    world = point_positions(robot, k, Q)
    base_inv = np.linalg.inv(robot.base)
    local = world @ base_inv[:3, :3].T + base_inv[:3, 3]
    figures, extremes = {}, {}
    for name in _OBJECTIVES:
        figures[name], extremes[name] = _refine(robot, k, Q, local, name)
    reach = Reach(max_radius=float(np.sqrt(max(figures["max_radius"], 0.0))),
                  min_radius=float(np.sqrt(max(figures["min_radius"], 0.0))),
                  max_height=float(figures["max_height"]), min_height=float(figures["min_height"]))
    name = point if isinstance(point, str) else str(k)
    return Workspace(name, k, int(samples), int(seed), world, manipulabilities(robot, Q), reach, extremes,
                     (_section(local),) if section else None)
