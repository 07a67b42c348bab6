"""The derivations :func:`~server.models.symbolic.bounded.derive` can run: each a generator of answers
(:mod:`.answers`, plain data that pickles), the most complete last (imported by the worker processes)."""
from __future__ import annotations

from typing import Callable, Iterator, Sequence

from server.models.robot import Robot
from server.models.symbolic.answers import DynamicsAnswer, ForwardAnswer, JacobianAnswer, PaulAnswer
from server.models.symbolic.fk import forward_derivation
from server.models.symbolic.jacobian import add_determinant, jacobian_derivation
from server.models.symbolic.lagrange import dynamics_derivation
from server.models.symbolic.paul import paul_equations


def fk(robot: Robot, symbols: Sequence[str] = ()) -> Iterator[ForwardAnswer]:
    yield forward_derivation(robot, symbols).answer()


def jacobian(robot: Robot, symbols: Sequence[str] = ()) -> Iterator[JacobianAnswer]:
    d = jacobian_derivation(robot, symbols, determinant=False)
    yield d.answer()
    yield add_determinant(d, robot).answer()


def dynamics(robot: Robot, symbols: Sequence[str] = ()) -> Iterator[DynamicsAnswer]:
    yield dynamics_derivation(robot, symbols).answer()


def paul(robot: Robot, p: int, symbols: Sequence[str] = ()) -> Iterator[PaulAnswer]:
    yield paul_equations(robot, p, symbols).answer()


Answers = Iterator[ForwardAnswer] | Iterator[JacobianAnswer] | Iterator[DynamicsAnswer] | Iterator[PaulAnswer]
TASKS: dict[str, Callable[..., Answers]] = {"fk": fk, "jacobian": jacobian, "dynamics": dynamics, "paul": paul}
