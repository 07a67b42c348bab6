"""REST: POST /v1/trajectories/joint and /v1/trajectories/cartesian."""
from __future__ import annotations

import math

import numpy as np
import pytest

from server.models.core.limits import MAX_SAMPLES, MAX_TRAJECTORY_VALUES


def _joint(client, **body):
    return client.post("/v1/trajectories/joint", json=body)


def test_joint_trapezoid_course_example(client):
    r = _joint(client, q0=[0, 0], qf=[1, 4], kv=[1, 2], ka=1, profile="trapezoid", dt=0.01)
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["tf"] == pytest.approx(4.0) and body["tau"] == pytest.approx(2.0)
    assert [a["lambda"] for a in body["axes"]] == pytest.approx([0.5, 1.0])
    assert [a["gamma"] for a in body["axes"]] == pytest.approx([0.25, 1.0])
    assert [a["tf_min"] for a in body["axes"]] == pytest.approx([2.0, 4.0])
    assert [a["triangular"] for a in body["axes"]] == [False, False]
    t, q, qd, qdd = (np.array(body[k]) for k in ("t", "q", "qd", "qdd"))
    assert t.shape == (401,) and q.shape == qd.shape == qdd.shape == (401, 2)  # one row per sample
    np.testing.assert_allclose(q[0], [0, 0]), np.testing.assert_allclose(q[-1], [1, 4], atol=1e-12)
    assert np.abs(qd).max(axis=0) == pytest.approx([0.5, 2.0])


def test_joint_profiles_and_triangular_flag(client):
    r = _joint(client, q0=[0.0], qf=[1.0], kv=1.0, ka=100.0, profile="cubic")
    assert r.status_code == 200 and r.json()["tf"] == pytest.approx(1.5) and r.json()["tau"] is None
    r = _joint(client, q0=[0.0], qf=[1.0], kv=1.0, ka=100.0, profile="quintic")
    assert r.json()["tf"] == pytest.approx(15 / 8)
    r = _joint(client, q0=[0.0], qf=[0.25], kv=1.0, ka=1.0)  # trapezoid by default: triangle
    body = r.json()
    assert body["axes"][0]["triangular"] is True and body["tf"] == pytest.approx(1.0)
    assert len(body["t"]) >= 2 and body["t"][-1] == pytest.approx(1.0)


def test_joint_unsynchronised(client):
    r = _joint(client, q0=[0, 0], qf=[1, 4], kv=1, ka=1, synchronize=False, dt=0.5)
    body = r.json()
    assert body["synchronized"] is False and [a["tf"] for a in body["axes"]] == pytest.approx([2.0, 5.0])
    assert body["t"] == pytest.approx(np.arange(0, 5.01, 0.5).tolist())


def test_joint_defaults_to_the_robot_limits(client):
    r = _joint(client, robot="planar_2r", q0=[0, 0], qf=[1, -1])
    assert r.status_code == 200, r.text
    from server.models.presets import load_preset

    robot = load_preset("planar_2r")
    assert [a["tf_min"] for a in r.json()["axes"]] == pytest.approx(
        [robot.qd_max[j] / robot.qdd_max[j] + 1 / robot.qd_max[j] if 1 >= robot.qd_max[j] ** 2 / robot.qdd_max[j]
         else 2 * math.sqrt(1 / robot.qdd_max[j]) for j in range(2)])


