"""The robot presets of ``robots/`` (data only): DHM tables in YAML, or a URDF with meshes.

A preset's numbers may be written as arithmetic on ``pi`` ("-pi/2"), evaluated here and nowhere else.
Each preset is loaded once and kept (robots are immutable).
"""
from __future__ import annotations

import ast
import math
import operator
from dataclasses import replace
from pathlib import Path
from typing import Any, Callable

import yaml

from server.models.robot import Robot, robot_from_dict
from server.models.urdf import resolve_package_path, robot_from_urdf_file

#: Directory of the presets (data only).
PRESETS_DIR = Path(__file__).resolve().parents[2] / "robots"


class UnknownRobotError(KeyError):
    """No robot has that id."""

    def __str__(self) -> str:
        return f"unknown robot {self.args[0]!r}"


_OPS: dict[type[ast.AST], Callable[..., float]] = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
        ast.USub: operator.neg, ast.UAdd: operator.pos}


def _preset_number(text: str) -> float:
    """Evaluate a preset's arithmetic on numbers and ``pi`` (e.g. "-pi/2", "0.4318"), nothing else."""
    def ev(node: ast.AST) -> float:
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
            return float(node.value)
        if isinstance(node, ast.Name) and node.id == "pi":
            return math.pi
        if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
            return _OPS[type(node.op)](ev(node.left), ev(node.right))
        if isinstance(node, ast.UnaryOp) and type(node.op) in _OPS:
            return _OPS[type(node.op)](ev(node.operand))
        raise ValueError(f"not a preset number: {text!r}")
    return ev(ast.parse(text, mode="eval").body)


def _preset_values(value: Any) -> Any:
    if isinstance(value, str):
        return _preset_number(value)
    if isinstance(value, list):
        return [_preset_values(v) for v in value]
    if isinstance(value, dict):
        return {k: (v if k in ("name", "description") else _preset_values(v)) for k, v in value.items()}
    return value


def _preset_files() -> dict[str, Path]:
    return {p.stem: p for p in sorted(PRESETS_DIR.glob("*.yaml"))}


def _load_preset(preset_id: str) -> Robot:
    data = yaml.safe_load(_preset_files()[preset_id].read_text())
    if "urdf" in data:
        robot = robot_from_urdf_file(resolve_package_path(data["urdf"]), tool_link=data.get("tool_link"))
        return replace(robot, id=preset_id, source="urdf", name=data.get("name", robot.name),
                       description=data.get("description", ""))
    body = {k: v for k, v in data.items() if k not in ("name", "description", "joints")}
    joints = [{k: (v if k == "name" else _preset_values(v)) for k, v in row.items()} for row in data["joints"]]
    clean = {"name": data.get("name", preset_id), "joints": joints, **_preset_values(body),
             "description": data.get("description", "")}
    return robot_from_dict(clean, id=preset_id, source="preset")


_CACHE: dict[str, Robot] = {}


def preset_ids() -> list[str]:
    """The ids of the presets, sorted."""
    return list(_preset_files())


def load_preset(preset_id: str) -> Robot:
    """The preset with that id; raises UnknownRobotError.

    Examples:
        The PRRRRP robot of chapter 3: its DHM table gives the course's T_{2,3} (α_2 = π/2, a_2) and
        T_{4,5} (α_4 = π/2), a_3 between the parallel axes z_3 and z_4, and q_1, q_6 prismatic:

        >>> robot = load_preset("prrrrp")
        >>> robot.structure, robot.sigma.tolist()
        ('PRRRRP', [1, 0, 0, 0, 0, 1])
        >>> a, alpha, r, theta = robot.dhm
        >>> a.tolist(), [round(x / math.pi, 4) for x in alpha.tolist()]  # a_{i-1} in m, α_{i-1} in units of π
        ([0.0, 0.0, 0.3, 0.25, 0.0, 0.0], [0.0, 0.0, 0.5, 0.0, 0.5, 0.0])
        >>> robot.tool[:3, 3].tolist()                            # O_7 at r_7 = 0.1 m on z_6
        [0.0, 0.0, 0.1]
        >>> try:
        ...     load_preset("prrrp")
        ... except UnknownRobotError as exc:
        ...     print(exc)
        unknown robot 'prrrp'
    """
    if preset_id not in _CACHE:
        if preset_id not in _preset_files():
            raise UnknownRobotError(preset_id)
        _CACHE[preset_id] = _load_preset(preset_id)
    return _CACHE[preset_id]


def list_presets() -> list[dict[str, Any]]:
    """One summary per preset: {id, name, dof, joints: "RRPRRR", source, description}."""
    out = []
    for preset_id in _preset_files():
        robot = load_preset(preset_id)
        out.append({"id": preset_id, "name": robot.name, "dof": robot.dof, "joints": robot.structure,
                    "source": robot.source, "description": robot.description})
    return out
