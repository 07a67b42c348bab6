"""The contract itself: every operation declares its answer's schema, the check of tests/api/conftest.py refuses an
answer outside it, and every test of tests/api goes through that check."""
from __future__ import annotations

import re
from pathlib import Path
from types import SimpleNamespace
from typing import get_args

import httpx
import pytest
from fastapi.testclient import TestClient

from server.api.routers import rotations
from server.models.core.spatial import Orientation


def test_every_json_operation_declares_its_response_schema(app, contract):
    ops = [(method, route) for route in contract.operations(app) for method in sorted(route.methods)]
    assert len(ops) >= 27                     # every router's operations are listed, not only the app's own
    undeclared = [f"{method} {route.path}" for method, route in ops
                  if contract.answers_json(route, route.status_code or 200)
                  and contract.schema(route, route.status_code or 200) is None]
    assert undeclared == []
    others = [f"{method} {route.path}" for method, route in ops if not contract.answers_json(route, route.status_code or 200)]
    # XML and the HTML documentation pages, their media types declared instead
    assert others == ["GET /docs", "GET /docs/oauth2-redirect", "GET /redoc", "GET /v1/robots/{robot_id}/urdf"]


def test_an_answer_of_the_wrong_type_fails_the_check(app, contract, monkeypatch):
    monkeypatch.setattr(rotations, "convert", lambda *_: Orientation("rpy", [0.1, 0.2, 0.3], "no", ""))
    raw = TestClient(app).post(  # unchecked on purpose
        "/v1/rotations/convert", json={"from": "rpy", "value": [0.1, 0.2, 0.3], "to": "rpy"})
    assert raw.status_code == 200 and raw.json()["singular"] == "no"     # production serialises it unchecked
    with pytest.raises(contract.Error, match="outside its schema"):
        contract.check(app, raw)


def _answer(path: str, body: object, status: int = 200, method: str = "POST") -> httpx.Response:
    return httpx.Response(status, json=body, request=httpx.Request(method, f"http://testserver{path}"))


def test_an_undeclared_or_missing_field_fails_the_check(app, contract):
    good = {"value": [0.1, 0.2, 0.3], "singular": False, "note": ""}
    contract.check(app, _answer("/v1/rotations/convert", good))
    with pytest.raises(contract.Error, match="does not declare: .extra"):
        contract.check(app, _answer("/v1/rotations/convert", {**good, "extra": 1}))
    with pytest.raises(contract.Error, match="outside its schema"):
        contract.check(app, _answer("/v1/rotations/convert", {"value": [0.1, 0.2, 0.3], "singular": False}))
    with pytest.raises(contract.Error, match="does not declare: .wheels.0..extra"):
        wheel = {"position": [0.3, 0.0], "speed": 1.0, "angle": 0.0, "velocity": [1.0, 0.0], "spin_rate": None,
                 "slip": 0.0, "at_icr": False, "extra": "x"}
        contract.check(app, _answer("/v1/mobile/wheels", {"wheels": [wheel], "icr": None}))
    contract.check(app, _answer("/v1/rotations/convert", {"detail": "any"}, status=422))   # errors are not checked


def test_every_test_module_asks_through_the_checked_client():
    own = [path.name for path in Path(__file__).parent.glob("test_*.py")
           if path.name != Path(__file__).name and re.search(r"\bTestClient\(", path.read_text())]
    assert own == []


def test_the_schemas_choices_are_the_models_own():
    from server.api import schemas
    from server.models.arm import differential, dynamics, inverse_geometric, trajectory_joint
    from server.models.mobile import control
    pairs = [(schemas.Task, tuple(differential.TASKS)), (schemas.IKMethod, inverse_geometric.METHODS),
             (schemas.MDIMethod, differential.MDI_METHODS), (schemas.SecondaryObjective, differential.SECONDARY_OBJECTIVES),
             (schemas.Profile, trajectory_joint.PROFILES), (schemas.ControlKind, dynamics.CONTROL_KINDS),
             (schemas.Integrator, dynamics.INTEGRATORS), (schemas.MobileControllerKind, control.KINDS)]
    for literal, choices in pairs:
        assert get_args(literal) == tuple(choices)


def test_out_reads_the_schema_fields_off_the_result_and_only_those():
    from server.api.responses import out
    from server.api.routers.fk import FKResponse, OrientationOut
    orientation = Orientation("rpy", [0.1, 0.2, 0.3], False, "")
    assert out(OrientationOut, orientation) == {"representation": "rpy", "value": [0.1, 0.2, 0.3], "singular": False,
                                                "note": ""}
    with pytest.raises(TypeError, match="no field extra"):
        out(OrientationOut, orientation, extra=1)
    with pytest.raises(AttributeError, match="T_0n"):
        out(FKResponse, SimpleNamespace(T=[], frames=[], transforms=[]), position=[], orientation=orientation)
