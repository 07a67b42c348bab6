"""The architecture's boundaries: server.models stands alone (no FastAPI, viser, storage); its imports run one
way (core ← robot ← engine ← arm, mobile, symbolic) without a circle; web never imports server.api."""
import ast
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
            " or n.startswith(('server.api', 'server.storage'))]\n"
            "print(','.join(bad))\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_web_does_not_import_the_api():
    pattern = re.compile(r"^\s*(from|import)\s+server\.api\b", re.MULTILINE)
    offenders = [p for p in (ROOT / "web").rglob("*.py") if pattern.search(p.read_text())]
    assert offenders == []


MODELS = ROOT / "server" / "models"
#: Each layer of server.models and the layers it may import.
LAYERS = {"core": {"core"}, "robot": {"core", "robot"}, "engine": {"core", "robot", "engine"}}


def _model_imports() -> dict[str, set[str]]:
    """server.models module name → the server.models modules it imports (at any depth of the file)."""
    graph: dict[str, set[str]] = {}
    for path in MODELS.rglob("*.py"):
        name = ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
        deps = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("server.models"):
                deps.add(node.module)
                deps.update(f"{node.module}.{a.name}" for a in node.names)
            elif isinstance(node, ast.Import):
                deps.update(a.name for a in node.names if a.name.startswith("server.models"))
        graph[name] = deps
    return {k: {d for d in v if d in graph and d != k} for k, v in graph.items()}


def _layer(module: str) -> str:
    part = module.split(".")[2] if module.count(".") >= 2 else ""
    return part if part in LAYERS else "other"


def test_models_import_one_way():
    bad = [(m, d) for m, deps in _model_imports().items() if _layer(m) in LAYERS
           for d in deps if _layer(d) not in LAYERS[_layer(m)]]
    assert bad == []


def test_models_have_no_import_circle():
    graph = _model_imports()
    done: set[str] = set()

    def visit(module: str, path: tuple[str, ...]) -> None:
        if module in path:
            raise AssertionError("import circle: " + " → ".join(path[path.index(module):] + (module,)))
        if module in done:
            return
        for dep in graph[module]:
            if not module.startswith(dep + "."):          # a module importing its own package's __init__
                visit(dep, path + (module,))
        done.add(module)

    for module in graph:
        visit(module, ())
