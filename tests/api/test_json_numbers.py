"""The compiled reader of a JSON body's large array of numbers (server.api.json_numbers): bit for bit the array
orjson and numpy build from the same text, in every spelling JSON allows, and no answer at all (the usual
decoding then judges the body) for anything else."""
from __future__ import annotations

import json

import numpy as np
import orjson
import pytest
from pydantic import TypeAdapter

from server.api.batches import ConfigurationsRequest
from server.api.json_numbers import numbers_of
from server.api.routing import JsonBody

SIZES = ((1, 10**6), (1, 64))
RNG = np.random.default_rng(3)


def as_orjson_reads(body: bytes, key: str = "q") -> np.ndarray:
    return np.array(orjson.loads(body)[key]).astype(np.float64)


def assert_same_bits(a: np.ndarray, b: np.ndarray) -> None:
    assert a.shape == b.shape and a.dtype == b.dtype == np.float64
    assert np.array_equal(a.view(np.int64), b.view(np.int64))           # -0.0 and 0.0 told apart


SPELLINGS = ["0", "-0", "-0.0", "0.0", "0e0", "-0E-5", "1e5", "1E-5", "-2.5e+3", "123456789012345", "1234567890123456",
             "12345678901234567890123", "0.000000000000000000000000001", "1e22", "1e23", "9007199254740993",
             "4.9e-324", "2.4703282292062327e-324", "1.7976931348623157e308", "2.2250738585072014e-308",
             "0.1", "0.30000000000000004", "1e-400", "123.456e-20", "5e-22", "5e-23", "18446744073709551615",
             "100000000000000000000000000000000", "3.141592653589793238462643383279"]


@pytest.mark.parametrize("number", SPELLINGS)
def test_each_spelling_of_a_number_reads_as_orjson_reads_it(number):
    opposite = number[1:] if number.startswith("-") else f"-{number}"
    body = f'{{"q": [[{number}, {opposite}], [{number}, 1]]}}'.encode()
    array, rest = numbers_of(body, "q", SIZES)
    assert_same_bits(array, as_orjson_reads(body))
    assert orjson.loads(rest) == {"q": None}


def test_random_numbers_at_every_precision_and_scale_read_as_orjson_reads_them():
    values = RNG.standard_normal((400, 6)) * 10.0 ** RNG.integers(-320, 300, (400, 6))
    texts = [[f"{v:.{RNG.integers(1, 18)}g}" for v in row] for row in values]
    for body in (orjson.dumps({"robot": "puma560", "q": values}, option=orjson.OPT_SERIALIZE_NUMPY),
                 json.dumps({"q": values.round(4).tolist(), "robot": {"q": [1]}}, indent=2).encode(),
                 ('{"robot":"x","q":[' + ",".join("[" + ",".join(row) + "]" for row in texts) + "] }").encode()):
        array, _ = numbers_of(body, "q", SIZES)
        assert_same_bits(array, as_orjson_reads(body))


def test_the_member_is_found_among_others_and_nested_keys_of_the_same_name_are_not_it():
    body = b' { "robot" : {"q": [[9]], "name": "a \\" q"} , "q" : [ [ 1 , 2 ] , [ 3 , 4 ] ] , "z": "q" } '
    array, rest = numbers_of(body, "q", SIZES)
    assert array.tolist() == [[1.0, 2.0], [3.0, 4.0]]
    assert orjson.loads(rest) == {"robot": {"q": [[9]], "name": 'a " q'}, "q": None, "z": "q"}
    frames, _ = numbers_of(b'{"targets": [[[1, 0], [0, 1]], [[0, 1], [1, 0]]]}', "targets", ((1, 9), (2, 2), (2, 2)))
    assert frames.shape == (2, 2, 2) and frames[1, 0, 1] == 1.0


