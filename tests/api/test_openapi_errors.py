"""/docs declares the errors the service's bounds answer (server/api/operations.py, ``error_responses``): a 503 with
Retry-After on every operation of an admission family, a 413 on every operation with a body, a 404 where an id
names nothing; and what the middlewares and routes really answer is what is declared."""
from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import jsonschema
import pytest

from server.api.admission import RETRY_AFTER_S, Admission, default_families
from server.api.limits import MAX_BODY_BYTES

#: Operations the admission families serve (server/api/admission.py), written out (others may join them).
ADMITTED = {"POST /v1/symbolic/fk", "POST /v1/symbolic/jacobian", "POST /v1/symbolic/dynamics",
            "POST /v1/symbolic/paul", "POST /v1/dynamics/simulate", "POST /v1/mobile/simulate", "POST /v1/fk/batch",
            "POST /v1/trajectories/joint", "POST /v1/trajectories/cartesian", "POST /v1/workspace", "POST /v1/ik"}


@pytest.fixture(scope="module")
def openapi(client) -> dict[str, Any]:
    return client.get("/openapi.json").json()


def _operations(openapi: dict[str, Any]) -> dict[str, dict[str, Any]]:
    return {f"{method.upper()} {path}": op for path, ops in openapi["paths"].items() for method, op in ops.items()}


def _declared_body(openapi: dict[str, Any], op: dict[str, Any], status: int) -> dict[str, Any]:
    """The declared JSON schema of ``status``'s body, with the document's components to resolve its refs."""
    schema = op["responses"][str(status)]["content"]["application/json"]["schema"]
    return {**schema, "components": openapi["components"]}


def test_every_admitted_operation_declares_its_503_with_retry_after(openapi):
    ops = _operations(openapi)
    with_503 = {name for name, op in ops.items() if "503" in op["responses"]}
    served = {name for name in ops if any(f.serves(name.split(" ", 1)[1]) for f in default_families())}
    assert with_503 == served and ADMITTED <= with_503
    assert not with_503 & {"GET /health", "POST /v1/fk", "POST /v1/jacobian", "POST /v1/rotations/convert"}
    families = {f.name: f.limit for f in default_families()}
    for name in with_503:
        declared = ops[name]["responses"]["503"]
        assert declared["headers"]["Retry-After"]["required"] is True
        assert declared["headers"]["Retry-After"]["schema"]["type"] == "integer"
        assert declared["headers"]["Retry-After"]["example"] == RETRY_AFTER_S
        assert declared["content"]["application/json"]["schema"]["required"] == ["detail"]
    assert (f"already runs {families['symbolic']} requests of the symbolic family"
            in ops["POST /v1/symbolic/fk"]["responses"]["503"]["description"])
    assert "of the batch family" in ops["POST /v1/workspace"]["responses"]["503"]["description"]


def test_every_operation_with_a_body_declares_the_body_bound(openapi):
    ops = _operations(openapi)
    with_body = {name for name, op in ops.items() if "requestBody" in op}
    assert len(with_body) >= 26
    missing = sorted(name for name in with_body
                     if f"over {MAX_BODY_BYTES} bytes" not in ops[name]["responses"].get("413", {}).get("description", ""))
    assert missing == []
    # a bound of the route's own is kept beside it, once, however many apps were built
    saved = ops["POST /v1/robots"]["responses"]["413"]["description"]
    assert saved.startswith("the robot's description is over the store's size bound; or ")
    assert saved.count(str(MAX_BODY_BYTES)) == 1
    assert "413" not in ops["GET /v1/robots/{robot_id}"]["responses"]


