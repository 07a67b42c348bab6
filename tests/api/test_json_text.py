"""The compiled writer of an answer's large float64 arrays (server.api.json_text): byte for byte the text orjson
writes (the shortest decimal that reads back as the same float64, the nearest of those, orjson's layout), and no
text at all for what it does not take, which orjson then writes."""
from __future__ import annotations

import numpy as np
import orjson
import pytest

from server.api import json_text
from server.api.json_text import arrays_text
from server.api.responses import NumpyJSONResponse, json_pieces
from server.models.arm.geometric import forward_batch
from server.models.presets import load_preset

NUMPY = orjson.OPT_SERIALIZE_NUMPY
RNG = np.random.default_rng(11)


def written(array: np.ndarray) -> bytes | None:
    (pieces,) = arrays_text([array])
    return None if pieces is None else b"".join(pieces)


def orjson_text(array: np.ndarray) -> bytes:
    return orjson.dumps(np.ascontiguousarray(array), option=NUMPY)


#: Numbers at the edges of each layout and digit count: orjson's positional range [1e-5, 1e16), the 15, 16 and 17
#: significant digits, a power of two (its interval twice as wide above), a midpoint between two 17-digit decimals
#: (1278675322477191.75: to the even one), 0.1 + 0.2, the writer's range ends.
EDGES = [0.0, -0.0, 1.0, -1.0, 0.5, 0.1, 0.2, 0.30000000000000004, 1 / 3, 2 / 3, 1e-5, 9.999999999999999e-06,
         1.0000000000000001e-05, 0.00001234, 1e15, 9999999999999998.0, 1e16, 1.5e16, 1e17, 123456789012345678.0,
         2.0 ** 52, 2.0 ** 53, 2.0 ** 60, 2.0 ** -25, 2.0 ** -921, 2.0 ** 800, 1e-7, 1.2345678e-7, 12345.678,
         1278675322477191.75, 6.123233995736766e-17, 1.2246467991473532e-16, np.pi, np.e, 1e-280, 1e280,
         np.nextafter(1e-280, 1.0), np.nextafter(1e280, 0.0), 5e-324 * 0 + 4.4e-16, 123.0, 1e22, 1e21, 1e-6]


def test_each_edge_number_is_written_as_orjson_writes_it():
    array = np.array(EDGES + [-x for x in EDGES])
    assert written(array) == orjson_text(array)


@pytest.mark.parametrize("power", range(-279, 280, 7))
def test_powers_of_ten_and_their_neighbours_are_written_as_orjson_writes_them(power):
    x = 10.0 ** power
    array = np.array([x, np.nextafter(x, 0.0), np.nextafter(x, np.inf), 3 * x, 7.000000000000001 * x])
    assert written(array) == orjson_text(array)


def test_an_fk_batch_is_written_as_orjson_writes_it_and_reads_back_bit_for_bit():
    Q = RNG.uniform(-3, 3, (30_000, 6)).round(6)
    T = forward_batch(load_preset("puma560"), Q)
    for array in (T, T[:, :3, 3], T.reshape(-1, 16), T.reshape(-1)):
        text = written(array)
        assert text == orjson_text(array)
        back = np.array(orjson.loads(text))
        assert np.array_equal(back.view(np.int64), np.ascontiguousarray(array).view(np.int64))


def test_random_numbers_of_every_magnitude_are_orjson_s_or_left_to_it():
    """A random float64 of the writer's range: its decimal cannot be told from its rounding interval's edge or a
    midpoint for ~6 in 10 000 (large integers mostly): the writer leaves those to orjson; every other is orjson's."""
    bits = RNG.integers(0, 2 ** 63, 400_000, dtype=np.int64)
    numbers = bits.view(np.float64)
    numbers = numbers[(np.abs(numbers) >= json_text.SMALLEST) & (np.abs(numbers) <= json_text.LARGEST)]
    numbers = np.where(RNG.random(numbers.size) < 0.5, -numbers, numbers)
    sample = numbers[:20_000]
    taken = np.array([written(sample[k:k + 1]) is not None for k in range(sample.size)])
    assert taken.mean() > 0.998
    assert written(sample[taken]) == orjson_text(sample[taken])
    plain = numbers[np.abs(numbers) < 1e15]                 # no integer of 16 digits or more: none left to orjson
    assert written(plain) == orjson_text(plain)


def test_decimals_of_every_length_are_written_as_orjson_writes_them():
    digits = RNG.integers(1, 10 ** 15, 200_000) / 10.0 ** RNG.integers(0, 22, 200_000)
    assert written(digits) == orjson_text(digits)


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf, 1e300, -1e-300, 5e-324, 1e23])
def test_a_number_the_writer_does_not_take_leaves_the_whole_array_to_orjson(value):
    """Out of its range (NaN, ±inf, beyond 1e±280), or a decimal exactly on its interval's edge (1e23)."""
    array = RNG.normal(size=(5000, 3))
    array[1234, 2] = value
    assert written(array) is None
    content = {"T": array, "n": 3}
    assert NumpyJSONResponse(content).body == orjson.dumps(content, option=NUMPY)


@pytest.mark.parametrize("shape", [(1,), (7,), (3, 1), (1, 1, 1), (600_001,), (250_001, 2), (70_000, 4, 4),
                                   (2, 300_000), (1, 1, 260_000)])
def test_every_shape_and_its_blocks_are_joined_as_one_array(shape, monkeypatch):
    monkeypatch.setattr(json_text, "PER_TASK", 100_000)
    array = RNG.normal(size=shape)
    assert written(array) == orjson_text(array)


@pytest.mark.parametrize("array", [np.zeros((0, 3)), np.zeros(5, np.float32), np.arange(6), np.array(2.5),
                                   np.array([True, False]), [1.0, 2.0]])
def test_what_is_no_float64_array_with_numbers_is_not_taken(array):
    assert arrays_text([array]) == [None]


def test_an_answer_with_large_arrays_is_orjson_s_text_whatever_writes_it():
    T = RNG.normal(size=(2000, 4, 4))
    content = {"positions": T[:, :3, 3], "T": T, "small": np.array([1.5, 2.0]), "name": "x é", "ok": [True, None],
               "J": RNG.normal(size=(800, 6, 6)).astype(np.float32)}
    expected = orjson.dumps({**content, "positions": T[:, :3, 3].copy()}, option=NUMPY)
    assert NumpyJSONResponse(content).body == expected
    assert b"".join(json_pieces(content)) == expected
    assert NumpyJSONResponse({1: T}).body == orjson.dumps({1: T}, option=NUMPY | orjson.OPT_NON_STR_KEYS)


def test_the_compiled_pieces_are_orjson_s_or_none_before_orjson_writes():
    """JSONPieces.compiled, for a thread of the API process: orjson's text when json_text writes every large array,
    None when it would leave one to orjson (the batch then goes to a worker)."""
    from server.api.responses import JSONPieces

    T = RNG.normal(size=(2000, 4, 4))
    answer = JSONPieces.compiled({"positions": T[:, :3, 3], "T": T})
    assert answer is not None
    assert b"".join(answer.pieces) == orjson.dumps({"positions": T[:, :3, 3].copy(), "T": T}, option=NUMPY)
    T[7, 1, 2] = np.nan
    assert JSONPieces.compiled({"positions": T[:, :3, 3], "T": T}) is None
    assert b"".join(JSONPieces.of({"T": T}).pieces) == orjson.dumps({"T": T}, option=NUMPY)
