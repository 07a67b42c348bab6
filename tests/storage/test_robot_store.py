"""Saved robots: durable across restarts, shared by processes, bounded, removable by their owner only,
on SQLite and on a real PostgreSQL server."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from server.models.arm.geometric import tool_transform
from server.models.presets import UnknownRobotError, load_preset
from server.models.robot import robot_from_dict
from server.storage import NotOwner, QuotaExceeded, RobotStore, RobotTooLarge, robots
from server.storage.database import PostgresDatabase, SQLiteDatabase, open_database

ROOT = Path(__file__).resolve().parents[2]
RP = {"name": "RP", "joints": [{"sigma": 0, "a": 0, "alpha": 0, "r": 0.3, "theta": 0},
                               {"sigma": 1, "a": 0.2, "alpha": 1.5707963267948966, "r": 0, "theta": 0}],
      "tool": {"xyz": [0, 0, 0.05], "rpy": [0, 0, 0]}}


def test_a_saved_robot_survives_a_restart_and_computes_the_same(database):
    puma = load_preset("puma560")
    saved = RobotStore(database()).save(puma, client="10.0.0.1")
    assert saved.robot.id.startswith("saved-") and len(saved.token) >= 32
    again = RobotStore(database()).load(saved.robot.id)          # a new store: as after a restart
    assert again.name == "Puma 560" and again.dof == 6 and again.source == "saved"
    q = [0.1, -0.5, 0.4, 0.2, 0.3, -0.1]
    np.testing.assert_allclose(tool_transform(again, q), tool_transform(puma, q), atol=1e-12)
    np.testing.assert_allclose(again.joints[2].inertia, puma.joints[2].inertia)


def test_ids_are_unguessable_and_unknown_ids_refused(database):
    store = RobotStore(database())
    ids = {store.save(robot_from_dict(RP)).robot.id for _ in range(20)}
    assert len(ids) == 20 and all(len(i) == len("saved-") + 16 for i in ids)
    with pytest.raises(UnknownRobotError):
        store.load("saved-0000000000000000")


def test_only_the_owner_deletes_and_a_deleted_robot_is_gone_everywhere(database):
    first, second = RobotStore(database()), RobotStore(database())
    saved = first.save(robot_from_dict(RP))
    assert second.load(saved.robot.id).name == "RP"               # cached in the second store now
    with pytest.raises(NotOwner):
        second.delete(saved.robot.id, "not-the-token")
    first.delete(saved.robot.id, saved.token)
    with pytest.raises(UnknownRobotError):
        second.load(saved.robot.id)                                 # its cache does not outlive the row
    with pytest.raises(UnknownRobotError):
        first.delete(saved.robot.id, saved.token)


def test_size_bound_and_quota_refuse_without_evicting_anyone(database, monkeypatch):
    store = RobotStore(database())
    with pytest.raises(RobotTooLarge):
        store.save(robot_from_dict({**RP, "description": "x" * robots.MAX_ROBOT_BYTES}))
    monkeypatch.setattr(robots, "MAX_SAVES_PER_HOUR", 3)
    other = store.save(robot_from_dict(RP), client="teacher")
    kept = [store.save(robot_from_dict(RP), client="student") for _ in range(3)]
    with pytest.raises(QuotaExceeded):
        store.save(robot_from_dict(RP), client="student")
    assert store.save(robot_from_dict(RP), client="another student").robot.id
    for saved in [other, *kept]:
        assert store.load(saved.robot.id).name == "RP"


def test_two_processes_see_each_others_saves(tmp_path):
    store = RobotStore(SQLiteDatabase(tmp_path / "robolab.sqlite3"))
    mine = store.save(robot_from_dict(RP))
    code = ("import sys\nfrom pathlib import Path\nfrom server.storage import RobotStore\n"
            "from server.storage.database import SQLiteDatabase\nfrom server.models.presets import load_preset\n"
            "store = RobotStore(SQLiteDatabase(Path(sys.argv[1])))\n"
            "print(store.load(sys.argv[2]).name)\nprint(store.save(load_preset('planar_2r')).robot.id)\n")
    out = subprocess.run([sys.executable, "-c", code, str(tmp_path / "robolab.sqlite3"), mine.robot.id],
                         cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    assert out[0] == "RP"
    assert store.load(out[1]).dof == 2


def test_the_database_comes_from_the_environment(tmp_path, monkeypatch, postgres_url):
    monkeypatch.delenv("ROBOLAB_DATABASE_URL", raising=False)
    monkeypatch.setenv("ROBOLAB_DATA", str(tmp_path / "data"))
    db = open_database()
    assert isinstance(db, SQLiteDatabase) and db.path == tmp_path / "data" / "robolab.sqlite3"
    assert db.execute("PRAGMA journal_mode")[0][0] == "wal"
    monkeypatch.setenv("ROBOLAB_DATABASE_URL", postgres_url)
    assert isinstance(open_database(), PostgresDatabase)
    monkeypatch.setenv("ROBOLAB_DATABASE_URL", "mysql://nope")
    with pytest.raises(ValueError):
        open_database()
