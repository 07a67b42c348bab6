"""The presets' inertial parameters: the Puma 560 against an independent published model, every preset for plausibility.

Reference: the Robotics Toolbox for Python 1.5.0 (P. Corke), ``roboticstoolbox.models.DH.Puma560()``, standard DH,
link inertias only (its motor inertias ``Jm`` set to 0: our model has no rotor term), gravity 9.81 m/s² down.
Equivalent posture: the preset's zero has the upper arm along +x_0 and the forearm pointing down, the toolbox's zero
the forearm up and the shoulder offset on the other side, so (joint by joint, found by matching every link frame)
    q_RTB = q_preset + (π, π, 0, 0, 0, 0),   every axis in the same sense  ⇒  g_preset = g_RTB, A_preset = A_RTB.
The toolbox's link-4 centre of mass (0, 0.019, 0) in its frame 4 is 0.019 m beyond the wrist centre on the forearm
axis; Armstrong–Khatib–Burdick's (0, 0, −0.019), which the preset keeps, is 0.019 m before it. ``AKB_LINK4`` values
are the toolbox's own model with ``links[3].r = (0, −0.019, 0)`` (the AKB point in its frame), and agree tightly;
the published values agree within the bound of that one difference, m_4·g·2·0.019 m on joints 2 and 3.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from server.models.arm import dynamics as D
from server.models.arm.geometric import forward
from server.models.presets import list_presets, load_preset

G = 9.81
#: Preset joint angles (rad) → the toolbox's: q_RTB = q + RTB_OFFSET.
RTB_OFFSET = (math.pi, math.pi, 0.0, 0.0, 0.0, 0.0)
POSTURES = {
    "zero": (0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    "ready": (0.0, -math.pi / 2, math.pi / 2, 0.0, 0.0, 0.0),
    "general": (0.3, -0.8, 1.2, 0.5, -0.7, 0.2),
    "nominal": (0.0, -math.pi / 4, math.pi, 0.0, math.pi / 4, 0.0),
}
#: RTB 1.5.0 Puma560().gravload(q + RTB_OFFSET), N·m, as published (Jm irrelevant to gravity).
RTB_GRAVLOAD = {
    "zero": (0.0, -37.4837, -0.2489, 0.0, 0.0, 0.0),
    "ready": (0.0, -1.2731, -0.2489, 0.0, 0.0, 0.0),
    "general": (0.0, -23.5069, 3.1695, 0.0034, -0.0094, 0.0),
    "nominal": (0.0, -20.6942, 6.3589, 0.0, 0.0, 0.0),
}
#: The same with AKB's link-4 centre of mass.
AKB_LINK4_GRAVLOAD = {
    "zero": (0.0, -37.4837, -0.2489, 0.0, 0.0, 0.0),
    "ready": (0.0, -1.2731, -0.2489, 0.0, 0.0, 0.0),
    "general": (0.0, -23.6259, 3.0504, 0.0034, -0.0094, 0.0),
    "nominal": (0.0, -20.9104, 6.1428, 0.0, 0.0, 0.0),
}
#: RTB 1.5.0 Puma560().inertia(q + RTB_OFFSET) with Jm = 0 and AKB's link-4 centre of mass, kg·m².
AKB_LINK4_INERTIA = {
    "general": ((2.1878, -0.3537, 0.1247, -0.0017, 0.0004, 0.0),
                (-0.3537, 1.3967, -0.0085, 0.0001, 0.0009, 0.0),
                (0.1247, -0.0085, 0.3343, 0.0004, 0.0014, 0.0),
                (-0.0017, 0.0001, 0.0004, 0.0017, 0.0, 0.0),
                (0.0004, 0.0009, 0.0014, 0.0, 0.0006, 0.0),
                (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)),
    "nominal": ((2.1381, -0.5637, -0.0924, 0.0011, -0.0004, 0.0),
                (-0.5637, 2.062, 0.324, 0.0, 0.0024, 0.0),
                (-0.0924, 0.324, 0.3341, 0.0, 0.0015, 0.0),
                (0.0011, 0.0, 0.0, 0.0017, 0.0, 0.0),
                (-0.0004, 0.0024, 0.0015, 0.0, 0.0006, 0.0),
                (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)),
}
#: m_4 · g · (distance between the two link-4 centres of mass), N·m: the most the published g may differ by.
LINK4_BOUND = 0.82 * G * 2 * 0.019


@pytest.fixture(scope="module")
def puma():
    return load_preset("puma560")


@pytest.mark.parametrize("posture", POSTURES)
def test_puma_gravity_matches_the_toolbox_with_akb_link4(puma, posture):
    g = D.gravity_torque(puma, POSTURES[posture])
    np.testing.assert_allclose(g, AKB_LINK4_GRAVLOAD[posture], atol=2e-3)


@pytest.mark.parametrize("posture", POSTURES)
def test_puma_gravity_within_the_link4_difference_of_the_published_model(puma, posture):
    diff = D.gravity_torque(puma, POSTURES[posture]) - np.array(RTB_GRAVLOAD[posture])
    assert np.all(np.abs(diff[1:3]) <= LINK4_BOUND + 2e-3), diff
    np.testing.assert_allclose(diff[[0, 3, 4, 5]], 0.0, atol=2e-3)  # link 4's com is on z_4: no other joint sees it


@pytest.mark.parametrize("posture", AKB_LINK4_INERTIA)
def test_puma_inertia_matches_the_toolbox_with_akb_link4(puma, posture):
    A = D.inertia_matrix(puma, POSTURES[posture])
    np.testing.assert_allclose(A, AKB_LINK4_INERTIA[posture], atol=1e-3)


#: AKB's centres of mass in their own frames, and the frame change R_i(AKB) → R_i (see robots/puma560.yaml).
AKB_COM = ((0, 0, 0), (0.068, 0.006, -0.016), (0, -0.070, 0.014), (0, 0, -0.019), (0, 0, 0), (0, 0, 0.032))
ROT_Z_PI = np.diag([-1.0, -1.0, 1.0])
AKB_TO_PRESET = ((np.eye(3), np.zeros(3)), (np.eye(3), np.array([0, 0, 0.2435])), (ROT_Z_PI, np.zeros(3)),
                 (ROT_Z_PI, np.zeros(3)), (np.eye(3), np.zeros(3)), (np.eye(3), np.zeros(3)))


def test_puma_centres_of_mass_are_akb_moved_into_the_preset_frames(puma):
    for joint, com, (R, p) in zip(puma.joints, AKB_COM, AKB_TO_PRESET):
        np.testing.assert_allclose(joint.com, R @ np.array(com, float) + p, atol=1e-9)


# --- every preset: plausible rigid bodies --------------------------------------------------------

def _bodies():
    for preset in list_presets():
        robot = load_preset(preset["id"])
        if robot.missing_inertia:
            continue
        for i, joint in enumerate(robot.joints):
            yield pytest.param(robot, i, id=f"{preset['id']}-{joint.name}")


#: Published tensors that no rigid body has, kept because the published model is the reference; each is still
#: checked to be what it says (so that a corrected source shows up here).
KNOWN_INFEASIBLE = {
    # AKB's forearm, as the toolbox has it (its Iyy, our I_zz about the elbow axis): 0.086 > 0.066 + 0.0125.
    ("Puma 560", 2): "I_zz = 0.086 exceeds I_xx + I_yy = 0.0785 kg·m²",
}


def _triangle_gap(moments: np.ndarray) -> float:
    """min over the principal moments of (sum of the other two − this one); < 0 for no real body."""
    return float(np.min(moments.sum() - 2 * moments))


@pytest.mark.parametrize(("robot", "i"), list(_bodies()))
def test_every_body_is_physical(robot, i):
    """m ≥ 0; I symmetric, its principal moments ≥ 0 and each at most the sum of the other two (a real body)."""
    joint = robot.joints[i]
    inertia = np.asarray(joint.inertia, float)
    assert joint.mass >= 0.0
    np.testing.assert_allclose(inertia, inertia.T, atol=1e-12)
    moments = np.linalg.eigvalsh(inertia)
    assert moments.min() >= -1e-12, moments
    if (robot.name, i) in KNOWN_INFEASIBLE:
        assert _triangle_gap(moments) < 0, f"no longer infeasible: drop it from KNOWN_INFEASIBLE ({moments})"
    else:
        assert _triangle_gap(moments) >= -1e-9, moments


@pytest.mark.parametrize(("robot", "i"), list(_bodies()))
def test_every_centre_of_mass_lies_near_its_link(robot, i):
    """G_i within 0.25 m of the segment O_i → O_{i+1} (or O_i → tool for the last link), in R_i; a prismatic
    link (a sliding boom) may also reach back along z_i over its stroke."""
    frames = forward(robot, robot.q_home()).frames
    T_i = frames[i]
    T_next = frames[i + 1] if i + 1 < robot.dof else frames[i] @ robot.tool
    end = (np.linalg.inv(T_i) @ T_next)[:3, 3]
    com = np.asarray(robot.joints[i].com, float)
    t = 0.0 if not end.any() else float(np.clip(com @ end / (end @ end), 0.0, 1.0))
    stroke = float(robot.q_upper[i] - robot.q_lower[i]) if robot.sigma[i] == 1 else 0.0
    assert np.linalg.norm(com - t * end) <= 0.25 + stroke, (com, end)
