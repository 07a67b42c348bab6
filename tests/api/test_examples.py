"""Every operation of /docs has a sentence for a summary, every operation with a body has named whole-body
examples, and each example is a question the API answers with a 2xx (a reader's first "Try it out" works)."""
from __future__ import annotations

import re

import pytest

from server.api.app import create_app

_OPENAPI = create_app().openapi()
_BODIES = [(method, path, op) for path, ops in _OPENAPI["paths"].items() for method, op in ops.items()
           if "requestBody" in op]
_EXAMPLES = [pytest.param(method, path, media, name, example["value"], id=f"{method} {path} {name}")
             for method, path, op in _BODIES for media, content in op["requestBody"]["content"].items()
             for name, example in content.get("examples", {}).items()]


def test_every_summary_is_a_sentence():
    summaries = {f"{m} {p}": op.get("summary", "") for p, ops in _OPENAPI["paths"].items() for m, op in ops.items()}
    not_sentences = {op: s for op, s in summaries.items()
                     if not re.fullmatch(r"[A-Z].* .*\.", s) or len(s.split()) < 4}
    assert not_sentences == {}


@pytest.mark.parametrize("method, path, op", [pytest.param(*b, id=f"{b[0]} {b[1]}") for b in _BODIES])
def test_every_body_has_named_examples(method, path, op):
    examples = [name for content in op["requestBody"]["content"].values() for name in content.get("examples", {})]
    assert examples, f"{method} {path} has no whole-body example"


def test_no_description_prints_a_constant_name():
    text = str(_OPENAPI)
    assert re.findall(r"\bMAX_[A-Z_]+\b", text) == []


@pytest.fixture(scope="module")
def exercise_id(client):
    example = _OPENAPI["paths"]["/v1/exercises"]["post"]["requestBody"]["content"]["application/json"]
    created = client.post("/v1/exercises", json=next(iter(example["examples"].values()))["value"])
    assert created.status_code == 201, created.text
    return created.json()["id"]


@pytest.mark.parametrize("method, path, media, name, value", _EXAMPLES)
def test_each_example_is_answered(client, request, method, path, media, name, value):
    if "{exercise_id}" in path:
        path = path.replace("{exercise_id}", request.getfixturevalue("exercise_id"))
    if "json" in media:
        response = client.request(method.upper(), path, json=value)
    else:
        response = client.request(method.upper(), path, content=value.encode(), headers={"content-type": media})
    assert 200 <= response.status_code < 300, f"{name}: {response.status_code} {response.text[:500]}"
