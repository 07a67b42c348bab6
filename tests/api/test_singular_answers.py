"""Singular and normalised cases say so: κ = ∞ (JSON null) and the lost direction at a rank-deficient J, the
normalisation of a non-unit quaternion."""
from __future__ import annotations

import math

import numpy as np


def test_stretched_planar_2r_has_infinite_condition_number_and_names_the_lost_direction(client):
    body = client.post("/v1/jacobian", json={"robot": "planar_2r", "q": [0.3, 0.0]}).json()
    assert body["singular"] and body["rank"] == 1
    assert body["condition_number"] is None                      # κ = ∞, never 1 nor NaN
    assert "cannot move along 0.955 v_x + 0.296 v_y" in body["note"]   # along the arm, (cos 0.3, sin 0.3)


def test_regular_jacobian_has_a_finite_condition_number_and_no_note(client):
    body = client.post("/v1/jacobian", json={"robot": "planar_2r", "q": [0.3, 0.8]}).json()
    s = body["singular_values"]
    assert body["condition_number"] == s[0] / s[1] and body["note"] == ""


def test_wrist_singularity_of_the_puma_names_the_lost_rotation(client):
    body = client.post("/v1/jacobian", json={"robot": "puma560", "q": [0.0] * 6}).json()
    assert body["condition_number"] is None and "the tool cannot move along" in body["note"]


def test_a_non_unit_quaternion_is_normalised_and_said_so(client):
    body = client.post("/v1/rotations/convert", json={"from": "quaternion", "value": [2.0, 0.0, 0.0, 0.0],
                                                       "to": "quaternion"}).json()
    np.testing.assert_allclose(body["value"], [1.0, 0.0, 0.0, 0.0])
    assert "norm is 2" in body["note"] and "normalised" in body["note"]
    unit = client.post("/v1/rotations/convert", json={"from": "quaternion", "value": [math.cos(0.2), 0.0, 0.0,
                                                                                        math.sin(0.2)],
                                                       "to": "rpy"}).json()
    assert "normalised" not in unit["note"]
