"""Every field of every request and response schema in the OpenAPI says what it is (its unit, its frame, its
meaning): a reader of /docs finds no bare name."""
from __future__ import annotations

from typing import Any

from server.api.app import create_app


def _schemas_used(openapi: dict[str, Any]) -> set[str]:
    """The component schemas that a request body or a response refers to, transitively."""
    components = openapi["components"]["schemas"]
    todo = [ref for path in openapi["paths"].values() for op in path.values() for ref in _refs(op)]
    seen: set[str] = set()
    while todo:
        name = todo.pop()
        if name not in seen:
            seen.add(name)
            todo.extend(_refs(components[name]))
    return seen


def _refs(node: Any) -> list[str]:
    if isinstance(node, dict):
        own = [node["$ref"].rsplit("/", 1)[-1]] if "$ref" in node else []
        return own + [r for value in node.values() for r in _refs(value)]
    if isinstance(node, list):
        return [r for value in node for r in _refs(value)]
    return []


def _described(field: dict[str, Any], components: dict[str, Any]) -> bool:
    """A field is described by its own description, or by that of the schema it refers to alone."""
    if field.get("description"):
        return True
    ref = field.get("$ref") or next((b["$ref"] for b in field.get("anyOf", []) if "$ref" in b), None)
    return bool(ref and components[ref.rsplit("/", 1)[-1]].get("description"))


#: FastAPI's own schemas of a 422 answer, not ours to describe.
_FASTAPI_OWN = {"HTTPValidationError", "ValidationError"}


def test_every_field_has_a_description():
    openapi = create_app().openapi()
    components = openapi["components"]["schemas"]
    bare = sorted(f"{name}.{field}" for name in _schemas_used(openapi) - _FASTAPI_OWN
                  for field, schema in components[name].get("properties", {}).items()
                  if not _described(schema, components))
    assert bare == []


def test_every_parameter_has_a_description():
    openapi = create_app().openapi()
    bare = [f"{method.upper()} {path} {p['name']}" for path, ops in openapi["paths"].items()
            for method, op in ops.items() for p in op.get("parameters", []) if not p.get("description")]
    assert bare == []
