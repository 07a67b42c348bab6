"""Fuzzing every operation of the OpenAPI schema (schemathesis, valid and invalid requests): no answer is a 5xx,
and every 2xx answer is the schema its route declares (the ContractClient checks it). Bounded: ``FUZZ_EXAMPLES``
requests per operation (``ROBOLAB_FUZZ_EXAMPLES`` to change it), no shrinking, derivations cut at 2 s."""
from __future__ import annotations

import os

import pytest
import schemathesis
from hypothesis import HealthCheck, Phase, assume, settings

from server.api.app import create_app
from server.models.core import limits
from server.storage import RobotStore, use_store
from server.storage.database import SQLiteDatabase
from tests.api.conftest import ContractClient

FUZZ_EXAMPLES = int(os.environ.get("ROBOLAB_FUZZ_EXAMPLES", "4"))
#: Operations whose valid requests are seconds of work each (a workspace sampled at its bound, a derivation up to
#: its time bound): fewer examples.
HEAVY = r"^/v1/(workspace|symbolic/)"

APP = create_app()
schema = schemathesis.openapi.from_asgi("/openapi.json", APP)


@pytest.fixture(scope="module")
def fuzz_client(tmp_path_factory):
    use_store(RobotStore(SQLiteDatabase(tmp_path_factory.mktemp("fuzz") / "robots.sqlite3")))
    patch = pytest.MonkeyPatch()
    patch.setattr(limits, "SYMBOLIC_TIMEOUT_S", 2.0)         # a long derivation says so: its answer is a 200
    with ContractClient(APP, raise_server_exceptions=False) as client:
        yield client
    patch.undo()
    use_store(None)


def _request(case) -> dict:
    kwargs = case.as_transport_kwargs(base_url="http://testserver")
    kwargs.pop("cookies", None)
    if "data" in kwargs:                                      # a text body (the URDF upload): bytes as sent
        data = kwargs.pop("data")
        kwargs["content"] = data.encode() if isinstance(data, str) else data
    return kwargs


def _bounded(examples: int):
    return settings(max_examples=examples, deadline=None, phases=[Phase.explicit, Phase.generate], derandomize=True,
                    suppress_health_check=list(HealthCheck))


def _no_server_error(case, client) -> None:
    kwargs = _request(case)
    response = client.request(kwargs.pop("method"), kwargs.pop("url"), **kwargs)   # 2xx: checked by contract
    assert response.status_code < 500, f"{case.method} {case.formatted_path}: {response.status_code} {response.text[:300]}"


# schemathesis generates no .npy bodies (the batch routes' other media type): tests/api/test_batches.py sends them
@pytest.mark.filterwarnings("ignore:Skipped test cases with unsupported payload media types")
@schema.exclude(path_regex=HEAVY).parametrize()
@_bounded(FUZZ_EXAMPLES)
def test_no_request_is_a_server_error(case, fuzz_client):
    _no_server_error(case, fuzz_client)


@schema.include(path_regex=HEAVY).parametrize()
@_bounded(max(1, FUZZ_EXAMPLES // 2))
def test_no_request_to_a_heavy_operation_is_a_server_error(case, fuzz_client):
    # its valid requests are what tests/api/test_symbolic.py and test_workspace time; here the schema's own
    # examples and invalid requests, which must be refused before any work
    assume(case.meta is None or case.meta.generation.mode.is_negative)
    _no_server_error(case, fuzz_client)