@pytest.mark.parametrize("body, loc_end, words", [
    (dict(q0=[0, 0], qf=[1, 1], kv=0, ka=1), "kv", "greater than 0"),
    (dict(q0=[0, 0], qf=[1, 1], kv=1, ka=[1, -1]), "ka", "greater than 0"),
    (dict(q0=[0, 0], qf=[1, 1, 1], kv=1, ka=1), "qf", "expected 2"),
    (dict(q0=[0, 0], qf=[1, 1], kv=[1, 1, 1], ka=1), "kv", "one per axis"),
    (dict(q0=[0, 0], qf=[1, 1], ka=1), "kv", "required"),
    (dict(q0=[0], qf=[1], kv=1, ka=1, dt=1e-9), "dt", "samples"),
    (dict(q0=[0], qf=[1], kv=1, ka=1, profile="septic"), "profile", "trapezoid"),
    (dict(robot="planar_2r", q0=[0, 0, 0], qf=[1, 1, 1]), "q0", "has 2 joints"),
])
def test_joint_bad_input_is_422_with_the_reason(client, body, loc_end, words):
    r = _joint(client, **body)
    assert r.status_code == 422, r.text
    detail = r.json()["detail"][0]
    assert loc_end in [str(x) for x in detail["loc"]] and words in detail["msg"]


def test_joint_sample_bound_refused_before_work(client):
    # t_f = 2 s: a step of 2/MAX_SAMPLES s would give MAX_SAMPLES + 1 samples
    r = _joint(client, q0=[0], qf=[1], kv=1, ka=1, dt=2.0 / MAX_SAMPLES)
    assert r.status_code == 422 and str(MAX_SAMPLES) in r.json()["detail"][0]["msg"]


def test_joint_in_openapi(client):
    paths = client.get("/openapi.json").json()["paths"]
    assert "/v1/trajectories/joint" in paths and "/v1/trajectories/cartesian" in paths


# --- Cartesian ---------------------------------------------------------------------------------------------

def _cart(client, **body):
    return client.post("/v1/trajectories/cartesian", json=body)


def _fk(robot, q):
    from server.models.arm.geometric import tool_transform
    from server.models.presets import load_preset

    return tool_transform(load_preset(robot), q)


def test_cartesian_line_planar_2r(client):
    qa, qb = [0.3, 0.8], [1.2, 0.4]
    Pa, Pb = _fk("planar_2r", qa)[:3, 3], _fk("planar_2r", qb)[:3, 3]
    r = _cart(client, robot="planar_2r", start={"q": qa}, goal={"q": qb}, vmax=0.3, amax=1.0, dt=0.02)
    assert r.status_code == 200, r.text
    body = r.json()
    L = float(np.linalg.norm(Pb - Pa))
    tf = L / 0.3 + 0.3 / 1.0 if L >= 0.3**2 / 1.0 else 2 * math.sqrt(L / 1.0)
    assert body["tf"] == pytest.approx(tf)
    P, Q = np.array(body["position"]), np.array(body["q"])
    assert body["reachable"] is True and all(body["converged"]) and body["issues"] == []
    k = (Pb - Pa) / L
    assert np.abs((P - Pa) - ((P - Pa) @ k)[:, None] * k).max() < 1e-12      # on the line
    np.testing.assert_allclose(Q[-1], qb, atol=1e-9)
    # every q reproduces its sample through the forward model
    np.testing.assert_allclose([_fk("planar_2r", q)[:3, 3] for q in Q], P, atol=1e-9)
    assert len(body["orientation"][0]) == 4  # quaternion by default


def test_cartesian_orientation_reaches_goal_puma(client):
    from server.models.core.spatial import rot_z

    qa, qb = [0.1, 0.3, -0.5, 0.2, 0.6, 0.1], [0.3, 0.2, -0.3, 0.3, 0.5, 0.4]
    Ta, Tb = _fk("puma560", qa), _fk("puma560", qb)
    R_goal = Tb[:3, :3] @ rot_z(0.3)
    goal = {"position": Tb[:3, 3].tolist(), "orientation": {"representation": "matrix", "value": R_goal.tolist()}}
    r = _cart(client, robot="puma560", start={"q": qa}, goal=goal, vmax=0.2, amax=0.5, dt=0.05,
              representation="matrix")
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["reachable"] is True, body["issues"]
    np.testing.assert_allclose(body["orientation"][0], Ta[:3, :3], atol=1e-12)
    np.testing.assert_allclose(body["orientation"][-1], R_goal, atol=1e-12)
    np.testing.assert_allclose(_fk("puma560", body["q"][-1])[:3, :3], R_goal, atol=1e-8)
    np.testing.assert_allclose(_fk("puma560", body["q"][-1])[:3, 3], Tb[:3, 3], atol=1e-8)