def test_404_is_declared_where_an_id_may_name_nothing(openapi):
    ops = _operations(openapi)
    with_404 = {name for name, op in ops.items() if "404" in op["responses"]}
    no_robot = {"GET /health", "GET /v1/robots", "POST /v1/robots", "POST /v1/robots/urdf",
                "POST /v1/rotations/convert", "POST /v1/mobile/kinematics", "POST /v1/mobile/simulate",
                "POST /v1/mobile/controllability", "POST /v1/mobile/wheels"}
    assert with_404 == set(ops) - no_robot
    assert "names no preset nor saved robot" in ops["POST /v1/fk"]["responses"]["404"]["description"]
    assert ops["GET /v1/exercises/{exercise_id}"]["responses"]["404"]["description"] == "no exercise has it"


def test_every_declared_error_has_a_body_schema(openapi):
    bare = [f"{name} {code}" for name, op in _operations(openapi).items() for code, entry in op["responses"].items()
            if code[0] in "45" and "application/json" not in entry.get("content", {})]
    assert bare == []
    # the URDF upload reads its body itself: its 422 is declared too
    urdf = _operations(openapi)["POST /v1/robots/urdf"]["responses"]["422"]
    assert urdf["content"]["application/json"]["schema"] == {"$ref": "#/components/schemas/HTTPValidationError"}


@contextmanager
def _full(app: Any, family: str) -> Iterator[None]:
    """The app's own admission middleware with ``family`` at its limit, as if that many requests ran."""
    node = app.middleware_stack
    while node is not None and not isinstance(node, Admission):
        node = getattr(node, "app", None)
    assert isinstance(node, Admission)
    full = next(f for f in node.families if f.name == family)
    full.running += full.limit
    try:
        yield
    finally:
        full.running -= full.limit


@pytest.mark.parametrize("path, family, body", [
    ("/v1/symbolic/fk", "symbolic", {"robot": "planar_2r"}),
    ("/v1/fk/batch", "batch", {"robot": "planar_2r", "q": [[0.0, 0.0]]}),
    ("/v1/dynamics/simulate", "simulation", {"robot": "planar_2r", "q0": [0.0, 0.0], "qd0": [0.0, 0.0],
                                             "duration": 0.1, "dt": 0.001, "control": {"kind": "zero"}}),
    ("/v1/ik", "ik", {"robot": "planar_2r", "target": {"position": [0.5, 0.2, 0.0]}, "task": "planar"}),
])
def test_a_real_503_is_what_is_declared(app, client, openapi, path, family, body):
    client.get("/health")                                   # the middleware stack is built
    with _full(app, family):
        refused = client.post(path, json=body)
    assert refused.status_code == 503
    declared = _operations(openapi)[f"POST {path}"]["responses"]["503"]
    assert refused.headers["retry-after"] == str(RETRY_AFTER_S)
    jsonschema.validate(int(refused.headers["retry-after"]), declared["headers"]["Retry-After"]["schema"])
    jsonschema.validate(refused.json(), _declared_body(openapi, _operations(openapi)[f"POST {path}"], 503))
    assert f"busy with {next(f.limit for f in default_families() if f.name == family)} {family} requests" in \
        refused.json()["detail"]
    assert client.post(path, json=body).status_code == 200  # the slots are given back


def test_a_real_413_and_404_are_what_is_declared(client, openapi):
    ops = _operations(openapi)
    too_large = client.post("/v1/fk", content=b" " * (MAX_BODY_BYTES + 1), headers={"content-type": "application/json"})
    assert too_large.status_code == 413
    jsonschema.validate(too_large.json(), _declared_body(openapi, ops["POST /v1/fk"], 413))
    assert too_large.json() == {"detail": f"request body over {MAX_BODY_BYTES} bytes"}
    unknown = client.post("/v1/fk", json={"robot": "no_such_robot", "q": [0.0, 0.0]})
    assert unknown.status_code == 404
    jsonschema.validate(unknown.json(), _declared_body(openapi, ops["POST /v1/fk"], 404))
    missing = client.get("/v1/robots/no_such_robot")
    assert missing.status_code == 404
    jsonschema.validate(missing.json(), _declared_body(openapi, ops["GET /v1/robots/{robot_id}"], 404))
