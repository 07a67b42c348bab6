"""Reference paths on the ground for the controllers: line, circle, figure-eight, waypoints (polyline).

Every path is parametrised by its arc length s (m) and gives, at s, the point, the tangent heading ψ (rad)
and the signed curvature κ = dψ/ds (1/m, > 0 turning left). ``project`` finds the nearest point of the path
to a position; the signed lateral distance d is > 0 when the position is on the left of the path.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from server.models.core.errors import ModelInputError
from server.models.core.limits import MAX_WAYPOINTS
from server.models.mobile.kinematics import MAX_LENGTH, MIN_LENGTH, check_magnitude, check_positive, wrap_angle

#: Samples used to draw a path and to represent the figure-eight.
DRAW_SAMPLES = 400
#: Segments searched on each side of the previous projection before walking on (self-crossing paths).
SEARCH_SEGMENTS = 6
#: Consecutive points of a polyline closer than this (m) are merged.
DUPLICATE_DISTANCE = 1e-12


@dataclass(frozen=True)
class PathPoint:
    """A point of a path: position (m), tangent heading ψ (rad), curvature κ (1/m), arc length s (m)."""

    x: float
    y: float
    heading: float
    curvature: float
    s: float


@dataclass(frozen=True)
class Projection:
    """Nearest point of the path to a position, and the signed lateral distance d (m, > 0 on the left)."""

    point: PathPoint
    lateral: float


class Line:
    """Straight line through ``point`` with heading ψ (rad); s = 0 at ``point``."""

    closed = False

    def __init__(self, point: Sequence[float], heading: float) -> None:
        check_magnitude(point, "reference.point", "the line's point (m)", MAX_LENGTH)
        check_magnitude(heading, "reference.heading", "the line's heading (rad)", math.inf)
        self.p0 = np.asarray(point, dtype=float)
        self.heading = float(heading)
        self.t = np.array([math.cos(self.heading), math.sin(self.heading)])
        self.length = math.inf

    def at(self, s: float) -> PathPoint:
        x, y = self.p0 + s * self.t
        return PathPoint(x, y, self.heading, 0.0, s)

    def project(self, xy: Sequence[float], s_hint: float | None = None) -> Projection:
        d = np.asarray(xy, dtype=float) - self.p0
        s = float(d @ self.t)
        return Projection(self.at(s), float(self.t[0] * d[1] - self.t[1] * d[0]))

    def sample(self, around: Sequence[float] | None = None, half_length: float = 10.0) -> np.ndarray:
        s0 = 0.0 if around is None else self.project(around).point.s
        s = np.linspace(s0 - half_length, s0 + half_length, 2)
        return self.p0 + s[:, None] * self.t


class Circle:
    """Circle of centre c and radius R, run counter-clockwise (or clockwise); s = 0 at c + (R, 0)."""

    closed = True

    def __init__(self, center: Sequence[float], radius: float, clockwise: bool = False) -> None:
        check_positive(radius, "reference.radius", "the radius (m)", MIN_LENGTH, MAX_LENGTH)
        check_magnitude(center, "reference.center", "the centre (m)", MAX_LENGTH)
        self.c = np.asarray(center, dtype=float)
        self.R = float(radius)
        self.sign = -1.0 if clockwise else 1.0
        self.length = 2.0 * math.pi * self.R

    def at(self, s: float) -> PathPoint:
        s = s % self.length                     # one turn: the angle keeps its precision for any s
        a = self.sign * s / self.R
        return PathPoint(self.c[0] + self.R * math.cos(a), self.c[1] + self.R * math.sin(a),
                         a + self.sign * math.pi / 2, self.sign / self.R, s)

    def project(self, xy: Sequence[float], s_hint: float | None = None) -> Projection:
        d = np.asarray(xy, dtype=float) - self.c
        rho = math.hypot(d[0], d[1])
        a = math.atan2(d[1], d[0]) if rho > 0.0 else 0.0
        s = (self.sign * a * self.R) % self.length
        return Projection(self.at(s), self.sign * (self.R - rho))

    def sample(self, n: int = DRAW_SAMPLES) -> np.ndarray:
        a = np.linspace(0.0, 2.0 * math.pi, n + 1)
        return self.c + self.R * np.column_stack([np.cos(a), np.sin(a)])


class Polyline:
    """A path through points (m), optionally closed; heading and curvature per vertex (one value per given point,
    or the segments' headings and 0 curvature). Consecutive points closer than DUPLICATE_DISTANCE are merged; a
    closed path gets its first point appended (with its heading and curvature). Given s_hint, a projection walks
    from the previous one to the nearest local minimum, so a self-crossing path (figure-eight) is followed branch
    by branch. ``field`` names the input refused when fewer than two distinct points remain."""

    def __init__(self, points: np.ndarray, closed: bool = False,
                 headings: np.ndarray | None = None, curvatures: np.ndarray | None = None,
                 field: str = "reference.points") -> None:
        self.closed = closed
        P = np.asarray(points, dtype=float)
        check_magnitude(P, field, "the path's coordinates (m)", MAX_LENGTH)
        per_vertex = [None if a is None else np.asarray(a, dtype=float) for a in (headings, curvatures)]
        if any(a is not None and a.shape != (len(P),) for a in per_vertex):
            raise ValueError("headings and curvatures need one value per point")
        keep = np.concatenate([[True], np.hypot(*np.diff(P, axis=0).T) > DUPLICATE_DISTANCE])
        if closed and len(P) > 1 and np.hypot(*(P[-1] - P[0])) <= DUPLICATE_DISTANCE:
            keep[-1] = False                    # the last point repeats the first: closed again below
        P = P[keep]
        per_vertex = [None if a is None else a[keep] for a in per_vertex]
        if len(P) < 2:
            raise ModelInputError(field, "a path needs at least two distinct points")
        if closed:
            P = np.vstack([P, P[:1]])
            per_vertex = [None if a is None else np.append(a, a[0]) for a in per_vertex]
        headings, curvatures = per_vertex
        self.P = P
        self.seg = np.diff(P, axis=0)
        self.seg_len = np.hypot(self.seg[:, 0], self.seg[:, 1])
        self.s = np.concatenate([[0.0], np.cumsum(self.seg_len)])
        self.length = float(self.s[-1])
        if self.length < MIN_LENGTH:
            raise ModelInputError(field, f"the path is {self.length:g} m long, under {MIN_LENGTH:g} m (degenerate)")
        self.seg_heading = np.arctan2(self.seg[:, 1], self.seg[:, 0])
        self.headings = headings
        self.curvatures = curvatures
        # plain-float copies for ``at``, called a few times per simulation step
        self._P, self._seg, self._len, self._s = (self.P.tolist(), self.seg.tolist(), self.seg_len.tolist(),
                                                  self.s.tolist())
        self._seg_heading = self.seg_heading.tolist()
        self._headings = None if headings is None else headings.tolist()
        self._kappa = None if curvatures is None else curvatures.tolist()

    def _segment(self, s: float) -> int:
        return min(max(bisect.bisect_right(self._s, s) - 1, 0), len(self._seg) - 1)

    def _wrap(self, s: float) -> float:
        if self.closed:
            return s % self.length
        return min(max(s, 0.0), self.length)

    def at(self, s: float) -> PathPoint:
        s = self._wrap(s)
        i = self._segment(s)
        (px, py), (dx, dy), length = self._P[i], self._seg[i], self._len[i]
        u = (s - self._s[i]) / length
        if self._headings is not None:
            heading = self._headings[i] + u * wrap_angle(self._headings[i + 1] - self._headings[i])
        else:
            heading = self._seg_heading[i]
        kappa = 0.0 if self._kappa is None else (1 - u) * self._kappa[i] + u * self._kappa[i + 1]
        return PathPoint(px + u * dx, py + u * dy, heading, kappa, s)

    def _nearest(self, xy: np.ndarray, idx: np.ndarray) -> tuple[int, float, float]:
        """(segment, position u ∈ [0, 1] on it, distance) of the nearest point among segments ``idx``."""
        A, D = self.P[idx], self.seg[idx]
        u = np.clip(np.einsum("ij,ij->i", xy - A, D) / self.seg_len[idx] ** 2, 0.0, 1.0)
        dist = np.hypot(*(xy - A - u[:, None] * D).T)
        k = int(np.argmin(dist))
        return int(idx[k]), float(u[k]), float(dist[k])

    def project(self, xy: Sequence[float] | np.ndarray, s_hint: float | None = None) -> Projection:
        xy = np.asarray(xy, dtype=float)
        n = len(self.seg)
        if s_hint is None or n <= 2 * SEARCH_SEGMENTS:
            i, u, dist = self._nearest(xy, np.arange(n))
        else:                                   # walk from the previous projection to the local minimum
            centre = self._segment(self._wrap(s_hint))
            for _ in range(n // SEARCH_SEGMENTS + 1):
                window = np.arange(centre - SEARCH_SEGMENTS, centre + SEARCH_SEGMENTS + 1)
                window = window % n if self.closed else np.unique(np.clip(window, 0, n - 1))
                i, u, dist = self._nearest(xy, window)
                offset = (i - centre + n // 2) % n - n // 2 if self.closed else i - centre
                if abs(offset) < SEARCH_SEGMENTS or (not self.closed and i in (0, n - 1)):
                    break                       # a minimum inside the window (or at an end of the path)
                centre = i
        point = self.at(self.s[i] + u * self.seg_len[i])
        t = self.seg[i] / self.seg_len[i]
        rel = xy - (self.P[i] + u * self.seg[i])
        lateral = float(t[0] * rel[1] - t[1] * rel[0])
        if dist > 0 and abs(lateral) < dist * (1 - 1e-9):   # beyond an end or a corner: |d| with the side's sign
            lateral = math.copysign(dist, lateral if lateral != 0 else 1.0)
        return Projection(point, lateral)

    def sample(self) -> np.ndarray:
        return self.P


def figure_eight(center: Sequence[float], size: float, n: int = DRAW_SAMPLES) -> Polyline:
    """Lemniscate of Gerono x = a sin t, y = (a/2) sin 2t (a = ``size``/2, m), run from the centre heading +x+y.

    n samples (the closing one is the first again); |(ẋ, ẏ)| ≥ a, so for size ≥ MIN_LENGTH the samples are far
    more than DUPLICATE_DISTANCE apart."""
    check_positive(size, "reference.size", "the size (m)", MIN_LENGTH, MAX_LENGTH)
    check_magnitude(center, "reference.center", "the centre (m)", MAX_LENGTH)
    a = size / 2.0
    t = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
    dx, dy = a * np.cos(t), a * np.cos(2 * t)
    ddx, ddy = -a * np.sin(t), -2 * a * np.sin(2 * t)
    P = np.column_stack([center[0] + a * np.sin(t), center[1] + a * np.sin(2 * t) / 2])
    kappa = (dx * ddy - dy * ddx) / np.hypot(dx, dy) ** 3
    return Polyline(P, closed=True, headings=np.arctan2(dy, dx), curvatures=kappa, field="reference.size")


Path = Line | Circle | Polyline


def make_path(spec: dict) -> Path:
    """A path from its description: {"kind": "line", "point", "heading"} | {"kind": "circle", "center", "radius",
    "clockwise"} | {"kind": "figure_eight", "center", "size"} | {"kind": "waypoints", "points", "closed"}."""
    kind = spec.get("kind")
    if kind == "line":
        return Line(spec.get("point", (0.0, 0.0)), spec.get("heading", 0.0))
    if kind == "circle":
        return Circle(spec.get("center", (0.0, 0.0)), spec.get("radius", 1.0), bool(spec.get("clockwise", False)))
    if kind == "figure_eight":
        return figure_eight(spec.get("center", (0.0, 0.0)), spec.get("size", 4.0))
    if kind == "waypoints":
        points = np.asarray(spec.get("points", []), dtype=float)
        if points.ndim != 2 or points.shape[1] != 2 or len(points) < 2:
            raise ModelInputError("reference.points", "give at least two waypoints [x, y] (m)")
        if len(points) > MAX_WAYPOINTS:
            raise ModelInputError("reference.points", f"at most {MAX_WAYPOINTS} waypoints")
        return Polyline(points, closed=bool(spec.get("closed", False)))
    raise ModelInputError("reference.kind", f"unknown path {kind!r}: use line, circle, figure_eight or waypoints")


def sample_path(path: Path, around: Sequence[float] | None = None) -> np.ndarray:
    """Points (m, k×2) to draw the path (a line is drawn ±10 m around the projection of ``around``)."""
    return path.sample(around) if isinstance(path, Line) else path.sample()
