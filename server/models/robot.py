"""The robot description: a serial chain of joints in the course's DHM convention.

Each joint i carries one row of the modified Denavit-Hartenberg table (Khalil-Kleinfinger):
``T_{i-1,i} = Rot(x, α_{i-1})·Trans(x, a_{i-1})·Rot(z, θ_i)·Trans(z, r_i)`` with σ_i = 0 for a revolute
joint (q_i adds to θ_i) and σ_i = 1 for a prismatic one (q_i adds to r_i). Body i carries frame R_i; its
optional inertial parameters are the mass, the centre of mass in R_i and the inertia about the centre of
mass in R_i axes. The robot adds a base transform (world → R_0) and a tool transform (R_n → R_{n+1}).

This module is the description alone and its JSON form (:func:`robot_from_dict`, :meth:`Robot.to_dict`).
Robots also come from the presets of ``robots/`` (:mod:`server.models.presets`) and from a URDF serial chain
(:mod:`server.models.urdf`); both build on this module, which imports neither.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from server.models.core.errors import ModelInputError
from server.models.core.limits import MAX_JOINTS, MAX_MAGNITUDE
from server.models.core.spatial import placement_to_transform, transform_to_placement

#: Defaults where a joint states no limit: (revolute, prismatic).
DEFAULT_Q_RANGE = (math.pi, 1.0)          # |q| ≤ π rad or 1 m
DEFAULT_QD_MAX = (2.0, 0.5)               # rad/s, m/s
DEFAULT_QDD_MAX = (5.0, 1.0)              # rad/s², m/s²


@dataclass(frozen=True, eq=False)
class Joint:
    """One DHM row plus the joint's limits and the inertial parameters of body i (SI units)."""

    sigma: int
    a: float = 0.0
    alpha: float = 0.0
    r: float = 0.0
    theta: float = 0.0
    q_min: float | None = None
    q_max: float | None = None
    qd_max: float | None = None
    qdd_max: float | None = None
    mass: float | None = None
    com: np.ndarray | None = None
    inertia: np.ndarray | None = None
    fv: float = 0.0
    fs: float = 0.0
    name: str = ""

    @property
    def is_prismatic(self) -> bool:
        return self.sigma == 1

    @property
    def has_inertia(self) -> bool:
        return self.mass is not None and self.com is not None and self.inertia is not None


@dataclass(frozen=True, eq=False)
class Visual:
    """A mesh drawn on a body: ``body`` 0 is the base (fixed to R_0), ``body`` i carries R_i;
    ``origin`` is R_body → mesh frame, ``mesh`` an absolute file path."""

    body: int
    mesh: str
    origin: np.ndarray
    scale: np.ndarray = field(default_factory=lambda: np.ones(3))
    rgba: tuple[float, float, float, float] | None = None