@pytest.mark.parametrize("body", [
    b'{"q": [[1, 2], [3]]}', b'{"q": [[1, true]]}', b'{"q": []}', b'{"q": [[]]}', b'{"q": [1, 2]}', b'{"q": [[[1]]]}',
    b'{"q": [[1, 2]], "q": [[3, 4]]}', b'{"\\u0071": [[1]]}', b'{"q": [[NaN]]}', b'{"q": [[1e999]]}', b'{"q": [[01]]}',
    b'{"q": [[-01]]}', b'{"q": [[1.]]}', b'{"q": [[.5]]}', b'{"q": [[+1]]}', b'{"q": [[1,]]}', b'{"q": [[1 2]]}',
    b'{"q": [[1],]}', b'{"q": [[-]]}', b'{"q": [[1e]]}', b'{"q": [[1e+]]}', b'{"q": [["1"]]}', b'{"q": [[null]]}',
    b'[[1]]', b'{"q": [[1]]', b'{"q": "[[1]]"}', b'{"robot": "x"}', b'{"q": [[1]] "r": 2}', b'\xef\xbb\xbf{"q": [[1]]}',
])
def test_anything_but_a_plain_array_of_numbers_is_left_to_the_usual_decoding(body):
    assert numbers_of(body, "q", SIZES) is None


def test_sizes_out_of_bounds_are_left_to_the_usual_validation():
    assert numbers_of(b'{"q": [[1, 2, 3]]}', "q", ((1, 9), (1, 2))) is None
    assert numbers_of(b'{"q": [[1], [2], [3]]}', "q", ((1, 2), (1, 9))) is None


def test_a_batch_body_is_decoded_with_its_configurations_as_one_array():
    body = orjson.dumps({"robot": "puma560", "q": RNG.uniform(-3, 3, (1000, 6)).tolist()})
    data, decoded = JsonBody(TypeAdapter(ConfigurationsRequest), arrays={"q": SIZES}).decode(body)
    assert isinstance(data["q"], np.ndarray) and data["robot"] == "puma560"
    assert_same_bits(data["q"], as_orjson_reads(body))
    assert len(decoded) < 40                               # only the rest went through orjson



@pytest.fixture
def shared(monkeypatch):
    """The reader's split in two halves from 64 bytes of array on (2 cores assumed); the halves read, counted."""
    from server.api import json_numbers, threads

    monkeypatch.setattr(json_numbers, "SHARED_FROM", 64)
    monkeypatch.setattr(threads, "cores", lambda: 2)
    reads: list[int] = []
    read = json_numbers._read
    monkeypatch.setattr(json_numbers, "_read", lambda text, depth: reads.append(text.size) or read(text, depth))
    return reads


def test_a_large_array_is_read_in_two_halves_bit_for_bit(shared):
    configurations = RNG.uniform(-3, 3, (501, 6))
    configurations[::7] = -0.0
    body = orjson.dumps({"robot": "puma560", "q": configurations.tolist()})
    array, _ = numbers_of(body, "q", SIZES)
    assert len(shared) == 2 and abs(shared[0] - shared[1]) < 0.05 * len(body)
    assert_same_bits(array, as_orjson_reads(body))
    frames = RNG.normal(size=(33, 4, 4))
    body = orjson.dumps({"targets": frames.tolist()})
    array, _ = numbers_of(body, "targets", ((1, 99), (4, 4), (4, 4)))
    assert len(shared) == 4
    assert_same_bits(array, frames)
    numbers = RNG.normal(size=301)
    array, _ = numbers_of(orjson.dumps({"q": numbers.tolist()}), "q", ((1, 999),))
    assert_same_bits(array, numbers)


@pytest.mark.parametrize("rows", [
    [[1.0, 2.0]] * 20 + [[3.0]] + [[4.0, 5.0]] * 20,          # ragged in the second half
    [[1.0, 2.0]] * 20 + [[3.0, 4.0, 5.0]] * 21,               # the halves agree on nothing but their depth
    [[1.0, 2.0]] * 40 + [[[3.0, 4.0]]],                       # deeper at the end
])
def test_halves_that_do_not_make_one_array_are_left_to_the_usual_decoding(shared, rows):
    assert numbers_of(orjson.dumps({"q": rows}), "q", SIZES) is None
    assert len(shared) >= 1


def test_an_array_spelt_with_spaces_is_read_whole(shared):
    """No compact comma between elements to cut at: one thread reads it, as before."""
    configurations = RNG.uniform(-3, 3, (40, 3))
    body = json.dumps({"q": configurations.tolist()}, indent=1).encode()
    array, _ = numbers_of(body, "q", SIZES)
    assert len(shared) == 1
    assert_same_bits(array, as_orjson_reads(body))
