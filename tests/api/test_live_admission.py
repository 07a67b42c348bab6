"""Against a live uvicorn on 127.0.0.1: /health stays fast while 40 symbolic derivations and 4 batches of 100 000
configurations are in flight (expensive work is admitted or refused 503 with Retry-After, never queued forever),
and an error leaves the connection open for the next request."""
from __future__ import annotations

import http.client

import pytest

from tests.api.live_load import peak_rss_mb, run_load, start_api

HEALTH_P99_MS = 100.0


@pytest.fixture(scope="module")
def live_api():
    proc, port = start_api()
    yield proc, port
    proc.terminate()
    try:
        proc.wait(20)
    except Exception:
        proc.kill()


@pytest.fixture(scope="module")
def loaded(live_api):
    proc, port = live_api
    return run_load(port), peak_rss_mb(proc.pid)


def test_expensive_work_is_admitted_or_refused_with_retry_after(loaded):
    result, rss_mb = loaded
    for kind, statuses in result.statuses.items():
        assert statuses and set(statuses) <= {200, 503}, (kind, statuses)
    assert 503 in result.statuses["symbolic"]                   # 40 at once are more than it admits
    assert 200 in result.statuses["symbolic"] and 200 in result.statuses["batch"]
    assert result.refusals_without_retry_after == 0
    assert rss_mb < 2000


def test_health_stays_fast_under_symbolic_and_batch_load(loaded):
    result, _ = loaded
    assert result.p(0.99) < HEALTH_P99_MS, f"/health p99 {result.p(0.99):.1f} ms"


@pytest.mark.parametrize("bad", [b'{"robot": "planar_2r", "q": [true]}', b"[" * 5000, b"\xff\xfe{", b"{"])
def test_an_error_leaves_the_connection_open(live_api, bad):
    _, port = live_api
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    conn.request("POST", "/v1/fk", bad, {"Content-Type": "application/json"})
    refused = conn.getresponse()
    refused.read()
    assert refused.status == 422 and refused.getheader("connection") != "close"
    conn.request("GET", "/health")                       # same connection: not reset
    assert conn.getresponse().status == 200
    conn.close()
