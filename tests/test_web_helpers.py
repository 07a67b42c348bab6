"""Lab helpers that need no browser: the frame labels of the scene and the mobile robot's yaw pose."""
import numpy as np
import pytest


def test_coincident_frames_share_one_label():
    from server.models.presets import load_preset
    from web.scene import frame_labels

    # Puma 560: O_0 = O_1 = O_2 (a_0 = r_1 = a_1 = r_2 = 0), then O_3, then the wrist centre O_4 = O_5 = O_6 = O_7
    assert frame_labels(load_preset("puma560")) == ["R₀, R₁, R₂", None, None, "R₃", "R₄, R₅, R₆, R₇", None, None, None]
    # RRPRRR: the prismatic joint 3 moves O_3 away from O_2 (r_3 varies), so they never share a label
    labels = frame_labels(load_preset("rrprrr"))
    assert labels[2] == "R₂" and labels[3].startswith("R₃")
    # grouped frames coincide at any q (and frames labelled apart do not, in general)
    from server.models.arm.geometric import forward
    for robot_id in ("puma560", "rrprrr", "scara", "ur5", "prrrrp"):
        robot = load_preset(robot_id)
        q = np.random.default_rng(5).uniform(robot.q_lower, robot.q_upper)
        fm = forward(robot, q)
        origins = np.vstack([robot.base[:3, 3], fm.frames[:, :3, 3], fm.T[:3, 3]])
        labels = frame_labels(robot)
        owner = 0
        for i, label in enumerate(labels):
            if label is None:
                np.testing.assert_allclose(origins[i], origins[owner], atol=1e-12)
            else:
                owner = i


@pytest.mark.parametrize("theta", [0.0, 0.7, -2.5, 3.5])
def test_yaw_pose_is_the_spatial_quaternion_of_rot_z(theta):
    from server.models.core.spatial import rot_z, to_matrix
    from web.panels.mobile.drawing import _yaw
    wxyz = _yaw(theta)
    np.testing.assert_allclose(to_matrix("quaternion", wxyz), rot_z(theta), atol=1e-15)
    # the rotation of x by the unit quaternion (η, ε) about z: (cos θ, sin θ) with cos θ = η² − ε_z², sin θ = 2ηε_z
    eta, ez = wxyz[0], wxyz[3]
    assert (eta ** 2 - ez ** 2, 2 * eta * ez) == pytest.approx((np.cos(theta), np.sin(theta)))


@pytest.mark.parametrize("length, expected", [(0.09999999999999999, 0.1), (0.5, 0.5), (0.49999999999, 0.5),
                                              (0.10339, 0.1), (0.7, 0.5), (7.3, 5.0), (0.0003, 0.0002)])
def test_grid_spacing_is_the_1_2_5_step_below_even_with_float_noise(length, expected):
    from web.app import _round_length

    # PRRRRP's characteristic length is 0.9999999999999999: size / 10 used to leave no candidate (ValueError)
    assert _round_length(length) == pytest.approx(expected)


class _Scene:
    def add_frame(self, *args, **kwargs):
        return None


class _FakeClient:
    scene = _Scene()


def test_a_robot_change_that_fails_leaves_the_session_on_the_previous_robot_whole():
    from server.models.presets import load_preset
    from web.session import LabSession, RobotChangeError

    session = LabSession(_FakeClient(), load_preset("puma560"))
    session.q = np.full(6, 0.2)
    shown = []                                        # what a panel shows: the robot of each callback call
    session.on_robot_change(lambda s: shown.append((s.robot.id, s.q.copy())))

    @session.on_robot_change
    def _breaks(s):
        if s.robot.id == "prrrrp":
            raise ValueError("cannot draw it")

    puma, q = session.robot, session.q.copy()
    with pytest.raises(RobotChangeError) as error:
        session.set_robot(load_preset("prrrrp"))
    assert isinstance(error.value.cause, ValueError)
    assert session.robot is puma and np.array_equal(session.q, q)
    assert shown[-1][0] == "puma560" and np.array_equal(shown[-1][1], q)   # the panels show the previous robot again
    session.set_robot(load_preset("planar_2r"))       # a robot that can be shown still changes
    assert session.robot.id == "planar_2r"


def test_numbers_keep_small_values_readable_and_french_decimals():
    from web.display import decimal, number

    assert number(0.00025123, 3) == "2.51e-4"         # a Puma wrist inertia is not 0.000
    assert number(-1e-17, 3) == "0.000" and number(-0.0) == "0.0000"   # float noise still reads 0
    assert number(1.5, 2, comma=True) == "1,50"
    assert decimal("t = 1.5 s", True) == "t = 1,5 s" and decimal("t = 1.5 s", False) == "t = 1.5 s"


def test_a_typed_dhm_table_accepts_french_decimal_commas():
    from web.inputs import dhm_rows

    rows = dhm_rows("1 0 0 0,3 0\n0 0,3 90 0 0\n0,0.25,0,0,0\n0, 0.1, 90, 0, 0", "rows")
    np.testing.assert_allclose(rows, [[1, 0, 0, 0.3, 0], [0, 0.3, 90, 0, 0], [0, 0.25, 0, 0, 0], [0, 0.1, 90, 0, 0]])


def test_slider_ends_and_steps_are_round():
    from web.widgets import slider_range

    assert slider_range(-2.7925, 2.7925, False) == (-160.0, 160.0, 0.5)   # not -159.998464
    low, high, step = slider_range(0.2, 0.8, True)
    assert (low, high) == (0.2, 0.8) and step == pytest.approx(0.0005)


def test_common_model_reasons_reach_the_french_ui_in_french():
    from web.display import reason_text

    class French:
        language = "fr"

    assert reason_text(French(), "q_min must be smaller than q_max") == "q_min doit être inférieur à q_max"
    assert reason_text(French(), "q2 = 3.2 is outside its limits [-2.5, 2.5] (rad or m)") == \
        "q2 = 3,2 est hors de ses butées [-2,5, 2,5] (rad ou m)"
    assert reason_text(None, "q_min must be smaller than q_max") == "q_min must be smaller than q_max"
