"""REST: /v1/symbolic/fk, /jacobian, /dynamics, /paul."""
from __future__ import annotations

import numpy as np
import pytest

from server.models.arm.geometric import forward
from server.models.core import limits
from server.models.presets import load_preset


def test_fk_answers_the_course_fields(client):
    r = client.post("/v1/symbolic/fk", json={"robot": "prrrrp", "symbols": ["a2", "a3", "r7"]})
    assert r.status_code == 200
    body = r.json()
    assert body["timed_out"] is False and body["complete"] is True
    assert {"transforms", "T", "intermediates", "X", "latex", "mathml", "algorithm"} <= set(body)
    assert [i["name"] for i in body["intermediates"] if i["kind"] == "D"] == [f"D{k}" for k in range(1, 9)]
    assert body["intermediates"][0]["expr"] == "c4*c5"
    assert body["X"]["y"] == "s2*(D7 + r7*s34)"
    assert body["T"][2][3] == "D8 + q1"
    assert body["mathml"]["T"][0].startswith("<math")
    assert "\\begin{document}" in body["latex"]
    namespace: dict = {}
    exec(body["algorithm"], namespace)
    q = [0.1, 0.5, -0.3, 0.8, 0.2, 0.1]
    T = forward(load_preset("prrrrp"), q).T
    np.testing.assert_allclose(namespace["mgd"](q)[:3], T[:3, 3], atol=1e-12)


def test_fk_inline_robot(client):
    robot = {"name": "RR", "joints": [{"sigma": 0}, {"sigma": 0, "a": 0.5}], "tool": {"xyz": [0.25, 0, 0]}}
    body = client.post("/v1/symbolic/fk", json={"robot": robot, "symbols": ["a1", "a2"]}).json()
    assert body["X"]["x"] == "a1*c1 + a2*c12"
    assert body["symbols"] == {"a1": 0.5, "a2": 0.25}


def test_jacobian_det_and_singularities(client):
    body = client.post("/v1/symbolic/jacobian", json={"robot": "planar_2r", "symbols": ["a1", "a2"]}).json()
    assert body["complete"] is True
    assert body["det"] in ("a1*a2*s2", "-a1*a2*s2")
    assert body["J"][0] == ["-(a1*s1 + a2*s12)", "-a2*s12"]
    sols = [s for c in body["singular_configurations"] for s in c["solutions"]]
    assert {"q2": "0"} in sols and {"q2": "pi"} in sols
    assert body["det_of"].startswith("det J_t")


def test_dynamics_small_robot_and_422_beyond_three_joints(client):
    body = client.post("/v1/symbolic/dynamics", json={"robot": "planar_2r"}).json()
    assert body["A"][0][1] == "0.09*c2 + 0.0453375"
    assert len(body["christoffel"]) == 2 and body["g"] == ["0", "0"]
    r = client.post("/v1/symbolic/dynamics", json={"robot": "puma560"})
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"][:2] == ["body", "robot"]


def test_paul_equations_typed(client):
    body = client.post("/v1/symbolic/paul", json={"robot": "rrprrr", "p": 1}).json()
    assert body["complete"] is True
    assert all({"lhs", "rhs", "type"} <= set(e) for e in body["equations"])
    assert {e["type"] for e in body["equations"]} >= {"1", "3"}
    r = client.post("/v1/symbolic/paul", json={"robot": "planar_2r", "p": 2})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"][:2] == ["body", "p"]


def test_bad_symbol_names_are_422_with_their_path(client):
    r = client.post("/v1/symbolic/fk", json={"robot": "planar_2r", "symbols": ["a1", "bogus"]})
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"] == ["body", "symbols", 1]
    assert client.post("/v1/symbolic/fk", json={"robot": "nope"}).status_code == 404


def test_over_bound_derivation_says_so_and_the_server_keeps_serving(client, monkeypatch):
    monkeypatch.setattr(limits, "SYMBOLIC_TIMEOUT_S", 2.0)
    r = client.post("/v1/symbolic/jacobian", json={"robot": "panda"})      # its 6×7 J alone takes sympy 6–24 s
    assert r.status_code == 200
    body = r.json()
    assert body["timed_out"] is True and body["complete"] is False and "2 s bound" in body["reason"]
    assert body.get("det") is None
    monkeypatch.setattr(limits, "SYMBOLIC_TIMEOUT_S", 20.0)   # the killed worker's replacement may still be importing
    ok = client.post("/v1/symbolic/fk", json={"robot": "planar_2r"})
    assert ok.status_code == 200 and ok.json()["complete"] is True
    assert client.get("/v1/robots").status_code == 200


@pytest.mark.parametrize("path, extra", [("fk", {}), ("jacobian", {}), ("paul", {"p": 1})])
def test_symbolic_joint_bound_refuses_before_work(client, path, extra):
    robot = {"name": "long", "joints": [{"sigma": 0, "a": 1, "alpha": 0.3}] * (limits.MAX_SYMBOLIC_JOINTS + 1)}
    r = client.post(f"/v1/symbolic/{path}", json={"robot": robot, **extra})   # 32 joints took 20 s of a worker
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"] == ["body", "robot"]
    assert r.elapsed.total_seconds() < 2.0