def test_cartesian_out_of_reach_is_reported_not_an_error(client):
    # planar 2R, l1 = 0.4 m, l2 = 0.3 m (reach ≤ 0.7 m): a line to x = 5 m leaves the workspace
    r = _cart(client, robot="planar_2r", start={"q": [0.3, 0.8]}, goal={"position": [5.0, 0.0, 0.0]},
              vmax=1.0, amax=2.0, dt=0.1)
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["reachable"] is False
    kinds = {i["kind"] for i in body["issues"]}
    assert "out of reach" in kinds
    assert not body["converged"][-1] and body["converged"][0]
    assert all(np.isfinite(np.array(body["q"])).ravel())


def test_cartesian_via_point_blend(client):
    qa = [0.3, 0.8]
    Pa = _fk("planar_2r", qa)[:3, 3]
    via = (Pa + [-0.2, 0.0, 0.0]).tolist()      # inside the annulus 0.1 m ≤ |P| ≤ 0.7 m
    goal = (Pa + [-0.2, -0.2, 0.0]).tolist()
    r = _cart(client, robot="planar_2r", start={"q": qa}, goal={"position": goal}, via=[via],
              vmax=0.2, amax=0.5, dt=0.01)
    body = r.json()
    assert r.status_code == 200 and body["reachable"], body["issues"]
    V = np.array(body["velocity"])
    assert np.abs(np.diff(V, axis=0)).max() <= 0.5 * 0.01 * (1 + 1e-9)  # continuous in velocity
    np.testing.assert_allclose(body["position"][-1], goal, atol=1e-12)


@pytest.mark.parametrize("body, loc_end", [
    (dict(robot="planar_2r", start={"q": [0, 1]}, goal={"q": [1, 1]}, vmax=0, amax=1), "vmax"),
    (dict(robot="planar_2r", start={"q": [0, 1]}, goal={"q": [1, 1]}, vmax=1, amax=-1), "amax"),
    (dict(robot="planar_2r", start={"q": [0, 1, 2]}, goal={"q": [1, 1]}, vmax=1, amax=1), "q"),
    (dict(robot="planar_2r", start={"q": [0, 1]}, goal={"q": [1, 1]}, vmax=1, amax=1, dt=1e-7), "dt"),
    (dict(robot="planar_2r", start={"q": [0, 1], "position": [0, 0, 0]}, goal={"q": [1, 1]}, vmax=1,
          amax=1), "start"),
])
def test_cartesian_bad_input_is_422(client, body, loc_end):
    r = _cart(client, **body)
    assert r.status_code == 422, r.text
    assert loc_end in [str(x) for x in r.json()["detail"][0]["loc"]]


# --- regressions: extreme magnitudes and unbounded answers are 422s naming the field ----------------------

def test_joint_displacement_overflow_names_qf(client):
    r = _joint(client, q0=[-1e308, 0], qf=[1e308, 1], kv=1, ka=1)      # q_f − q_0 = inf (was a 500)
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"] == ["body", "qf", 0]


def test_joint_underflowing_bounds_name_the_bound(client):
    r = _joint(client, q0=[0, 0, 0], qf=[1e-300, 1, 1e300], kv=[1, 1e-300, 1e300], ka=[1e300, 1, 1e-300],
               profile="trapezoid", synchronize=True)                 # K_a/|D| underflows to 0 (was a 500)
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"] == ["body", "ka", 2]


