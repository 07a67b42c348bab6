"""REST: posing exercises, answering them by id or code, and the instructor's results (JSON and CSV)."""
from __future__ import annotations

import csv
import io
import math

import pytest

from server.api.routers.exercises import KEY_VARIABLE

PUMA_Q = [0.3, -0.6, 0.9, 0.2, 0.5, -0.4]


def _pose(client, **body):
    r = client.post("/v1/exercises", json=body)
    assert r.status_code == 201, r.text
    return r.json()


def test_pose_open_by_code_and_answer(client):
    created = _pose(client, robot="planar_2r", kind="det_J", q=[0.0, math.pi / 2], title="det J")
    assert created["id"].startswith("ex-") and len(created["code"]) == 6 and "det J" in created["prompt"]
    shown = client.get(f"/v1/exercises/by-code/{created['code'].lower()}").json()
    assert shown["id"] == created["id"] and shown["question"] == {"q": [0.0, math.pi / 2]}
    assert shown["robot"]["joints"][1]["a"] == 0.4 and "answer" not in shown and shown["robot_id"] == "planar_2r"
    assert client.get(f"/v1/exercises/{created['id']}").json() == shown
    right = client.post(f"/v1/exercises/{created['id']}/answers", json={"answer": 0.12, "student": "Ada"}).json()
    assert right["correct"] and right["wrong"] == [] and right["error"] == pytest.approx(0.0, abs=1e-12)
    wrong = client.post(f"/v1/exercises/{created['id']}/answers", json={"answer": 0.2, "student": "Bob"}).json()
    assert not wrong["correct"] and wrong["wrong"] == ["det J"] and wrong["error"] == pytest.approx(0.08)


def test_mgi_answer_checked_by_the_forward_model(client):
    created = _pose(client, robot="puma560", kind="mgi", q=PUMA_Q)
    shown = client.get(f"/v1/exercises/{created['id']}").json()
    assert "q" not in shown["question"] and len(shown["question"]["T"]) == 4
    ik = client.post("/v1/ik", json={"robot": "puma560", "target": {"T": shown["question"]["T"]},
                                     "method": "analytic"})
    if ik.status_code == 200 and ik.json().get("solutions"):
        for q in ik.json()["solutions"]:
            r = client.post(f"/v1/exercises/{created['id']}/answers", json={"answer": q}).json()
            assert r["correct"] or "outside" in r["feedback"], r
    r = client.post(f"/v1/exercises/{created['id']}/answers", json={"answer": PUMA_Q}).json()
    assert r["correct"]
    r = client.post(f"/v1/exercises/{created['id']}/answers", json={"answer": [0.0] * 6}).json()
    assert not r["correct"] and "misses T" in r["feedback"]


def test_trajectory_exercise_of_the_course(client):
    created = _pose(client, robot="planar_2r", kind="trajectory", q0=[-2, -2], qf=[-1, 2], kv=[1, 2], ka=[2, 2])
    url = f"/v1/exercises/{created['id']}/answers"
    assert client.post(url, json={"answer": {"tf": 3.0, "tau": 1.0}}).json()["correct"]   # ch. 8 §3-2
    assert client.post(url, json={"answer": {"tf": 2.0, "tau": 1.0}}).json()["wrong"] == ["t_f"]


def test_refusals(client):
    r = client.post("/v1/exercises", json={"robot": "planar_2r", "kind": "T_0n"})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "q"]
    r = client.post("/v1/exercises", json={"robot": "planar_2r", "kind": "nope", "q": [0, 0]})
    assert r.status_code == 422
    created = _pose(client, robot="planar_2r", kind="T_0n", q=[0, 0])
    r = client.post(f"/v1/exercises/{created['id']}/answers", json={"answer": [1, 2]})
    assert r.status_code == 422 and "shape" in r.text
    assert client.get("/v1/exercises/by-code/ZZZZZZ").status_code == 404
    assert client.post("/v1/exercises/ex-0000000000000000/answers", json={"answer": 1}).status_code == 404


def test_results_for_the_instructor_only_json_and_csv(client, monkeypatch):
    created = _pose(client, robot="planar_2r", kind="det_J", q=[0.0, math.pi / 2])
    url = f"/v1/exercises/{created['id']}"
    client.post(f"{url}/answers", json={"answer": 0.3, "student": "Bob"})
    client.post(f"{url}/answers", json={"answer": 0.12, "student": "Ada"})
    client.post(f"{url}/answers", json={"answer": 0.5, "student": "Bob"})
    monkeypatch.delenv(KEY_VARIABLE, raising=False)
    r = client.get(f"{url}/results", headers={"X-Instructor-Key": "anything"})
    assert r.status_code == 403 and KEY_VARIABLE in r.json()["detail"] and "environment" in r.json()["detail"]
    monkeypatch.setenv(KEY_VARIABLE, "s3cret")
    assert client.get(f"{url}/results").status_code == 403
    assert client.get(f"{url}/results", headers={"X-Instructor-Key": "wrong"}).status_code == 403
    body = client.get(f"{url}/results", headers={"X-Instructor-Key": "s3cret"}).json()
    assert body["answers"] == 3 and [s["student"] for s in body["students"]] == ["Ada", "Bob"]
    ada, bob = body["students"]
    assert ada["correct"] and ada["attempts"] == 1 and not bob["correct"] and bob["attempts"] == 2
    assert bob["best_error"] == pytest.approx(0.18) and bob["first_correct"] is None
    for kwargs in ({"params": {"format": "csv"}}, {"headers": {"Accept": "text/csv"}}):
        headers = {"X-Instructor-Key": "s3cret", **kwargs.get("headers", {})}
        r = client.get(f"{url}/results", params=kwargs.get("params"), headers=headers)
        assert r.status_code == 200 and r.headers["content-type"].startswith("text/csv")
        rows = list(csv.DictReader(io.StringIO(r.text)))
        assert [(row["student"], row["attempts"], row["correct"]) for row in rows] == [("Ada", "1", "yes"),
                                                                                     ("Bob", "2", "no")]


def test_documented_with_examples(client):
    schemas = client.get("/openapi.json").json()["components"]["schemas"]
    for name in ("ExerciseIn", "AnswerIn", "AnswerOut", "ExerciseOut", "ResultsOut"):
        assert schemas[name]["examples"], name
    assert all(p.get("description") for k, p in schemas["ExerciseIn"]["properties"].items() if k != "robot")
