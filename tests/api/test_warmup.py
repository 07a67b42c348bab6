"""The API app loads its compiled kernels before it serves, whatever launches it (a start-up hook of the app)."""
from __future__ import annotations

from server.api import app as app_module
from tests.api.conftest import ContractClient


def _start(monkeypatch, skip: str | None) -> list[str]:
    events: list[str] = []
    monkeypatch.setattr(app_module, "compile_kernels", lambda: events.append("compiled") or 0.0)
    if skip is None:
        monkeypatch.delenv(app_module.SKIP_WARMUP_VARIABLE, raising=False)
    else:
        monkeypatch.setenv(app_module.SKIP_WARMUP_VARIABLE, skip)
    with ContractClient(app_module.create_app()) as client:
        events.append("serving")
        assert client.get("/health").status_code == 200
    return events


def test_kernels_are_compiled_before_the_first_request(monkeypatch):
    assert _start(monkeypatch, None) == ["compiled", "serving"]
    assert _start(monkeypatch, "0") == ["compiled", "serving"]


def test_the_tests_can_skip_it(monkeypatch):
    assert _start(monkeypatch, "1") == ["serving"]
