"""How a large body crosses between the API process and a batch worker (server.api.offload): in a temporary
file, deleted by whoever reads it, and through the pipe when no file can be written."""
from __future__ import annotations

import glob
import os
import tempfile

import numpy as np
import orjson

from server.api import offload
from server.api.offload import BY_FILE_FROM, Parcel, _mapped, _parcel, _unparcel
from server.models.arm.geometric import forward_batch
from server.models.presets import load_preset

RNG = np.random.default_rng(5)


def bodies_left() -> set[str]:
    return set(glob.glob(os.path.join(tempfile.gettempdir(), "robolab-body-*")))


def test_a_small_body_crosses_as_itself_a_large_one_in_a_file_read_once():
    assert _parcel(b"{}") == b"{}" and _parcel([b"{", b"}"]) == b"{}" and _parcel(7) == 7
    data = RNG.bytes(BY_FILE_FROM + 1)
    parcel = _parcel(data)
    assert isinstance(parcel, Parcel) and os.path.getsize(parcel) == len(data)
    assert _unparcel(parcel) == data and not os.path.exists(parcel)
    pieces = [data[:10], memoryview(data)[10:], b"]"]
    parcel = _parcel(pieces)
    assert bytes(_mapped(parcel)) == data + b"]" and not os.path.exists(parcel)


def test_without_a_temporary_file_the_pipe_carries_the_body(monkeypatch):
    data = RNG.bytes(BY_FILE_FROM)

    def no_file(*args, **kwargs):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(tempfile, "mkstemp", no_file)
    assert _parcel([data, b"!"]) == data + b"!"


def test_a_body_that_cannot_be_written_out_leaves_no_file(monkeypatch):
    before = bodies_left()

    class Full:
        def __init__(self, descriptor, mode):
            os.close(descriptor)

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            return False

        def writelines(self, pieces):
            raise OSError(28, "No space left on device")
    monkeypatch.setattr(os, "fdopen", Full)
    data = RNG.bytes(BY_FILE_FROM)
    assert _parcel(data) == data
    assert bodies_left() == before


def test_a_large_batch_crosses_both_ways_in_files_and_leaves_none(client, monkeypatch):
    """20 000 configurations: 2.3 MB up, 6.5 MB down, both over BY_FILE_FROM; its key spelt with an escape, which
    the compiled reader does not take: the batch goes to a worker."""
    before = bodies_left()
    Q = RNG.uniform(-3, 3, (20_000, 6))
    body = orjson.dumps({"robot": "puma560", "q": Q.tolist()}).replace(b'"q"', b'"\\u0071"')
    assert len(body) >= BY_FILE_FROM
    crossed: list[str] = []
    for name in ("_parcel", "_mapped"):
        real = getattr(offload, name)
        monkeypatch.setattr(offload, name, lambda data, real=real, name=name: crossed.append(name) or real(data))
    answer = client.post("/v1/fk/batch", content=body, headers={"content-type": "application/json"})
    assert "_mapped" in crossed                             # the answer came in a file
    assert answer.status_code == 200 and len(answer.content) >= BY_FILE_FROM
    T = np.array(orjson.loads(answer.content)["T"])
    assert np.array_equal(T, forward_batch(load_preset("puma560"), Q))
    assert bodies_left() == before
    assert offload._pool is not None
