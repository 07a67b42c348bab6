"""The DHM table of a :class:`~server.models.robot.Robot` written with sympy (ch. 3).

Every cell is an exact number (a multiple of π/12 for angles where it is one, otherwise the decimal
the table holds, as a rational) unless the user names it as a symbol. Names follow the course:

============  =========================================================  =================
name          cell                                                       unit
============  =========================================================  =================
``a{i-1}``    a_{i-1} of row i (``joints[i-1].a``), e.g. ``a2`` is row 3  m
``alpha{i-1}`` α_{i-1} of row i (``joints[i-1].alpha``)                  rad
``r{i}``      r_i of row i (``joints[i-1].r``; for a prismatic joint      m
              r_i = r{i} + q_i)
``theta{i}``  θ_i of row i (``joints[i-1].theta``; for a revolute joint   rad
              θ_i = theta{i} + q_i)
``a{n}``      x of the tool point O_{n+1} in R_n (``tool`` translation x)  m
``r{n+1}``    z of the tool point O_{n+1} in R_n (``tool`` translation z)  m
``m{i}``      mass of body i                                             kg
``cx{i}`` …   centre of mass of body i in R_i (``cx``, ``cy``, ``cz``)    m
``Ixx{i}`` …  inertia of body i about its centre of mass, R_i axes        kg·m²
              (``Ixx Iyy Izz Ixy Ixz Iyz``)
``g``         magnitude of gravity (direction kept)                       m/s²
============  =========================================================  =================

Indices are 1-based as in the course; q_i is the variable of joint i (σ_i = 0: θ_i = θ_i^0 + q_i,
σ_i = 1: r_i = r_i^0 + q_i).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Sequence

import numpy as np
import sympy as sp

from server.models.core.errors import ModelInputError
from server.models.robot import Robot
from server.models.symbolic.notation import Notation

_INERTIA = ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz")
_INERTIA_CELLS = {"Ixx": (0, 0), "Iyy": (1, 1), "Izz": (2, 2), "Ixy": (0, 1), "Ixz": (0, 2), "Iyz": (1, 2)}
_NAME = re.compile(r"^(alpha|theta|a|r|m|cx|cy|cz|Ixx|Iyy|Izz|Ixy|Ixz|Iyz)(\d+)$|^g$")


def exact(value: float, angle: bool = False) -> sp.Expr:
    """A table number as an exact sympy number: k·π/12 for an angle close to one, else the decimal."""
    value = float(value)
    if angle:
        k = round(value / (math.pi / 12))
        if abs(value - k * math.pi / 12) < 1e-9:
            return sp.pi * sp.Rational(k, 12)
    if abs(value - round(value)) < 1e-12:
        return sp.Integer(round(value))
    return sp.Rational(repr(value))


def _cos_sin(angle: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    return sp.cos(angle), sp.sin(angle)


@dataclass
class SymbolicRobot:
    """The symbolic DHM table: per row, cos/sin of θ_i and α_{i-1}, a_{i-1}, r_i in course notation."""

    robot: Robot
    notation: Notation
    parameters: dict[sp.Symbol, float]          # named symbol → the robot's numeric value
    transforms: list[sp.Matrix]                 # T_{i-1,i}(q_i), 4×4
    tool: sp.Matrix                             # T_{n,n+1}
    base_rotation: np.ndarray                   # world → R_0 rotation (numeric)
    inertial: list[tuple[sp.Expr, sp.Matrix, sp.Matrix] | None]  # (m_i, com in R_i, I_i) per body
    gravity: sp.Expr                             # g magnitude (symbol or number)

    @property
    def q(self) -> tuple[sp.Symbol, ...]:
        return self.notation.q

    def values(self) -> dict[str, float]:
        """The numeric value of every named parameter, by name (for lambdified checks, defaults)."""
        return {str(s): v for s, v in self.parameters.items()}


def dhm_matrix(ct: sp.Expr, st: sp.Expr, ca: sp.Expr, sa: sp.Expr, a: sp.Expr, r: sp.Expr) -> sp.Matrix:
    """T_{i-1,i} = Rot(x, α_{i-1})·Trans(x, a_{i-1})·Rot(z, θ_i)·Trans(z, r_i), from cos/sin of θ_i, α_{i-1}."""
    return sp.Matrix([
        [ct, -st, 0, a],
        [ca * st, ca * ct, -sa, -r * sa],
        [sa * st, sa * ct, ca, r * ca],
        [0, 0, 0, 1],
    ])


def inverse_transform(T: sp.Matrix) -> sp.Matrix:
    """T⁻¹ = [Rᵀ, −Rᵀ·p; 0, 1]."""
    R, p = T[:3, :3].T, T[:3, 3]
    out = sp.eye(4)
    out[:3, :3] = R
    out[:3, 3] = -R * p
    return out


def frames(table: "SymbolicRobot") -> list[sp.Matrix]:
    """T_{0,i}, i = 1…n: the running product of the table's transforms, regrouped at every step."""
    out, T = [], sp.eye(4)
    for Ti in table.transforms:
        T = (T * Ti).applyfunc(table.notation.regroup)
        out.append(T)
    return out