@dataclass(frozen=True, eq=False)
class Robot:
    """A serial robot: DHM joints, base (world → R_0) and tool (R_n → R_{n+1}) transforms."""

    name: str
    joints: tuple[Joint, ...]
    base: np.ndarray = field(default_factory=lambda: np.eye(4))
    tool: np.ndarray = field(default_factory=lambda: np.eye(4))
    id: str | None = None
    source: str = "inline"
    description: str = ""
    visuals: tuple[Visual, ...] = ()

    @property
    def dof(self) -> int:
        return len(self.joints)

    def memo(self, name: str, build: Callable[[], Any]) -> Any:
        """A value derived once from this (immutable) robot and kept on it, e.g. its pinocchio model or its
        closed-form family: ``build()`` runs on the first call only (a race builds twice, one value wins)."""
        key = "_" + name
        try:
            return self.__dict__[key]
        except KeyError:
            return self.__dict__.setdefault(key, build())

    def kept(self, name: str, default: Any = None) -> Any:
        """The value :meth:`memo` keeps under ``name``, or ``default`` before it is built: one dict read, for
        the per-call paths where memo's closure and call cost a fraction of the model itself."""
        return self.__dict__.get("_" + name, default)

    def __getstate__(self) -> dict[str, Any]:
        """Pickle the description only, not the values kept by :meth:`memo`."""
        return {k: v for k, v in self.__dict__.items() if not k.startswith("_")}

    @property
    def structure(self) -> str:
        """The joint types, e.g. "RRPRRR"."""
        return "".join("P" if j.is_prismatic else "R" for j in self.joints)

    @cached_property
    def sigma(self) -> np.ndarray:
        """σ_i per joint (0 revolute, 1 prismatic)."""
        return np.array([j.sigma for j in self.joints], dtype=int)

    @cached_property
    def dhm(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The DHM table as arrays over the joints: (a_{i-1}, α_{i-1}, r_i, θ_i), constant parts."""
        a, alpha, r, theta = (np.array([getattr(j, k) for j in self.joints], dtype=float)
                              for k in ("a", "alpha", "r", "theta"))
        return a, alpha, r, theta

    @cached_property
    def q_shape(self) -> tuple[int]:
        """(n,): the shape of a configuration q."""
        return (len(self.joints),)

    @cached_property
    def q_lower(self) -> np.ndarray:
        """Lower joint limits (rad or m); −π / −1 m where the joint states none."""
        return np.array([j.q_min if j.q_min is not None else -DEFAULT_Q_RANGE[j.sigma] for j in self.joints])

    @cached_property
    def q_upper(self) -> np.ndarray:
        """Upper joint limits (rad or m); π / 1 m where the joint states none."""
        return np.array([j.q_max if j.q_max is not None else DEFAULT_Q_RANGE[j.sigma] for j in self.joints])

    @cached_property
    def qd_max(self) -> np.ndarray:
        """Speed limits K_v (rad/s or m/s)."""
        return np.array([j.qd_max if j.qd_max is not None else DEFAULT_QD_MAX[j.sigma] for j in self.joints])

    @cached_property
    def qdd_max(self) -> np.ndarray:
        """Acceleration limits K_a (rad/s² or m/s²)."""
        return np.array([j.qdd_max if j.qdd_max is not None else DEFAULT_QDD_MAX[j.sigma] for j in self.joints])

    @property
    def missing_inertia(self) -> list[int]:
        """Indices (0-based) of the joints whose body has no inertial parameters."""
        return [i for i, j in enumerate(self.joints) if not j.has_inertia]

    def q_home(self) -> np.ndarray:
        """A configuration inside the limits: 0 where allowed, else the middle of the range."""
        zero_ok = (self.q_lower <= 0.0) & (self.q_upper >= 0.0)
        return np.where(zero_ok, 0.0, (self.q_lower + self.q_upper) / 2.0)

    def with_joints(self, joints: Sequence[Joint]) -> "Robot":
        """A copy with another joint list (an edited DHM table); the meshes of a URDF no longer apply."""
        return Robot(self.name, tuple(joints), self.base, self.tool, None, "inline", self.description)

    def to_dict(self) -> dict[str, Any]:
        """The JSON description of DESIGN.md (inline form, accepted back by :func:`robot_from_dict`)."""
        joints = []
        for j in self.joints:
            row: dict[str, Any] = {"name": j.name, "sigma": j.sigma, "a": j.a, "alpha": j.alpha,
                                   "r": j.r, "theta": j.theta}
            for key in ("q_min", "q_max", "qd_max", "qdd_max", "mass"):
                if getattr(j, key) is not None:
                    row[key] = getattr(j, key)
            if j.com is not None:
                row["com"] = j.com.tolist()
            if j.inertia is not None:
                row["inertia"] = j.inertia.tolist()
            if j.fv or j.fs:
                row["fv"], row["fs"] = j.fv, j.fs
            joints.append(row)
        out: dict[str, Any] = {"name": self.name, "joints": joints}
        for key, T in (("base", self.base), ("tool", self.tool)):
            xyz, rpy = transform_to_placement(T)
            out[key] = {"xyz": xyz.tolist(), "rpy": rpy.tolist()}
        return out


# --- validation ---------------------------------------------------------------------------------

def _finite(value: Any, field_name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ModelInputError(field_name, f"expected a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ModelInputError(field_name, "must be a finite number")
    if abs(value) > MAX_MAGNITUDE:
        raise ModelInputError(field_name, f"must be within ±{MAX_MAGNITUDE:g} (SI units)")
    return value


def _vector(value: Any, size: int, field_name: str) -> np.ndarray:
    if not isinstance(value, (list, tuple, np.ndarray)) or len(value) != size:
        raise ModelInputError(field_name, f"expected {size} numbers")
    return np.array([_finite(v, f"{field_name}[{k}]") for k, v in enumerate(value)])


def _inertia(value: Any, field_name: str) -> np.ndarray:
    if not isinstance(value, (list, tuple, np.ndarray)) or len(value) != 3:
        raise ModelInputError(field_name, "expected a 3×3 matrix")
    inertia = np.array([_vector(row, 3, f"{field_name}[{k}]") for k, row in enumerate(value)])
    if np.abs(inertia - inertia.T).max() > 1e-9 * max(1.0, np.abs(inertia).max()):
        raise ModelInputError(field_name, "the inertia matrix must be symmetric")
    if np.linalg.eigvalsh(inertia).min() < -1e-12 * max(1.0, np.abs(inertia).max()):
        raise ModelInputError(field_name, "the inertia matrix must be positive semi-definite")
    return inertia


def _placement(value: Any, field_name: str) -> np.ndarray:
    if value is None:
        return np.eye(4)
    if not isinstance(value, Mapping) or set(value) - {"xyz", "rpy"}:
        raise ModelInputError(field_name, 'expected {"xyz": [x, y, z], "rpy": [roll, pitch, yaw]}')
    xyz = _vector(value.get("xyz", [0.0, 0.0, 0.0]), 3, f"{field_name}.xyz")
    rpy = _vector(value.get("rpy", [0.0, 0.0, 0.0]), 3, f"{field_name}.rpy")
    return placement_to_transform(xyz, rpy)


_JOINT_KEYS = {"name", "sigma", "a", "alpha", "r", "theta", "q_min", "q_max", "qd_max", "qdd_max",
               "mass", "com", "inertia", "fv", "fs"}


def joint_from_dict(d: Mapping[str, Any], field_name: str = "joint") -> Joint:
    """Validate one DHM row (finite numbers, σ ∈ {0, 1}, q_min < q_max, positive limits, PSD inertia)."""
    if not isinstance(d, Mapping):
        raise ModelInputError(field_name, "expected an object")
    unknown = set(d) - _JOINT_KEYS
    if unknown:
        raise ModelInputError(f"{field_name}.{sorted(unknown)[0]}", "unknown field")
    sigma = d.get("sigma")
    if sigma not in (0, 1) or isinstance(sigma, bool):
        raise ModelInputError(f"{field_name}.sigma", f"σ must be 0 (revolute) or 1 (prismatic), got {sigma!r}")
    values = {k: _finite(d.get(k, 0.0), f"{field_name}.{k}") for k in ("a", "alpha", "r", "theta")}
    optional = {k: (None if d.get(k) is None else _finite(d[k], f"{field_name}.{k}"))
                for k in ("q_min", "q_max", "qd_max", "qdd_max", "mass")}
    q_min, q_max = optional["q_min"], optional["q_max"]
    if q_min is not None and q_max is not None and q_min >= q_max:
        raise ModelInputError(f"{field_name}.q_min", "q_min must be smaller than q_max")
    for key in ("qd_max", "qdd_max"):
        limit = optional[key]
        if limit is not None and limit <= 0:
            raise ModelInputError(f"{field_name}.{key}", "must be positive")
    mass = optional["mass"]
    if mass is not None and mass < 0:
        raise ModelInputError(f"{field_name}.mass", "must be non-negative")
    friction = {k: _finite(d.get(k, 0.0), f"{field_name}.{k}") for k in ("fv", "fs")}
    for key, value in friction.items():
        if value < 0:
            raise ModelInputError(f"{field_name}.{key}", "must be non-negative")
    com = None if d.get("com") is None else _vector(d["com"], 3, f"{field_name}.com")
    inertia = None if d.get("inertia") is None else _inertia(d["inertia"], f"{field_name}.inertia")
    name = d.get("name") or ""
    if not isinstance(name, str) or len(name) > 64:
        raise ModelInputError(f"{field_name}.name", "a name is a string of at most 64 characters")
    return Joint(sigma=int(sigma), **values, q_min=q_min, q_max=q_max, qd_max=optional["qd_max"],
                 qdd_max=optional["qdd_max"], mass=mass, com=com, inertia=inertia, **friction, name=name)


def robot_from_dict(d: Mapping[str, Any], *, id: str | None = None, source: str = "inline") -> Robot:
    """Validate a JSON robot description (DESIGN.md) → Robot; raises ModelInputError naming the field.

    Examples:
        The RRP robot of chapter 3 as its DHM table (σ_i, a_{i-1}, α_{i-1}, r_i, θ_i): two revolute joints on
        parallel z axes, r_1 = 0.129 m, a_1 = 0.120 m, then a prismatic joint along z with a_2 = 0.130 m and
        q_3 ∈ [−0.15, 0] m (its URDF's limits):

        >>> robot = robot_from_dict({"name": "RRP", "joints": [
        ...     {"sigma": 0, "r": 0.129},
        ...     {"sigma": 0, "a": 0.120},
        ...     {"sigma": 1, "a": 0.130, "q_min": -0.15, "q_max": 0.0}]})
        >>> robot.structure, robot.dof, [j.name for j in robot.joints]
        ('RRP', 3, ['q1', 'q2', 'q3'])
        >>> a, alpha, r, theta = robot.dhm
        >>> a.tolist(), r.tolist(), robot.q_lower[2].item(), robot.q_upper[2].item()
        ([0.0, 0.12, 0.13], [0.129, 0.0, 0.0], -0.15, 0.0)

        A σ other than 0 (R) or 1 (P) is refused, naming the field:

        >>> robot_from_dict({"joints": [{"sigma": 2}]})
        Traceback (most recent call last):
        ...
        server.models.core.errors.ModelInputError: joints[0].sigma: σ must be 0 (revolute) or 1 (prismatic), got 2
    """
    if not isinstance(d, Mapping):
        raise ModelInputError("", "a robot is an object with a 'joints' list")
    joints = d.get("joints")
    if not isinstance(joints, (list, tuple)) or not 1 <= len(joints) <= MAX_JOINTS:
        raise ModelInputError("joints", f"a robot has 1 to {MAX_JOINTS} joints")
    name = d.get("name", "robot")
    if not isinstance(name, str) or len(name) > 64:
        raise ModelInputError("name", "a name is a string of at most 64 characters")
    parsed = tuple(joint_from_dict(j, f"joints[{i}]") for i, j in enumerate(joints))
    parsed = tuple(j if j.name else replace(j, name=f"q{i + 1}") for i, j in enumerate(parsed))
    return Robot(
        name=name,
        joints=parsed,
        base=_placement(d.get("base"), "base"),
        tool=_placement(d.get("tool"), "tool"),
        id=id,
        source=source,
        description=str(d.get("description", "")),
    )
