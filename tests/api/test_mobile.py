"""REST API of the mobile robots: field names and conventions of the issue, known answers, 422 with the reason."""
from __future__ import annotations

import math

import pytest

from server.models.core.limits import MAX_SIMULATION_WORK

UNI = {"model": "unicycle", "params": {"r": 0.05, "l": 0.2}}
CAR = {"model": "car", "params": {"L": 1.0, "phi_max": 0.5}}


def _msg(r):
    return r.json()["detail"][0]


def test_kinematics_wheel_speeds_and_v_omega(client):
    r = client.post("/v1/mobile/kinematics", json={**UNI, "state": [0, 0, math.pi / 2],
                                                   "inputs": {"wheel_speeds": [10.0, 8.0]}})
    assert r.status_code == 200
    body = r.json()
    assert body["v"] == pytest.approx(0.45) and body["omega"] == pytest.approx(0.25)
    assert body["state_dot"] == pytest.approx([0.0, 0.45, 0.25], abs=1e-15)
    r = client.post("/v1/mobile/kinematics", json={**UNI, "state": [0, 0, 0], "inputs": {"v": 0.45, "omega": 0.25},
                                                   "point": [0.1, 0.0]})
    body = r.json()
    assert body["wheel_speeds"] == pytest.approx([10.0, 8.0])
    assert body["point"]["velocity"] == pytest.approx([0.45, 0.025])
    assert body["point"]["det_H"] == pytest.approx(0.1) and body["point"]["invertible"] is True


def test_kinematics_car(client):
    r = client.post("/v1/mobile/kinematics", json={**CAR, "state": [0, 0, 0, 0.3], "inputs": {"v": 2.0, "phi_dot": 0.1}})
    body = r.json()
    assert r.status_code == 200
    assert body["state_dot"] == pytest.approx([2.0, 0.0, 2.0 * math.tan(0.3), 0.1])
    assert body["r_min"] == pytest.approx(1.0 / math.tan(0.5))


@pytest.mark.parametrize("payload,loc", [
    ({**UNI, "state": [0, 0, 0], "inputs": {"v": 1.0, "phi_dot": 0.2}}, ["body", "inputs"]),
    ({**UNI, "state": [0, 0, 0], "inputs": {}}, ["body", "inputs"]),
    ({**CAR, "state": [0, 0, 0, 0.6], "inputs": {"v": 1.0, "phi_dot": 0.0}}, ["body", "state", 3]),
    ({**CAR, "state": [0, 0, 0], "inputs": {"v": 1.0, "phi_dot": 0.0}}, ["body", "state"]),
    ({"model": "car", "params": {"L": 1.0, "phi_max": 2.0}, "state": [0, 0, 0, 0],
      "inputs": {"v": 1.0, "phi_dot": 0.0}}, ["body", "params", "phi_max"]),
    ({"model": "unicycle", "params": {"r": 0.05, "l": -1}, "state": [0, 0, 0],
      "inputs": {"v": 1.0, "omega": 0.0}}, ["body", "params", "l"]),
    ({"model": "unicycle", "params": {"r": 0.05, "l": 0.2, "L": 1}, "state": [0, 0, 0],
      "inputs": {"v": 1.0, "omega": 0.0}}, ["body", "params", "L"]),
])
def test_kinematics_bad_input_is_422_with_the_reason(client, payload, loc):
    r = client.post("/v1/mobile/kinematics", json=payload)
    assert r.status_code == 422
    assert _msg(r)["loc"] == loc and _msg(r)["msg"]


def test_simulate_single_row_held_equal_wheel_speeds(client):
    r = client.post("/v1/mobile/simulate", json={**UNI, "x0": [0, 0, 0], "dt": 0.1, "duration": 2.0,
                                                 "inputs": [[10.0, 10.0]], "inputs_as": "wheel_speeds"})
    assert r.status_code == 200
    body = r.json()
    assert set(body) >= {"t", "states", "inputs", "wheel_speeds", "errors"}
    assert len(body["t"]) == len(body["states"]) == len(body["inputs"]) == len(body["wheel_speeds"]) == 21
    assert body["states"][-1] == pytest.approx([1.0, 0.0, 0.0])
    assert body["errors"] == {} and body["converged"] is None


