"""Inputs at the edge of float range are refused with a reason, without a numpy overflow warning and never as
an inf in an answer (two cases the API fuzz test found)."""
import warnings

import numpy as np
import pytest

from server.models.arm.trajectory_joint import sample_times
from server.models.core.errors import ModelInputError
from server.models.mobile.kinematics import steerable_wheel_commands


def test_a_huge_duration_over_a_tiny_step_is_refused_quietly():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ModelInputError) as err:
            sample_times(np.float64(1e300), np.float64(1e-300))      # numpy scalars, as the API passes them
    assert err.value.field == "dt"


def test_a_wheel_radius_too_small_for_finite_spin_rates_is_refused():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ModelInputError) as err:
            steerable_wheel_commands([[1.0, 0.0]], 0.0, 1.0, 1.0, radius=1e-310)
    assert err.value.field == "wheel_radius"
    assert steerable_wheel_commands([[1.0, 0.0]], 0.0, 1.0, 1.0, radius=0.1).spin_rates[0] == pytest.approx(
        2 ** 0.5 / 0.1)
