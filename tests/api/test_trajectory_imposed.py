"""REST: an imposed t_f and joint-space via points on POST /v1/trajectories/joint."""
from __future__ import annotations

import math

import numpy as np
import pytest


def _joint(client, **body):
    return client.post("/v1/trajectories/joint", json=body)


def test_imposed_tf_trapezoid(client):
    r = _joint(client, q0=[0.0], qf=[4.0], kv=2.0, ka=2.0, tf=4.0, dt=0.01)
    assert r.status_code == 200, r.text
    body = r.json()
    V = 4.0 - 2.0 * math.sqrt(2.0)                      # V² − K_a t_f V + K_a D = 0, smaller root
    assert body["tf"] == 4.0 and body["tf_min"] == pytest.approx(3.0) and body["case"] == "imposed"
    assert body["tau"] == pytest.approx(V / 2.0) and body["via_times"] == []
    assert np.abs(np.array(body["qd"])).max() == pytest.approx(V, rel=1e-6)


def test_imposed_tf_too_short_is_refused_with_the_minimum(client):
    r = _joint(client, q0=[0.0, 0.0], qf=[1.0, 4.0], kv=[1.0, 2.0], ka=[2.0, 2.0], profile="cubic", tf=1.0)
    assert r.status_code == 422
    detail = r.json()["detail"][0]
    assert detail["loc"] == ["body", "tf"] and "minimum time" in detail["msg"] and "axis 2" in detail["msg"]


def test_via_points_with_a_robot(client):
    via = [[0.6, 0.2], [1.0, 1.4]]
    r = _joint(client, robot="planar_2r", q0=[0.0, 0.0], via=via, qf=[0.2, 1.6], dt=0.001)
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["profile"] == "cubic" and body["case"] == "via" and len(body["via_times"]) == 2
    t, q, qd = (np.array(body[k]) for k in ("t", "q", "qd"))
    for point, when in zip(via, body["via_times"]):
        i = int(np.argmin(np.abs(t - when)))
        np.testing.assert_allclose(q[i], point, atol=3.0 * 1e-3)       # within one step at K_v = 3 rad/s
    assert np.all(np.abs(qd).max(axis=0) <= 3.0 + 1e-9)               # the preset's K_v
    np.testing.assert_allclose(np.gradient(q, t, axis=0)[1:-1], qd[1:-1], atol=1e-2)


def test_via_points_refuse_another_profile(client):
    r = _joint(client, q0=[0.0], via=[[1.0]], qf=[0.0], kv=1.0, ka=1.0, profile="trapezoid")
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "profile"]


def test_documented(client):
    schema = client.get("/openapi.json").json()["components"]["schemas"]["JointTrajectoryIn"]
    assert {"tf", "via"} <= set(schema["properties"]) and schema["examples"]
    assert all(schema["properties"][k].get("description") for k in ("tf", "via"))
