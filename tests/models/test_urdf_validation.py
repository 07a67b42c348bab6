"""Uploaded URDFs get the checks an inline robot gets, and every refusal is quick: the seed corpus of the
documents that used to freeze a thread, be saved broken, or raise a 500."""
from __future__ import annotations

import time

import pytest

from server.models.core.errors import ModelInputError
from server.models.core.limits import MAX_URDF_ELEMENTS
from server.models.urdf import robot_from_urdf

LIMIT = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'


def joint(name, parent, child, axis="0 0 1", xyz="0 0 0.1", kind="revolute"):
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}" rpy="0 0 0"/><axis xyz="{axis}"/>{LIMIT}</joint>')


def document(joints, links=("base", "l1"), name="r", inertial=""):
    return (f'<robot name="{name}">' + "".join(f'<link name="{link}"/>' for link in links[:-1])
            + f'<link name="{links[-1]}">{inertial}</link>' + joints + "</robot>")


def inertia(mass, ixy="0"):
    return (f'<inertial><mass value="{mass}"/><inertia ixx="1" ixy="{ixy}" ixz="0" iyy="1" iyz="0" izz="1"/>'
            "</inertial>")


REFUSED = {
    "a joint whose child is its parent link": (document(joint("j1", "base", "l1") + joint("j2", "l1", "l1")),
                                               "not a tree"),
    "a loop the root does not reach": (document(joint("j1", "base", "l1") + joint("j2", "l2", "l2"),
                                                links=("base", "l1", "l2")), "loop"),
    "a zero joint axis": (document(joint("j1", "base", "l1", axis="0 0 0")), "axis"),
    "a NaN origin": (document(joint("j1", "base", "l1", xyz="nan 0 0")), "finite"),
    "an infinite origin": (document(joint("j1", "base", "l1", xyz="inf 0 0")), "finite"),
    "a 1e308 origin": (document(joint("j1", "base", "l1", xyz="1e308 0 0")), "finite"),
    "an undeclared child link": (document(joint("j1", "base", "ghost")), "does not declare"),
    "a megabyte name": (document(joint("j1", "base", "l1"), name="x" * 1_000_000), "at most 64"),
    "a negative mass": (document(joint("j1", "base", "l1"), inertial=inertia(-1)), "non-negative"),
    "a NaN mass": (document(joint("j1", "base", "l1"), inertial=inertia("nan")), "finite"),
    "a non-PSD inertia": (document(joint("j1", "base", "l1"), inertial=inertia(1, ixy="5")), "semi-definite"),
    "UTF-16 declared": ('<?xml version="1.0" encoding="UTF-16"?>' + document(joint("j1", "base", "l1")), "URDF"),
    "too many links": (document(joint("j1", "base", "l1"), links=["base", *(f"k{i}" for i in range(MAX_URDF_ELEMENTS)),
                                                                  "l1"]), "at most"),
}


@pytest.mark.parametrize("case", list(REFUSED))
def test_a_bad_urdf_is_refused_quickly_and_says_why(case):
    text, reason = REFUSED[case]
    start = time.perf_counter()
    with pytest.raises(ModelInputError) as err:
        robot_from_urdf(text)
    assert time.perf_counter() - start < 2.0
    assert err.value.field == "urdf" and reason in err.value.reason
    assert len(str(err.value)) < 400                   # never the whole input echoed back


def test_a_comb_of_fixed_joints_at_the_bound_is_linear_work():
    n = MAX_URDF_ELEMENTS - 1
    links = ["base", *(f"k{i}" for i in range(n))]
    joints = joint("a", "base", "k0") + "".join(f'<joint name="f{i}" type="fixed"><parent link="k0"/>'
                                                f'<child link="k{i}"/></joint>' for i in range(1, n))
    start = time.perf_counter()
    robot = robot_from_urdf(document(joints, links=links))
    assert robot.dof == 1 and time.perf_counter() - start < 5.0


def test_the_longest_actuated_chain_is_still_chosen():
    # base → l1 (revolute) → l2 (revolute); base → s1 (prismatic): the 2-joint branch wins, declared second
    text = document(joint("side", "base", "s1", kind="prismatic") + joint("j1", "base", "l1")
                    + joint("j2", "l1", "l2", axis="0 1 0"), links=("base", "s1", "l1", "l2"))
    robot = robot_from_urdf(text)
    assert [j.name for j in robot.joints] == ["j1", "j2"] and robot.structure == "RR"