def point_columns(frames: Sequence[sp.Matrix], joints: Sequence, point: sp.Matrix, n: int | None = None) -> sp.Matrix:
    """The 6×n geometric Jacobian [v; ω] of ``point``: column j from frame j (z_j, O_j) and joint j,
    revolute [z_j × (point − O_j); z_j], prismatic [z_j; 0]; columns past ``len(frames)`` are zero."""
    J = sp.zeros(6, len(frames) if n is None else n)
    for j, (F, joint) in enumerate(zip(frames, joints)):
        z = F[:3, 2]
        if joint.is_prismatic:
            J[:3, j] = z
        else:
            J[:3, j] = z.cross(point - F[:3, 3])
            J[3:, j] = z
    return J


def _check_names(robot: Robot, names: Sequence[str]) -> None:
    n = robot.dof
    for k, name in enumerate(names):
        where = f"symbols[{k}]"
        m = _NAME.match(name) if isinstance(name, str) else None
        if m is None:
            raise ModelInputError(where, f"{name!r} is not a table name (a2, alpha1, r3, theta4, m1, cx1, Izz2, g …)")
        if name == "g":
            continue
        kind, idx = m.group(1), int(m.group(2))
        ok = {"a": 0 <= idx <= n, "alpha": 0 <= idx <= n - 1, "r": 1 <= idx <= n + 1,
              "theta": 1 <= idx <= n}.get(kind, 1 <= idx <= n)
        if not ok:
            raise ModelInputError(where, f"{name!r} names no cell of this {n}-joint table")


def symbolic_robot(robot: Robot, names: Sequence[str] = ()) -> SymbolicRobot:
    """The DHM table of ``robot`` in sympy, with the cells listed in ``names`` as symbols."""
    names = list(dict.fromkeys(names))
    _check_names(robot, names)
    n = robot.dof
    notation = Notation(n)
    parameters: dict[sp.Symbol, float] = {}

    def cell(name: str, value: float, angle: bool = False) -> sp.Expr:
        if name in names:
            symbol = sp.Symbol(name, real=True)
            parameters[symbol] = float(value)
            return symbol
        return exact(value, angle)

    transforms = []
    for i, joint in enumerate(robot.joints, start=1):
        q = notation.q[i - 1]
        a = cell(f"a{i - 1}", joint.a)
        alpha = cell(f"alpha{i - 1}", joint.alpha, angle=True)
        r = cell(f"r{i}", joint.r)
        theta0 = cell(f"theta{i}", joint.theta, angle=True)
        ca, sa = _cos_sin(alpha)
        if joint.is_prismatic:
            ct, st = _cos_sin(theta0)
            r = r + q
        else:
            c0, s0 = _cos_sin(theta0)
            ci, si = notation.cos(i), notation.sin(i)
            ct, st = ci * c0 - si * s0, si * c0 + ci * s0
        transforms.append(dhm_matrix(ct, st, ca, sa, a, r))

    tool = sp.Matrix(4, 4, lambda r_, c_: _tool_cell(robot.tool, r_, c_))
    if f"a{n}" in names:
        tool[0, 3] = cell(f"a{n}", robot.tool[0, 3])
    if f"r{n + 1}" in names:
        tool[2, 3] = cell(f"r{n + 1}", robot.tool[2, 3])

    inertial: list[tuple[sp.Expr, sp.Matrix, sp.Matrix] | None] = []
    for i, joint in enumerate(robot.joints, start=1):
        if not joint.has_inertia and not any(_names_inertia_of(x, i) for x in names):
            inertial.append(None)
            continue
        mass = cell(f"m{i}", joint.mass or 0.0)
        com_values = joint.com if joint.com is not None else np.zeros(3)
        com = sp.Matrix([cell(f"c{ax}{i}", com_values[k]) for k, ax in enumerate("xyz")])
        inertia_values = joint.inertia if joint.inertia is not None else np.zeros((3, 3))
        inertia = sp.zeros(3, 3)
        for key, (r_, c_) in _INERTIA_CELLS.items():
            inertia[r_, c_] = inertia[c_, r_] = cell(f"{key}{i}", inertia_values[r_, c_])
        inertial.append((mass, com, inertia))

    gravity = cell("g", 9.81)
    return SymbolicRobot(robot, notation, parameters, transforms, tool, np.asarray(robot.base)[:3, :3],
                         inertial, gravity)


def _names_inertia_of(name: str, body: int) -> bool:
    """``name`` is one of the inertial parameters of body ``body`` (m{i}, cx{i} … Iyz{i})."""
    match = _NAME.match(name)
    return match is not None and match.group(2) == str(body) and match.group(1) in ("m", "cx", "cy", "cz", *_INERTIA)


def _tool_cell(T: np.ndarray, row: int, col: int) -> sp.Expr:
    """One cell of the tool transform: rotation entries exact when they are cos/sin of k·π/12."""
    value = float(T[row, col])
    if col < 3 and row < 3:
        for candidate in (0, 1, -1, sp.Rational(1, 2), -sp.Rational(1, 2), sp.sqrt(2) / 2, -sp.sqrt(2) / 2,
                          sp.sqrt(3) / 2, -sp.sqrt(3) / 2):
            if abs(value - float(candidate)) < 1e-9:
                return sp.sympify(candidate)
    return exact(value)
