"""Issue 17 over REST: /v1/ik, /v1/jacobian and /v1/mdi answer the task, its rows and the method they used; the
analytic MGI answers every closed-form solution, marked within or outside the joint limits."""
import math

import numpy as np
import pinocchio as pin

from server.models.arm.geometric import tool_transform
from server.models.presets import load_preset

Q_ISSUE = [0.1, 0.4, -0.6, 0.8, 0.5, 0.12]
Q0_ISSUE = [0.0, 0.3, -0.5, 0.7, 0.4, 0.1]


def test_ik_of_the_issue_reaches_the_full_pose_and_says_so(client):
    T = tool_transform(load_preset("prrrrp"), Q_ISSUE)
    body = client.post("/v1/ik", json={"robot": "prrrrp", "target": {"T": T.tolist()}, "q0": Q0_ISSUE}).json()
    assert body["converged"] and body["task"] == "full" and body["method"] == "dls"
    assert body["rows"] == ["v_x", "v_y", "v_z", "ω_x", "ω_y", "ω_z"] and body["left_out"] == []
    T_q = tool_transform(load_preset("prrrrp"), body["q"])
    assert np.abs(pin.log3(T[:3, :3] @ T_q[:3, :3].T)).max() < 1e-9    # before: 0.01 rad away


def test_ik_off_the_reachable_set_names_the_rows_left_out(client):
    T = tool_transform(load_preset("prrrrp"), Q_ISSUE)
    c, s = math.cos(0.3), math.sin(0.3)
    T[:3, :3] = T[:3, :3] @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    body = client.post("/v1/ik", json={"robot": "prrrrp", "target": {"T": T.tolist()}, "q0": Q0_ISSUE}).json()
    assert not body["converged"] and body["task"] == "position_yaw"
    assert body["rows"] == ["v_x", "v_y", "v_z", "ω_z"] and body["left_out"] == ["ω_x", "ω_y"]
    T_q = tool_transform(load_preset("prrrrp"), body["q"])
    np.testing.assert_allclose(body["residual"], pin.log3(T[:3, :3] @ T_q[:3, :3].T)[:2], atol=1e-9)


def test_analytic_ik_answers_the_solutions_outside_the_limits(client):
    robot = load_preset("puma560")
    T = tool_transform(robot, [0.3, -0.8, 0.5, 0.4, 0.9, -0.2])
    body = client.post("/v1/ik", json={"robot": "puma560", "target": {"T": T.tolist()}}).json()
    k = body["within_limits"].count(True)
    assert len(body["all_solutions"]) == len(body["within_limits"]) == 8 and k == len(body["solutions"])
    assert f"within the joint limits, {8 - k} outside" in body["reason"]
    lo, hi = robot.q_lower, robot.q_upper
    for q, inside in zip(body["all_solutions"], body["within_limits"]):
        np.testing.assert_allclose(tool_transform(robot, q), T, atol=1e-8)
        assert inside == bool(np.all(np.asarray(q) >= lo - 1e-9) and np.all(np.asarray(q) <= hi + 1e-9))


def test_jacobian_names_its_task_and_rows(client):
    body = client.post("/v1/jacobian", json={"robot": "prrrrp", "q": Q_ISSUE}).json()
    assert body["task"] == "position_yaw" and body["rows"] == ["v_x", "v_y", "v_z", "ω_z"] and len(body["J"]) == 4
    assert body["kind"] == "geometric"
    body = client.post("/v1/jacobian", json={"robot": "prrrrp", "q": Q_ISSUE, "task": "full"}).json()
    assert body["task"] == "full" and len(body["rows"]) == 6 and body["rank"] == 5
    body = client.post("/v1/jacobian", json={"robot": "ur5", "q": [0.1] * 6, "kind": "analytic"}).json()
    assert body["task"] == "full" and body["rows"] == ["v_x", "v_y", "v_z", "rpy[0]", "rpy[1]", "rpy[2]"]


def test_mdi_names_its_task_rows_and_the_inverse_used(client):
    body = client.post("/v1/mdi", json={"robot": "planar_2r", "q": [0.3, 0.0], "xdot": [0.1, 0.0],
                                        "method": "inverse"}).json()
    # stretched out, J is singular: J⁺ is used and said
    assert body["method"] == "pinv" and "J⁺" in body["note"]
    assert body["task"] == "planar" and body["rows"] == ["v_x", "v_y"]
    body = client.post("/v1/mdi", json={"robot": "puma560", "q": [0.1, -0.5, 0.4, 0.2, 0.7, 0.1],
                                        "xdot": [0.1, 0.0, 0.0, 0.0, 0.0, 0.2]}).json()
    assert body["method"] == "pinv" and body["task"] == "full" and body["rows"][5] == "ω_z"
