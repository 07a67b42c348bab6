"""The lab's structure (issue 11): panels are built from small widgets, not giant closures.

- no function (or method) in web/ is over MAX_FUNCTION_LINES lines;
- no module of web/panels is over MAX_PANEL_MODULE_LINES lines;
- no panel imports another panel: shared things live in web/widgets.py (or another module outside web/panels).
  A panel is a module ``web/panels/<key>.py`` or a package ``web/panels/<key>/``; the registry
  ``web/panels/__init__.py`` imports them all, and a package's modules import each other.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

WEB = Path(__file__).resolve().parents[1] / "web"
PANELS = WEB / "panels"
MAX_FUNCTION_LINES = 80
MAX_PANEL_MODULE_LINES = 300


def _modules(root: Path) -> list[Path]:
    return sorted(root.rglob("*.py"))


def _panel_of(path: Path) -> str | None:
    """The panel key a module of web/panels belongs to (None for the registry web/panels/__init__.py)."""
    parts = path.relative_to(PANELS).parts
    if parts == ("__init__.py",):
        return None
    return parts[0].removesuffix(".py")


def long_functions(path: Path, limit: int = MAX_FUNCTION_LINES) -> list[str]:
    """"name (n lines)" of each function of ``path`` longer than ``limit`` lines (decorators excluded)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return [f"{node.name} ({node.end_lineno - node.lineno + 1} lines)" for node in ast.walk(tree)
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.end_lineno is not None
            and node.end_lineno - node.lineno + 1 > limit]


def imported_panels(path: Path) -> set[str]:
    """The panel keys a module imports (``web.panels.<key>`` or ``from web.panels import <key>``), its own excluded."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    keys = {p.name.removesuffix(".py") for p in PANELS.iterdir() if p.name != "__init__.py"
            and (p.suffix == ".py" or (p / "__init__.py").exists())}
    found: set[str] = set()
    for node in ast.walk(tree):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module is not None and node.level == 0:
            names = [node.module] + [f"{node.module}.{alias.name}" for alias in node.names]
        for name in names:
            parts = name.split(".")
            if parts[:2] == ["web", "panels"]:
                found |= {parts[2]} & keys if len(parts) > 2 else {"<the panel registry>"}
    return found - {_panel_of(path)}


@pytest.mark.parametrize("path", _modules(WEB), ids=lambda p: str(p.relative_to(WEB)))
def test_no_function_is_over_80_lines(path: Path) -> None:
    assert long_functions(path) == []


@pytest.mark.parametrize("path", _modules(PANELS), ids=lambda p: str(p.relative_to(WEB)))
def test_no_panel_module_is_over_300_lines(path: Path) -> None:
    lines = len(path.read_text(encoding="utf-8").splitlines())
    assert lines <= MAX_PANEL_MODULE_LINES, f"{path.name} has {lines} lines"


@pytest.mark.parametrize("path", [p for p in _modules(PANELS) if _panel_of(p) is not None],
                         ids=lambda p: str(p.relative_to(WEB)))
def test_no_panel_imports_another_panel(path: Path) -> None:
    assert imported_panels(path) == set()


def test_the_checks_catch_what_they_are_for(tmp_path: Path) -> None:
    long = tmp_path / "long.py"
    long.write_text("def f():\n" + "    x = 1\n" * 90)
    assert long_functions(long) == ["f (91 lines)"]
    assert long_functions(Path(__file__)) == []
