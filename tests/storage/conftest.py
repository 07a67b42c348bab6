"""A real PostgreSQL server for the storage tests: started from Debian's binaries in a temporary directory
(``scripts/test`` installs the ``postgresql`` package where it is missing), on a Unix socket only."""
from __future__ import annotations

import glob
import os
import pwd
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

from server.storage.database import PostgresDatabase, SQLiteDatabase


def _pg_bin() -> Path | None:
    found = sorted(glob.glob("/usr/lib/postgresql/*/bin/initdb"))
    if found:
        return Path(found[-1]).parent
    initdb = shutil.which("initdb")
    return Path(initdb).parent if initdb else None


def _as_owner(cmd: list[str], user: str | None) -> list[str]:
    """PostgreSQL refuses to run as root: run it as ``user`` (the ``postgres`` account) then."""
    return ["runuser", "-u", user, "--", *cmd] if user else cmd


@pytest.fixture(scope="session")
def postgres_url():
    """postgresql:// URL of a fresh server, stopped at the end of the session."""
    bin_dir = _pg_bin()
    if bin_dir is None:
        pytest.fail("PostgreSQL is not installed: scripts/test installs Debian's postgresql package")
    user = None
    root = Path(tempfile.mkdtemp(prefix="robolab-pg-"))
    if os.geteuid() == 0:
        user = "postgres"
        entry = pwd.getpwnam(user)
        os.chown(root, entry.pw_uid, entry.pw_gid)
    data, sock = root / "data", root
    subprocess.run(_as_owner([str(bin_dir / "initdb"), "-D", str(data), "-U", "robolab", "-A", "trust"], user),
                   check=True, capture_output=True)
    port = 55432
    subprocess.run(_as_owner([str(bin_dir / "pg_ctl"), "-D", str(data), "-w", "-l", str(root / "log"), "-o",
                              f"-k {sock} -p {port} -c listen_addresses=''", "start"], user),
                   check=True, capture_output=True)
    try:
        yield f"postgresql://robolab@/postgres?host={sock}&port={port}"
    finally:
        subprocess.run(_as_owner([str(bin_dir / "pg_ctl"), "-D", str(data), "-m", "immediate", "stop"], user),
                       capture_output=True)
        shutil.rmtree(root, ignore_errors=True)


@pytest.fixture(params=["sqlite", "postgres"])
def database(request, tmp_path):
    """A factory of connections to one fresh database, SQLite or PostgreSQL: each call is a new connection,
    as a restarted process or a second process would open."""
    if request.param == "sqlite":
        return lambda: SQLiteDatabase(tmp_path / "robolab.sqlite3")
    url = request.getfixturevalue("postgres_url")
    db = PostgresDatabase(url)
    for table in ("exercise_answers", "exercises", "robots"):
        db.execute(f"DROP TABLE IF EXISTS {table}")
    db.close()
    return lambda: PostgresDatabase(url)
