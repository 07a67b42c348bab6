"""The robot description: presets, validation of a JSON description, to_dict round trip."""
import math

import numpy as np
import pytest

from server.models.arm.geometric import tool_transform
from server.models.core.errors import ModelInputError
from server.models.presets import UnknownRobotError, list_presets, load_preset
from server.models.robot import robot_from_dict

EXPECTED = {"rrp": "RRP", "prrrrp": "PRRRRP", "rrprrr": "RRPRRR", "planar_2r": "RR", "planar_3r": "RRR",
            "ppp": "PPP", "scara": "RRPR", "tx2_60": "RRRRRR", "puma560": "RRRRRR", "panda": "RRRRRRR",
            "ur5": "RRRRRR"}


def test_every_course_preset_is_there_with_limits_and_inertia():
    presets = {p["id"]: p for p in list_presets()}
    assert {k: presets[k]["joints"] for k in EXPECTED} == EXPECTED
    for preset_id in EXPECTED:
        robot = load_preset(preset_id)
        assert robot.missing_inertia == [], preset_id
        assert np.all(robot.q_lower < robot.q_upper)
        assert np.all(robot.qd_max > 0) and np.all(robot.qdd_max > 0)
        for joint in robot.joints:
            assert np.allclose(joint.inertia, joint.inertia.T)
            assert np.linalg.eigvalsh(joint.inertia).min() >= -1e-12
    assert load_preset("ur5").source == "urdf" and len(load_preset("ur5").visuals) >= 6


def test_ppp_axes_are_orthogonal():
    robot = load_preset("ppp")
    origin = tool_transform(robot, [0, 0, 0])[:3, 3]
    moves = [tool_transform(robot, np.eye(3)[k] * 0.1)[:3, 3] - origin for k in range(3)]
    assert np.allclose(np.abs(np.array(moves)) / 0.1, [[0, 0, 1], [0, 1, 0], [1, 0, 0]])


def test_unknown_preset():
    with pytest.raises(UnknownRobotError):
        load_preset("r2d2")


def test_to_dict_round_trip_keeps_the_model():
    for preset_id in ("puma560", "scara", "prrrrp"):
        robot = load_preset(preset_id)
        again = robot_from_dict(robot.to_dict())
        q = robot.q_home() + 0.1
        assert np.allclose(tool_transform(again, q), tool_transform(robot, q))
        assert all(np.allclose(a.inertia, b.inertia) for a, b in zip(again.joints, robot.joints))


def row(**kw):
    return {"sigma": 0, "a": 0.1, **kw}


@pytest.mark.parametrize("description,field,reason", [
    ({"joints": []}, "joints", "1 to 32"),
    ({"joints": [row()] * 33}, "joints", "1 to 32"),
    ({"joints": [row(sigma=2)]}, "joints[0].sigma", "σ must be 0"),
    ({"joints": [row(), row(a=math.nan)]}, "joints[1].a", "finite"),
    ({"joints": [row(q_min=1.0, q_max=0.5)]}, "joints[0].q_min", "smaller"),
    ({"joints": [row(qd_max=-1.0)]}, "joints[0].qd_max", "positive"),
    ({"joints": [row(inertia=[[1, 2, 0], [0, 1, 0], [0, 0, 1]])]}, "joints[0].inertia", "symmetric"),
    ({"joints": [row(inertia=[[1, 0, 0], [0, -1, 0], [0, 0, 1]])]}, "joints[0].inertia", "positive semi-definite"),
    ({"joints": [row(com=[0, 0])]}, "joints[0].com", "3 numbers"),
    ({"joints": [row(colour="red")]}, "joints[0].colour", "unknown field"),
    ({"joints": [row()], "tool": {"xyz": [0, 0, "a"]}}, "tool.xyz[2]", "number"),
])
def test_bad_descriptions_name_the_field(description, field, reason):
    with pytest.raises(ModelInputError) as err:
        robot_from_dict(description)
    assert err.value.field == field and reason in err.value.reason


def test_defaults_and_home_inside_limits():
    robot = robot_from_dict({"joints": [{"sigma": 1, "q_min": 0.2, "q_max": 0.5}, {"sigma": 0}]})
    assert robot.structure == "PR" and robot.joints[1].name == "q2"
    assert np.allclose(robot.q_lower, [0.2, -math.pi]) and np.allclose(robot.q_upper, [0.5, math.pi])
    assert np.allclose(robot.q_home(), [0.35, 0.0])
    assert robot.missing_inertia == [0, 1]


def test_lengths_beyond_the_magnitude_bound_are_refused():
    with pytest.raises(ModelInputError) as err:
        robot_from_dict({"joints": [{"sigma": 1, "a": 1e308}], "tool": {"xyz": [1e308, 0, 0]}})
    assert err.value.field == "joints[0].a" and "within" in err.value.reason


def test_a_robot_pickles_without_its_engine_cache():
    import pickle

    robot = load_preset("puma560")
    tool_transform(robot, robot.q_home())          # builds and caches the pinocchio engine on the robot
    again = pickle.loads(pickle.dumps(robot))      # the symbolic workers receive robots this way
    assert np.allclose(tool_transform(again, again.q_home() + 0.1), tool_transform(robot, robot.q_home() + 0.1))
