"""What the Trajectory panel computed and shows (``session.trajectory_view``; the UI tests read it)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import viser

if TYPE_CHECKING:
    from server.models.arm.trajectory_cartesian import CartesianSamples, TaskTrajectory
    from server.models.arm.trajectory_joint import TrajectorySamples
    from web.panels.trajectory.law import JointLaw
    from web.widgets import Plots


def format_values(values: Any) -> str:
    """Numbers as the text fields show them: "1, 2.5, -3"."""
    return ", ".join(f"{float(v):.6g}" for v in values)


@dataclass
class TrajectoryResult:
    """One computed trajectory: its law, the samples shown (t, q) and the tool points drawn (k, 3)."""

    kind: Literal["joint", "cartesian"]
    traj: JointLaw | TaskTrajectory
    t: np.ndarray
    q: np.ndarray
    points: np.ndarray
    samples: TrajectorySamples | CartesianSamples


@dataclass
class TrajectoryView:
    """What the panel shows (``session.trajectory_view``; the UI tests read it)."""

    result: TrajectoryResult | None = None
    t: float = 0.0                                   # s, the time shown
    stored: list[np.ndarray] = field(default_factory=list)
    path: viser.LineSegmentsHandle | None = None
    tool: viser.IcosphereHandle | None = None        # the marker on the path
    plots: Plots | None = None                       # the charts (their time cursor at ``t``)
