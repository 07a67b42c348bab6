"""The symbolic worker process (started by :mod:`server.models.symbolic.bounded`): reads
(task, robot, kwargs) requests from one pipe, answers on the other, one derivation at a time.
Usage: ``python -m server.models.symbolic.worker <request fd> <answer fd>``."""
from __future__ import annotations

import os
import sys
from multiprocessing.connection import Connection

from server.models.core import limits
from server.models.core.errors import ModelInputError
from server.models.symbolic.tasks import TASKS


def serve(requests: Connection, answers: Connection) -> None:
    while True:
        try:
            task, robot, kwargs = requests.recv()
        except EOFError:          # the parent is gone
            return
        try:
            for answer in TASKS[task](robot, **kwargs):
                answers.send(("partial", answer))
            answers.send(("done", None))
        except ModelInputError as exc:
            answers.send(("input", (exc.field, exc.reason)))
        except Exception as exc:  # sympy gave up: a stated answer, not a crash
            answers.send(("failed", f"{type(exc).__name__}: {exc}"))


if __name__ == "__main__":
    os.nice(limits.WORKER_NICENESS)
    serve(Connection(int(sys.argv[1]), writable=False), Connection(int(sys.argv[2]), readable=False))
