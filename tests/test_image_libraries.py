"""The Docker image has every system library the lab loads: import every module of server/ (and viser,
psycopg), list the shared libraries mapped from /lib or /usr/lib, and check each against
docker/image-libraries.txt — in the slim base image, or installed by the Dockerfile's apt-get line."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

LOADED = """
import importlib, pkgutil, server, viser, psycopg.pq
for info in pkgutil.walk_packages(server.__path__, "server."):
    importlib.import_module(info.name)
from server.models.warmup import compile_kernels
print("\\n".join(sorted({line.split()[-1] for line in open("/proc/self/maps") if ".so" in line})))
"""


def _soname(path: str) -> str:
    """/usr/lib/x86_64-linux-gnu/libgomp.so.1.0.0 → libgomp.so.1 (the name up to its major version)."""
    name = Path(path).name
    match = re.match(r"(.+?\.so(?:\.\d+)?)", name)
    return match.group(1) if match else name


def _known() -> dict[str, tuple[str, str]]:
    rows = [line.split() for line in (ROOT / "docker" / "image-libraries.txt").read_text().splitlines()
            if line.strip() and not line.startswith("#")]
    return {soname: (package, where) for soname, package, where in rows}


def _dockerfile_packages() -> set[str]:
    text = (ROOT / "Dockerfile").read_text()
    packages: set[str] = set()
    for command in re.findall(r"apt-get install ([^&\n]+)", text):
        packages.update(word for word in command.split() if not word.startswith("-"))
    return packages


def test_every_loaded_system_library_is_in_the_image():
    out = subprocess.run([sys.executable, "-c", LOADED], cwd=ROOT, capture_output=True, text=True, check=True)
    system = {_soname(p) for p in out.stdout.split() if p.startswith(("/lib/", "/usr/lib/"))}
    known = _known()
    assert "libgomp.so.1" in system                     # pinocchio's OpenMP: the library the image lacked
    assert sorted(system - set(known)) == [], "add these libraries to docker/image-libraries.txt"
    installed = _dockerfile_packages()
    missing = sorted({package for soname, (package, where) in known.items()
                      if soname in system and where == "dockerfile" and package not in installed})
    assert missing == [], f"the Dockerfile must apt-get install {missing}"
