"""Saved robots: durable, shared by every API process and the lab, each removable by its owner.

A saved robot gets an unguessable id (usable wherever a preset id is) and an owner token, returned once at
save and needed to delete it (only its SHA-256 is stored). A robot's description is bounded in size, and each
client (an address, or "lab") may save at most ``MAX_SAVES_PER_HOUR`` per hour: nobody's robots are evicted
to make room for someone else's. :func:`load_robot` answers a saved id or a preset id.
"""
from __future__ import annotations

import hashlib
import hmac
import json
import secrets
import threading
import time
from collections import OrderedDict
from dataclasses import dataclass, replace

from server.models.presets import UnknownRobotError, load_preset
from server.models.robot import Robot, robot_from_dict
from server.storage.database import Database, open_database

#: Largest JSON description of one saved robot (bytes); 32 joints with every field take ~12 kB.
MAX_ROBOT_BYTES = 64_000
#: Saves one client may make in an hour.
MAX_SAVES_PER_HOUR = 200
#: Saved robots kept parsed in one process (their compiled chains and pinocchio models with them).
CACHE_SIZE = 512
#: The prefix of every saved id (a preset id never has it).
ID_PREFIX = "saved-"

_SCHEMA = (
    "CREATE TABLE IF NOT EXISTS robots (id TEXT PRIMARY KEY, token_sha256 TEXT NOT NULL, client TEXT NOT NULL, "
    "created DOUBLE PRECISION NOT NULL, body TEXT NOT NULL)",
    "CREATE INDEX IF NOT EXISTS robots_by_client ON robots (client, created)",
)


class StorageError(Exception):
    """A save or delete the store refuses; ``reason`` is a sentence for a human."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


class RobotTooLarge(StorageError):
    """The robot's description is over MAX_ROBOT_BYTES."""


class QuotaExceeded(StorageError):
    """The client saved MAX_SAVES_PER_HOUR robots in the last hour."""


class NotOwner(StorageError):
    """The token is not the one returned when the robot was saved."""


@dataclass(frozen=True)
class SavedRobot:
    """A robot as saved: ``robot.id`` its id, ``token`` the owner's key to delete it (shown once)."""

    robot: Robot
    token: str


def _sha256(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


class RobotStore:
    """Saved robots in a :class:`~server.storage.database.Database`."""

    def __init__(self, db: Database) -> None:
        self.db = db
        for statement in _SCHEMA:
            db.execute(statement)
        self._cache: OrderedDict[str, Robot] = OrderedDict()
        self._lock = threading.Lock()

    def save(self, robot: Robot, client: str = "local") -> SavedRobot:
        """Save ``robot`` for ``client``; raises RobotTooLarge or QuotaExceeded."""
        description = {**robot.to_dict(), "description": robot.description}
        body = json.dumps(description, separators=(",", ":"))
        if len(body.encode()) > MAX_ROBOT_BYTES:
            raise RobotTooLarge(f"a saved robot's description is at most {MAX_ROBOT_BYTES} bytes of JSON, "
                                f"this one takes {len(body.encode())}")
        now = time.time()
        (recent,), = self.db.execute("SELECT COUNT(*) FROM robots WHERE client = ? AND created > ?",
                                     (client[:100], now - 3600.0))
        if recent >= MAX_SAVES_PER_HOUR:
            raise QuotaExceeded(f"at most {MAX_SAVES_PER_HOUR} robots may be saved per hour from one client; "
                                "try again later or delete robots you no longer need")
        robot_id, token = ID_PREFIX + secrets.token_hex(8), secrets.token_urlsafe(24)
        self.db.execute("INSERT INTO robots (id, token_sha256, client, created, body) VALUES (?, ?, ?, ?, ?)",
                        (robot_id, _sha256(token), client[:100], now, body))
        saved = replace(robot, id=robot_id, source="saved")
        self._remember(saved)
        return SavedRobot(saved, token)

    def load(self, robot_id: str) -> Robot:
        """The saved robot with that id; raises UnknownRobotError (also once it has been deleted)."""
        with self._lock:
            cached = self._cache.get(robot_id)
        if cached is not None:
            if self.db.execute("SELECT 1 FROM robots WHERE id = ?", (robot_id,)):
                return cached
            with self._lock:
                self._cache.pop(robot_id, None)
            raise UnknownRobotError(robot_id)
        rows = self.db.execute("SELECT body FROM robots WHERE id = ?", (robot_id,))
        if not rows:
            raise UnknownRobotError(robot_id)
        robot = robot_from_dict(json.loads(rows[0][0]), id=robot_id, source="saved")
        self._remember(robot)
        return robot

    def delete(self, robot_id: str, token: str) -> None:
        """Delete a saved robot; raises UnknownRobotError, or NotOwner when ``token`` is not its owner's."""
        rows = self.db.execute("SELECT token_sha256 FROM robots WHERE id = ?", (robot_id,))
        if not rows:
            raise UnknownRobotError(robot_id)
        if not hmac.compare_digest(rows[0][0], _sha256(token)):
            raise NotOwner("this token is not the one returned when the robot was saved")
        self.db.execute("DELETE FROM robots WHERE id = ?", (robot_id,))
        with self._lock:
            self._cache.pop(robot_id, None)

    def _remember(self, robot: Robot) -> None:
        with self._lock:
            self._cache[str(robot.id)] = robot
            self._cache.move_to_end(str(robot.id))
            while len(self._cache) > CACHE_SIZE:
                self._cache.popitem(last=False)


_DEFAULT: RobotStore | None = None
_DEFAULT_LOCK = threading.Lock()


def default_store() -> RobotStore:
    """The process's store, opened at first use from the environment (see ``server.storage.database``)."""
    global _DEFAULT
    with _DEFAULT_LOCK:
        if _DEFAULT is None:
            _DEFAULT = RobotStore(open_database())
        return _DEFAULT


def use_store(store: RobotStore | None) -> None:
    """Make ``store`` the process's store (None: reopen from the environment at next use)."""
    global _DEFAULT
    with _DEFAULT_LOCK:
        _DEFAULT = store


def is_saved_id(robot_id: str) -> bool:
    """Whether ``robot_id`` names a saved robot (kept in the database) rather than a preset (kept in memory)."""
    return robot_id.startswith(ID_PREFIX)


def load_robot(robot_id: str) -> Robot:
    """The saved robot or the preset with that id; raises UnknownRobotError."""
    if is_saved_id(robot_id):
        return default_store().load(robot_id)
    return load_preset(robot_id)


def save_robot(robot: Robot, client: str = "lab") -> Robot:
    """Save ``robot`` in the process's store (see :meth:`RobotStore.save`) and return it with its id; for a
    caller that keeps no owner token (the lab), else use ``default_store().save``."""
    return default_store().save(robot, client).robot


def delete_robot(robot_id: str, token: str) -> None:
    """Delete a saved robot from the process's store (see :meth:`RobotStore.delete`)."""
    default_store().delete(robot_id, token)
