"""The database behind saved work: an embedded SQLite file by default, PostgreSQL when a URL is given.

    ROBOLAB_DATABASE_URL  postgresql://user:password@host:port/dbname — several machines share it
    ROBOLAB_DATA          the directory of the SQLite file ``robolab.sqlite3`` (default: the user's data
                          directory, ``$XDG_DATA_HOME/robolab`` or ``~/.local/share/robolab``); created on
                          first start. WAL journal, so that several API processes on one machine share it.

Both speak the same few statements, written with ``?`` placeholders (turned into ``%s`` for PostgreSQL).
"""
from __future__ import annotations

import os
import sqlite3
import threading
from pathlib import Path
from typing import Any, Protocol, Sequence

#: Seconds a writer waits for another process's transaction before giving up.
BUSY_TIMEOUT_S = 5.0


class Database(Protocol):
    """What the stores need of a database: one statement at a time, each in its own transaction."""

    def execute(self, sql: str, params: Sequence[Any] = ()) -> list[tuple[Any, ...]]: ...

    def close(self) -> None: ...


def default_data_dir() -> Path:
    """``ROBOLAB_DATA``, else the user's data directory for robolab."""
    if os.environ.get("ROBOLAB_DATA"):
        return Path(os.environ["ROBOLAB_DATA"])
    base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(base) / "robolab"


class SQLiteDatabase:
    """One SQLite file, one connection per thread (sqlite3 connections are not shared across threads)."""

    def __init__(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        self.path = path
        self._local = threading.local()
        self.execute("PRAGMA journal_mode=WAL")

    def _connection(self) -> sqlite3.Connection:
        conn = getattr(self._local, "conn", None)
        if conn is None:
            conn = sqlite3.connect(self.path, timeout=BUSY_TIMEOUT_S, isolation_level=None)
            conn.execute("PRAGMA synchronous=NORMAL")
            self._local.conn = conn
        return conn

    def execute(self, sql: str, params: Sequence[Any] = ()) -> list[tuple[Any, ...]]:
        return self._connection().execute(sql, tuple(params)).fetchall()

    def close(self) -> None:
        conn = getattr(self._local, "conn", None)
        if conn is not None:
            conn.close()
            self._local.conn = None


class PostgresDatabase:
    """A PostgreSQL server reached by URL (psycopg 3), one connection per thread, autocommit."""

    def __init__(self, url: str) -> None:
        import psycopg  # only where PostgreSQL is asked for

        self._connect = lambda: psycopg.connect(url, autocommit=True, connect_timeout=10)
        self._local = threading.local()
        self._connection().execute("SELECT 1")          # fail at start, not at the first save

    def _connection(self) -> Any:
        conn = getattr(self._local, "conn", None)
        if conn is None or conn.closed:
            conn = self._connect()
            self._local.conn = conn
        return conn

    def execute(self, sql: str, params: Sequence[Any] = ()) -> list[tuple[Any, ...]]:
        cur = self._connection().execute(sql.replace("?", "%s"), tuple(params))
        return cur.fetchall() if cur.description else []

    def close(self) -> None:
        conn = getattr(self._local, "conn", None)
        if conn is not None:
            conn.close()
            self._local.conn = None


def open_database(url: str | None = None, data_dir: Path | None = None) -> Database:
    """PostgreSQL at ``url`` (default ``ROBOLAB_DATABASE_URL``) if there is one, else the SQLite file in
    ``data_dir`` (default :func:`default_data_dir`)."""
    url = url if url is not None else os.environ.get("ROBOLAB_DATABASE_URL")
    if url:
        if not url.startswith(("postgresql://", "postgres://")):
            raise ValueError("ROBOLAB_DATABASE_URL must be a postgresql:// URL")
        return PostgresDatabase(url)
    return SQLiteDatabase((data_dir or default_data_dir()) / "robolab.sqlite3")