def test_joint_values_bound_refuses_a_huge_answer(client):
    # 32 axes at dt = 1.01e-5 s: 99 010 samples × 32 = 3.2 M values per array (was a 277 MB answer)
    r = _joint(client, q0=[0] * 32, qf=[1] * 32, kv=1, ka=1, dt=1.01e-5)
    assert r.status_code == 422, r.text
    detail = r.json()["detail"][0]
    assert detail["loc"] == ["body", "dt"]
    fits = float(detail["msg"].split("use dt ≥ ")[1].split(" s")[0])
    ok = _joint(client, q0=[0] * 32, qf=[1] * 32, kv=1, ka=1, dt=fits)  # the step the 422 names fits
    assert ok.status_code == 200
    assert len(ok.json()["t"]) * 32 <= MAX_TRAJECTORY_VALUES
    desc = client.get("/openapi.json").json()["components"]["schemas"]["JointTrajectoryIn"]["properties"]["dt"]
    assert str(MAX_TRAJECTORY_VALUES) in desc["description"]


@pytest.mark.parametrize("extra, loc", [
    ({"goal": {"position": [1e300, 0, 0]}, "vmax": 1e300, "amax": 1e300}, ["body", "goal"]),
    ({"goal": {"position": [1.0, 0.5, 0]}, "via": [[1e308, 0, 0]]}, ["body", "via", 0]),
    ({"goal": {"position": [1.0, 0.5, 0]}, "vmax": 1e-320}, ["body", "vmax"]),
])
def test_cartesian_overflowing_path_names_its_cause(client, extra, loc):
    body = {"robot": "planar_2r", "start": {"q": [0.3, 0.8]}, "vmax": 0.5, "amax": 1.0, **extra}
    r = _cart(client, **body)                                         # t_f = inf used to blame dt
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"][:len(loc)] == loc


def test_cartesian_bad_T_is_named_T(client):
    T = [[2, 0, 0, 1], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    r = _cart(client, robot="planar_2r", start={"q": [0.3, 0.8]}, goal={"T": T}, vmax=0.5, amax=1.0)
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"] == ["body", "goal", "T"]


@pytest.mark.parametrize("extra, field", [
    ({"vmax": 1e-300}, "vmax"),          # the orientation law stretched to t_f = 1e300 s used to raise (a 500)
    ({"vmax": 1e-50}, "vmax"),           # ... or blamed a field "target.T" the endpoint does not have
    ({"amax": 1e-310}, "amax"),          # a denormal A_M used to be blamed on V_M
])
def test_cartesian_motion_longer_than_the_bound_names_the_bound_to_raise(client, extra, field):
    body = {"robot": "puma560", "start": {"q": [0.1] * 6}, "goal": {"q": [0.3] * 6}, "vmax": 1.0, "amax": 1.0, **extra}
    r = _cart(client, **body)
    assert r.status_code == 422, r.text
    detail = r.json()["detail"][0]
    assert detail["loc"] == ["body", field] and "more than 1e+06 s" in detail["msg"]


def test_cartesian_huge_vmax_is_a_triangular_profile(client):
    r = _cart(client, robot="puma560", start={"q": [0.1] * 6}, goal={"q": [0.3] * 6}, vmax=1e300, amax=1.0)
    assert r.status_code == 200, r.text             # used to say "V_M is too small"
    assert 0 < r.json()["tf"] < 10


def test_cartesian_solves_share_one_iteration_budget(client):
    # an unreachable goal with the slow gradient method: 2000 iterations per sample would take ~10 s
    r = _cart(client, robot="puma560", start={"q": [0.1] * 6}, goal={"position": [50, 0, 0]}, vmax=10, amax=10,
              dt=0.0012, method="gradient")
    assert r.status_code == 200, r.text
    body = r.json()
    kinds = {issue["kind"] for issue in body["issues"]}
    assert "iteration budget" in kinds and not body["reachable"]


def test_joint_motion_outside_the_robots_limits_is_refused_as_in_the_lab(client):
    # the lab refused a typed q beyond the joint limits while the API planned the motion anyway
    r = _joint(client, robot="planar_2r", q0=[0, 0], qf=[10, 0])
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "qf"]
    assert "outside its limits" in r.json()["detail"][0]["msg"]
