"""The architecture's boundaries: server.models stands alone; web never imports server.api."""
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_models_import_neither_fastapi_nor_viser():
    code = ("import sys, pkgutil, importlib, server.models as m\n"
            "for info in pkgutil.walk_packages(m.__path__, 'server.models.'):\n"
            "    importlib.import_module(info.name)\n"
            "bad = [n for n in sys.modules if n.split('.')[0] in ('fastapi', 'starlette', 'viser', 'web')"
            " or n.startswith('server.api')]\n"
            "print(','.join(bad))\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_web_does_not_import_the_api():
    pattern = re.compile(r"^\s*(from|import)\s+server\.api\b", re.MULTILINE)
    offenders = [p for p in (ROOT / "web").rglob("*.py") if pattern.search(p.read_text())]
    assert offenders == []
