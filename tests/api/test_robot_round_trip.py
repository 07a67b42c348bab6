"""The answer of GET /v1/robots/{id} posts back as an inline robot as it stands, and describes the same robot."""
from __future__ import annotations

import numpy as np
import pytest

from server.models.presets import list_presets

_PRESETS = [p["id"] for p in list_presets()]


@pytest.mark.parametrize("robot_id", _PRESETS)
def test_every_preset_round_trips_inline(client, robot_id):
    described = client.get(f"/v1/robots/{robot_id}")
    assert described.status_code == 200
    inline = described.json()
    q = [0.1] * inline["dof"]
    by_id = client.post("/v1/fk", json={"robot": robot_id, "q": q})
    by_value = client.post("/v1/fk", json={"robot": inline, "q": q})
    assert by_value.status_code == 200, by_value.text
    assert np.allclose(by_value.json()["T"], by_id.json()["T"], atol=1e-12)


def test_saving_the_answer_back_drops_the_read_only_fields(client):
    inline = client.get("/v1/robots/planar_2r").json()
    saved = client.post("/v1/robots", json={"robot": inline})
    assert saved.status_code == 201, saved.text
    again = client.get(f"/v1/robots/{saved.json()['id']}").json()
    assert again["id"] == saved.json()["id"] and again["joints"] == inline["joints"]


def test_a_misspelt_field_is_still_refused(client):
    inline = client.get("/v1/robots/planar_2r").json() | {"jionts": []}
    assert client.post("/v1/fk", json={"robot": inline, "q": [0.0, 0.0]}).status_code == 422
