"""REST: POST /v1/workspace."""
from __future__ import annotations

import math

import numpy as np
import pytest

from server.models.core.limits import MAX_WORKSPACE_SAMPLES


def test_tx2_60_wrist_envelope_and_section(client):
    r = client.post("/v1/workspace", json={"robot": "tx2_60", "point": "wrist", "samples": 500, "section": True})
    assert r.status_code == 200, r.text
    body = r.json()
    assert abs(body["reach"]["max_radius"] * 1000 - 600.0) < 1.0          # R.M of the course's datasheet
    assert body["reach"]["max_radius"] == pytest.approx(math.hypot(0.6, 0.02), abs=1e-7)
    points = np.array(body["points"])
    assert points.shape == (500, 3) and len(body["manipulability"]) == 500
    assert min(body["manipulability"]) >= 0.0
    section = body["sections"][0]
    np.testing.assert_allclose(np.array(section["points"])[:, 0], np.hypot(points[:, 0], points[:, 1]))
    assert body["point"] == "wrist" and body["frame"] == 5 and len(body["extremes"]["max_radius"]) == 6


def test_planar_2r_annulus_and_frame_index(client):
    body = client.post("/v1/workspace", json={"robot": "planar_2r", "samples": 100}).json()
    assert body["reach"]["max_radius"] == pytest.approx(0.7, abs=1e-7)
    assert body["reach"]["min_radius"] == pytest.approx(0.1, abs=1e-7)
    assert body["sections"] is None
    body = client.post("/v1/workspace", json={"robot": "planar_2r", "point": 2, "samples": 100}).json()
    assert body["reach"]["max_radius"] == pytest.approx(0.4) == body["reach"]["min_radius"]   # O_2: the circle l_1


def test_refusals(client):
    r = client.post("/v1/workspace", json={"robot": "ur5", "point": "wrist"})
    assert r.status_code == 422 and "spherical wrist" in r.text and r.json()["detail"][0]["loc"] == ["body", "point"]
    r = client.post("/v1/workspace", json={"robot": "planar_2r", "samples": MAX_WORKSPACE_SAMPLES + 1})
    assert r.status_code == 422
    r = client.post("/v1/workspace", json={"robot": "planar_2r", "point": 9})
    assert r.status_code == 422 and "frame index" in r.text
    assert client.post("/v1/workspace", json={"robot": "nope"}).status_code == 404


def test_documented_with_bounds_and_examples(client):
    schema = client.get("/openapi.json").json()
    body = schema["components"]["schemas"]["WorkspaceIn"]
    assert body["examples"] and str(MAX_WORKSPACE_SAMPLES) in body["properties"]["samples"]["description"]
    assert schema["components"]["schemas"]["WorkspaceOut"]["examples"]