def test_simulate_car_circle_closes(client):
    phi, v = 0.3, 1.0
    R = 1.0 / math.tan(phi)
    T = 2 * math.pi * R / v
    r = client.post("/v1/mobile/simulate", json={**CAR, "x0": [0, 0, 0, phi], "dt": T / 1000, "duration": T,
                                                 "inputs": [[v, 0.0]]})
    assert r.json()["states"][-1][:2] == pytest.approx([0.0, 0.0], abs=1e-8)


@pytest.mark.parametrize("controller", [
    {"kind": "path_following", "speed": 1.0, "reference": {"kind": "line", "point": [0, 0], "heading": 0.0}},
    {"kind": "tracking", "speed": 0.5, "point": [0.2, 0.0],
     "reference": {"kind": "circle", "center": [0, 0], "radius": 2.0}},
    {"kind": "posture", "goal": [1.0, 1.0, 0.5]},
    {"kind": "pure_pursuit", "speed": 0.5, "reference": {"kind": "waypoints", "points": [[0, 0], [2, 0], [2, 2]]}},
    {"kind": "path_following", "speed": 1.0, "reference": {"kind": "figure_eight", "size": 6.0}},
])
def test_simulate_controllers_converge(client, controller):
    r = client.post("/v1/mobile/simulate", json={**UNI, "x0": [0.0, -1.0, 1.0], "dt": 0.01, "duration": 30.0,
                                                 "controller": controller})
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["converged"] is True
    assert body["tolerance"]
    for name, tol in body["tolerance"].items():
        assert abs(body["errors"][name][-1]) <= tol
    assert body["reference"]["path"]


def test_simulate_car_respects_phi_max(client):
    r = client.post("/v1/mobile/simulate", json={**CAR, "x0": [0, 0, 0, 0], "dt": 0.01, "duration": 3.0,
                                                 "inputs": [[1.0, 2.0]]})
    assert max(abs(s[3]) for s in r.json()["states"]) <= 0.5 + 1e-15


@pytest.mark.parametrize("patch,loc", [
    ({"inputs": [[1, 0]] * 3}, ["body", "inputs"]),
    ({"duration": (MAX_SIMULATION_WORK + 1) * 0.01}, ["body", "duration"]),     # over the work bound
    ({"inputs": None, "controller": {"kind": "posture"}}, ["body", "controller", "goal"]),
    ({"inputs": None, "controller": {"kind": "tracking", "speed": 1.0, "point": [0.0, 0.1],
                                     "reference": {"kind": "line"}}}, ["body", "controller", "point"]),
    ({"inputs": None, "controller": {"kind": "path_following", "speed": 1.0,
                                     "reference": {"kind": "waypoints", "points": [[0, 0], [0, 0]]}}},
     ["body", "controller", "reference", "points"]),
    ({"inputs": None}, ["body", "inputs"]),
    ({"x0": [0, 0]}, ["body", "x0"]),
    ({"dt": 0}, ["body", "dt"]),
])
def test_simulate_bad_input_is_422(client, patch, loc):
    payload = {**UNI, "x0": [0, 0, 0], "dt": 0.01, "duration": 1.0, "inputs": [[1.0, 0.0]], **patch}
    r = client.post("/v1/mobile/simulate", json=payload)
    assert r.status_code == 422, r.text
    assert _msg(r)["loc"][: len(loc)] == loc


def test_simulate_posture_for_the_car_is_refused_with_the_reason(client):
    r = client.post("/v1/mobile/simulate", json={**CAR, "x0": [0, 0, 0, 0], "duration": 1.0,
                                                 "controller": {"kind": "posture", "goal": [1, 1, 0]}})
    assert r.status_code == 422 and "unicycle" in _msg(r)["msg"]


