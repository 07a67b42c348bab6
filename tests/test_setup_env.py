"""`scripts/setup-env` runs pip only when something changed: pyproject.toml, or an extra not installed yet.

The script runs in a copy of its directory layout with a stand-in ``.venv/bin/python`` that records pip's calls
(and runs the real interpreter for everything else), so the test takes well under a second and leaves the
project's own virtualenv alone.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture()
def tree(tmp_path: Path) -> Path:
    (tmp_path / "scripts").mkdir()
    shutil.copy2(ROOT / "scripts" / "setup-env", tmp_path / "scripts" / "setup-env")
    (tmp_path / "pyproject.toml").write_text('[project]\nname = "demo"\nversion = "1"\n')
    python = tmp_path / ".venv" / "bin" / "python"
    python.parent.mkdir(parents=True)
    python.write_text(f'#!/usr/bin/env bash\nif [ "$1" = "-m" ] && [ "$2" = "pip" ]; then\n'
                      f'  echo "${{@:3}}" >> "{tmp_path}/pip-calls"; exit 0\nfi\nexec "{sys.executable}" "$@"\n')
    python.chmod(0o755)
    return tmp_path


def setup_env(tree: Path, *extras: str, **env: str) -> tuple[str, list[str]]:
    """Run the script; (its output, the pip installs of the project it made: their last argument)."""
    calls = tree / "pip-calls"
    calls.unlink(missing_ok=True)
    done = subprocess.run([str(tree / "scripts" / "setup-env"), *extras], capture_output=True, text=True,
                          timeout=30, env={**os.environ, **env}, check=True)
    installs = [line.split()[-1] for line in calls.read_text().splitlines() if "-e" in line.split()] \
        if calls.exists() else []
    return done.stdout, installs


def test_the_second_run_skips_pip_and_says_so(tree):
    out, installs = setup_env(tree)
    assert installs == ["."] and "installing" in out
    start = time.monotonic()
    out, installs = setup_env(tree)
    assert installs == [] and "skipping pip" in out
    assert time.monotonic() - start < 5.0


def test_a_changed_pyproject_installs_again(tree):
    setup_env(tree)
    (tree / "pyproject.toml").write_text('[project]\nname = "demo"\nversion = "2"\n')
    assert setup_env(tree)[1] == ["."]
    assert setup_env(tree)[1] == []


def test_an_extra_not_installed_yet_installs_and_fewer_extras_do_not(tree):
    setup_env(tree)
    assert setup_env(tree, "test")[1] == [".[test]"]
    assert setup_env(tree, "test")[1] == []
    assert setup_env(tree)[1] == []                      # no extra asked: covered by any install
    assert setup_env(tree, "test,bench")[1] == [".[test,bench]"]
    assert setup_env(tree, "bench")[1] == []


def test_a_failed_install_is_not_recorded(tree):
    python = tree / ".venv" / "bin" / "python"
    python.write_text(python.read_text().replace("exit 0", "exit 1"))
    with pytest.raises(subprocess.CalledProcessError):
        setup_env(tree)
    assert not (tree / ".venv" / ".robolab-installed").exists()


def test_force_installs_whatever_the_stamp_says(tree):
    setup_env(tree)
    assert setup_env(tree, FORCE="1")[1] == ["."]
