"""Issue 17, part 3 over REST: a 50 s car circle at dt = 1 ms is answered (every k-th step returned), and the
bounds on the work and on the returned samples are stated in /docs."""
import math

import numpy as np

from server.models.core.limits import MAX_SIMULATION_SAMPLES, MAX_SIMULATION_WORK


def test_the_issue_car_circle_is_answered(client):
    L, phi, v = 1.0, 0.1243, 1.0
    R = L / math.tan(phi)
    lap = 2 * math.pi * R / v                                  # ≈ 50.3 s: 50 300 steps at 1 ms
    body = {"model": "car", "params": {"L": L, "phi_max": 0.5}, "x0": [0, 0, 0, phi], "dt": 1e-3,
            "duration": lap, "inputs": [[v, 0.0]]}
    r = client.post("/v1/mobile/simulate", json=body)
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["steps"] > 50_000 and len(out["t"]) <= MAX_SIMULATION_SAMPLES and out["dt"] == 1e-3
    t_n = out["t"][-1]                               # n = ⌈lap / dt⌉ steps: t_n is within dt past the lap
    theta = v * math.tan(phi) * t_n / L
    np.testing.assert_allclose(out["states"][-1][:3], [R * math.sin(theta), R * (1 - math.cos(theta)), theta],
                               atol=1e-8)
    assert 0 <= t_n - lap < 1e-3
    r = client.post("/v1/mobile/simulate", json={**body, "output_dt": 0.1})
    assert r.status_code == 200 and len(r.json()["t"]) == math.ceil(r.json()["steps"] / 100) + 1


def test_dynamics_answers_its_sampling(client):
    r = client.post("/v1/dynamics/simulate", json={"robot": "planar_2r", "q0": [0.5, 0.0], "qd0": [0.0, 0.0],
                                                    "duration": 0.5, "dt": 0.001, "output_dt": 0.01})
    assert r.status_code == 200, r.text
    out = r.json()
    assert len(out["t"]) == 51 and out["steps"] == 500 and abs(out["output_dt"] - 0.01) < 1e-12


def test_docs_state_the_simulation_bounds(client):
    schemas = client.get("/openapi.json").json()["components"]["schemas"]
    text = str(schemas)
    assert str(MAX_SIMULATION_WORK) in text and str(MAX_SIMULATION_SAMPLES) in text