def test_controllability_unicycle_and_car(client):
    body = client.post("/v1/mobile/controllability", json={"model": "unicycle"}).json()
    assert [f["components"] for f in body["vector_fields"]] == [["cos(theta)", "sin(theta)", "0"], ["0", "0", "1"]]
    assert body["brackets"][0]["name"] == "[g, h]"
    assert body["brackets"][0]["components"] == ["sin(theta)", "-cos(theta)", "0"]
    assert (body["rank"], body["dimension"], body["controllable"]) == (3, 3, True)
    assert body["brockett"]["satisfied"] is False and body["tangent_linearization_controllable"] is False
    assert body["constraints"]["annihilates_fields"] is True
    body = client.post("/v1/mobile/controllability", json={"model": "car", "state": {"theta": 0.1, "phi": 0.2}}).json()
    assert (body["rank"], body["dimension"], body["rank_at_state"]) == (4, 4, 4)
    assert client.post("/v1/mobile/controllability", json={"model": "boat"}).status_code == 422


def test_wheels(client):
    r = client.post("/v1/mobile/wheels", json={"wheels": [[0.3, 0.0], [-0.15, 0.26]], "theta": 0.5, "v": 1.0,
                                               "omega": 0.5, "wheel_radius": 0.05})
    body = r.json()
    assert r.status_code == 200
    w0 = body["wheels"][0]
    # V_0 = (cos 0.5, sin 0.5 + 0.5·0.3)
    vx, vy = math.cos(0.5), math.sin(0.5) + 0.15
    assert w0["speed"] == pytest.approx(math.hypot(vx, vy))
    assert w0["angle"] == pytest.approx(math.atan2(vy, vx))
    assert w0["spin_rate"] == pytest.approx(math.hypot(vx, vy) / 0.05)
    assert all(abs(w["slip"]) < 1e-12 for w in body["wheels"])
    assert body["icr"] == pytest.approx([-math.sin(0.5) / 0.5, math.cos(0.5) / 0.5])
    r = client.post("/v1/mobile/wheels", json={"wheels": [], "theta": 0, "v": 1, "omega": 0})
    assert r.status_code == 422


@pytest.mark.parametrize("path,payload", [
    ("/v1/mobile/controllability", {"model": "car", "state": {"L": 0.0}}),
    ("/v1/mobile/simulate", {**UNI, "x0": [0, 0, 0], "dt": 0.01, "duration": 1.0,
                             "controller": {"kind": "tracking", "speed": 1e300, "k": 1e300,
                                            "reference": {"kind": "circle", "radius": 1.0}}}),
    ("/v1/mobile/simulate", {**UNI, "x0": [0, 0, 0], "dt": 0.1, "duration": 1.0, "inputs": [[1e308, 1e308]]}),
    ("/v1/mobile/kinematics", {"model": "unicycle", "params": {"r": 1e-300, "l": 0.2}, "state": [0, 0, 0],
                               "inputs": {"v": 1e300, "omega": 0.0}}),
    ("/v1/mobile/wheels", {"wheels": [[1e300, 1e300]], "theta": 0.0, "v": 1e300, "omega": 1e300}),
])
def test_numbers_out_of_range_are_422_never_500_or_nan(client, path, payload):
    r = client.post(path, json=payload)
    assert r.status_code == 422, r.text
    assert _msg(r)["msg"]


# --- regressions of the code review ------------------------------------------------------------------------------

@pytest.mark.parametrize("kind", ["path_following", "tracking", "pure_pursuit"])
@pytest.mark.parametrize("vehicle,x0", [(UNI, [0, 0, 0]), (CAR, [0, 0, 0, 0])], ids=["unicycle", "car"])
def test_degenerate_reference_is_422_naming_its_field(client, kind, vehicle, x0):
    for reference, name in (({"kind": "figure_eight", "center": [0, 0], "size": 1e-300}, "size"),
                            ({"kind": "circle", "center": [0, 0], "radius": 1e-300}, "radius"),
                            ({"kind": "waypoints", "points": [[0, 0], [1e-300, 0]]}, "points")):
        r = client.post("/v1/mobile/simulate", json={**vehicle, "x0": x0, "duration": 5, "dt": 0.01,
                                                     "controller": {"kind": kind, "reference": reference, "speed": 1}})
        assert r.status_code == 422, r.text
        assert _msg(r)["loc"] == ["body", "controller", "reference", name]


