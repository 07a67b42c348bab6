"""The course's worked examples in the models' docstrings run as doctests (STYLE.md: "every public function's
docstring carries the book's worked example with its numbers").

Every module of ``server.models`` (except ``symbolic``, which has its own owner) has its doctests run and must
have none failing; each public entry point of ``ENTRY_POINTS`` must carry at least one example, so that
deleting one fails here.
"""
import doctest
import importlib
import io
import pkgutil

import pytest

import server.models

#: Packages whose doctests are not run here.
EXCLUDED = ("server.models.symbolic",)

#: module → the public entry points that must each carry a worked example of the course.
ENTRY_POINTS = {
    "server.models.arm.geometric": ["forward"],
    "server.models.arm.inverse_geometric": ["solve_ik"],
    "server.models.arm.batch": ["jacobians", "inverse_batch"],
    "server.models.arm.differential": ["geometric_jacobian", "jacobian_report", "solve_mdi", "statics"],
    "server.models.arm.trajectory_joint": ["joint_trajectory", "via_trajectory"],
    "server.models.arm.workspace": ["workspace"],
    "server.models.arm.resolved_rate": ["play"],
    "server.models.arm.inverse_closed_form": ["recognise"],
    "server.models.exercises": ["check"],
    "server.models.arm.trajectory_cartesian": ["task_trajectory"],
    "server.models.arm.dynamics": ["inertia_matrix", "dynamic_terms", "inverse_dynamics", "forward_dynamics"],
    "server.models.core.spatial": ["convert"],
    "server.models.robot": ["robot_from_dict"],
    "server.models.presets": ["load_preset"],
    "server.models.urdf": ["robot_from_urdf"],
    "server.models.mobile.kinematics": ["kinematics"],
    "server.models.mobile.controllability": ["controllability"],
    "server.models.mobile.simulation": ["simulate"],
}

FLAGS = doctest.NORMALIZE_WHITESPACE


def model_modules() -> list[str]:
    """The names of every module of server.models, the excluded packages left out."""
    names = [server.models.__name__]
    for info in pkgutil.walk_packages(server.models.__path__, prefix="server.models."):
        if not info.name.startswith(EXCLUDED):
            names.append(info.name)
    return sorted(names)


MODULES = model_modules()


def doctests_of(name: str) -> list[doctest.DocTest]:
    """The doctests of the module ``name`` itself (not of what it imports)."""
    return [t for t in doctest.DocTestFinder().find(importlib.import_module(name)) if t.examples]


def test_the_walk_finds_the_model_packages_and_leaves_symbolic_out():
    assert set(ENTRY_POINTS) <= set(MODULES)
    assert "server.models.mobile.paths" in MODULES
    assert not any(name.startswith("server.models.symbolic") for name in MODULES)


@pytest.mark.parametrize("name", MODULES)
def test_the_examples_of_each_model_module_hold(name):
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    report = io.StringIO()
    for test in doctests_of(name):
        runner.run(test, out=report.write)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, report.getvalue()


@pytest.mark.parametrize("name,function", [(m, f) for m, fs in ENTRY_POINTS.items() for f in fs])
def test_each_entry_point_carries_a_worked_example(name, function):
    examples = {t.name: len(t.examples) for t in doctests_of(name)}
    assert examples.get(f"{name}.{function}", 0) >= 1, f"{name}.{function} has no example in its docstring"


def test_a_broken_example_fails():
    """The runner used above does report a wrong expected value (so a passing run means something)."""
    test = doctest.DocTestParser().get_doctest(">>> 1 + 1\n3\n", {}, "broken", "broken", 0)
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    runner.run(test, out=io.StringIO().write)
    assert runner.summarize(verbose=False).failed == 1
