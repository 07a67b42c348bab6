"""The derivations :func:`~server.models.symbolic.bounded.run_bounded` can run: each a generator of
JSON-ready answers, the most complete last (imported by the worker processes)."""
from __future__ import annotations

from typing import Callable, Iterator, Sequence

from server.models.robot import Robot
from server.models.symbolic.fk import forward_derivation
from server.models.symbolic.jacobian import add_determinant, jacobian_derivation
from server.models.symbolic.lagrange import dynamics_derivation
from server.models.symbolic.paul import paul_equations


def fk(robot: Robot, symbols: Sequence[str] = ()) -> Iterator[dict]:
    yield forward_derivation(robot, symbols).to_dict()


def jacobian(robot: Robot, symbols: Sequence[str] = ()) -> Iterator[dict]:
    d = jacobian_derivation(robot, symbols, determinant=False)
    yield d.to_dict()
    yield add_determinant(d, robot).to_dict()


def dynamics(robot: Robot, symbols: Sequence[str] = ()) -> Iterator[dict]:
    yield dynamics_derivation(robot, symbols).to_dict()


def paul(robot: Robot, p: int, symbols: Sequence[str] = ()) -> Iterator[dict]:
    yield paul_equations(robot, p, symbols).to_dict()


TASKS: dict[str, Callable[..., Iterator[dict]]] = {"fk": fk, "jacobian": jacobian, "dynamics": dynamics,
                                                   "paul": paul}
