"""Saved robots, by id, beside the presets: :func:`load_robot` answers either."""
from __future__ import annotations

import threading
import uuid
from collections import OrderedDict
from dataclasses import replace

from server.models.presets import UnknownRobotError, load_preset
from server.models.robot import Robot

_SAVED: "OrderedDict[str, Robot]" = OrderedDict()
_SAVED_LOCK = threading.Lock()
#: Saved robots kept in memory (the oldest is forgotten beyond this).
MAX_SAVED = 256


def load_robot(robot_id: str) -> Robot:
    """The saved robot or the preset with that id; raises UnknownRobotError."""
    with _SAVED_LOCK:
        if robot_id in _SAVED:
            return _SAVED[robot_id]
    return load_preset(robot_id)


def save_robot(robot: Robot) -> Robot:
    """Keep a robot under a new id ("saved-…"), usable wherever a preset id is; returns it with its id.
    Saved robots live in this process's memory, at most MAX_SAVED of them."""
    saved = replace(robot, id=f"saved-{uuid.uuid4().hex[:10]}")
    with _SAVED_LOCK:
        _SAVED[saved.id] = saved
        while len(_SAVED) > MAX_SAVED:
            _SAVED.popitem(last=False)
    return saved


__all__ = ["UnknownRobotError", "load_robot", "save_robot"]