@pytest.mark.parametrize("patch,loc", [
    ({}, ["body", "controller", "reference", "radius"]),                 # the review's request: radius first
    ({"reference": {"kind": "circle", "radius": 1.0}, "speed": 1e6}, ["body", "controller", "speed"]),
    ({"reference": {"kind": "circle", "radius": 1.0}, "speed": 1.0}, ["body", "controller", "point"]),
    ({"reference": {"kind": "circle", "radius": 1.0}, "speed": 1.0, "point": [0.2, 0]}, ["body", "controller", "k"]),
    ({"reference": {"kind": "circle", "radius": 1.0}, "speed": 1.0, "point": [0.2, 0], "k": 1.0},
     ["body", "controller", "s0"]),
])
def test_tracking_out_of_range_parameters_are_422_naming_the_field(client, patch, loc):
    controller = {"kind": "tracking", "reference": {"kind": "circle", "center": [0, 0], "radius": 1e-300},
                  "speed": 1000, "k": 1e300, "point": [1e-300, 0], "s0": 1e300, **patch}
    r = client.post("/v1/mobile/simulate", json={**UNI, "x0": [0, 0, 0], "duration": 5, "dt": 0.01,
                                                 "controller": controller})
    assert r.status_code == 422, r.text
    assert _msg(r)["loc"] == loc


def test_point_velocity_overflow_is_422_on_inputs(client):
    r = client.post("/v1/mobile/kinematics", json={**UNI, "state": [0, 0, 0], "inputs": {"v": 1e300, "omega": 1e300},
                                                   "point": [1e300, 1e300]})
    assert r.status_code == 422, r.text
    assert _msg(r)["loc"] == ["body", "inputs"]


def test_vanishing_omega_is_a_translation_and_overflowing_spin_names_omega(client):
    r = client.post("/v1/mobile/wheels", json={"wheels": [[1, 0], [0, 1]], "theta": 0.3, "v": 1, "omega": 1e-320})
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["icr"] is None                              # the ICR is at infinity: every wheel moves at v along θ
    for w in body["wheels"]:
        assert w["speed"] == pytest.approx(1.0) and w["angle"] == pytest.approx(0.3)
    r = client.post("/v1/mobile/wheels", json={"wheels": [[1e300, 0]], "theta": 0, "v": 1, "omega": 1e10})
    assert r.status_code == 422
    assert _msg(r)["loc"] == ["body", "omega"]


def test_unknown_controllability_state_key_is_422(client):
    r = client.post("/v1/mobile/controllability", json={"model": "car", "state": {"zzz": 1}})
    assert r.status_code == 422
    assert _msg(r)["loc"] == ["body", "state", "zzz"]
    r = client.post("/v1/mobile/controllability", json={"model": "unicycle", "state": {"phi": 0.1}})
    assert r.status_code == 422 and _msg(r)["loc"] == ["body", "state", "phi"]


def test_controllability_constraints_and_brockett_text_come_from_the_model(client):
    r = client.post("/v1/mobile/controllability", json={"model": "unicycle"})
    assert r.status_code == 200
    body = r.json()
    assert body["constraints"]["A"] == [["-sin(theta)"], ["cos(theta)"], ["0"]]
    assert body["constraints"]["count"] == 1
    assert body["brockett"]["consequence"].startswith("rank(g_1, …, g_m) = 2 < n = 3")
    r = client.post("/v1/mobile/controllability", json={"model": "car", "state": {"L": -1.0}})
    assert r.status_code == 422 and _msg(r)["loc"] == ["body", "state", "L"]
