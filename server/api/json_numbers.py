"""A JSON body's large array of numbers (a batch of 100 000 configurations), read without a Python object per
number.

orjson makes a Python float of each number and a list of each row (~190 ms for 600 000 numbers, with numpy's
conversion); the compiled reader here reads one top-level member's nested array of numbers into a float64
array in one pass over its bytes, and the rest of the body is decoded as before. It follows JSON's grammar
(RFC 8259) and gives up on anything else: a string, a boolean, NaN, an empty or ragged array, a key spelt with
an escape or given twice. The member then goes the usual way, with its precise errors.

The array is bit for bit the one orjson and numpy build. A number of at most 15 significant digits with a
decimal exponent within ±22 is the exact integer of its digits times (or over) an exact power of ten: one
correctly rounded IEEE operation (Clinger's fast path). Any other number is read by the C library's ``strtod``,
correctly rounded too (in the "C" numeric locale, which Python keeps unless told otherwise: under another, the
reader gives up); an integer literal of value 0 is +0.0, as orjson's integer 0 becomes.
"""
from __future__ import annotations

import locale

import numba
import numpy as np

from server.api import threads

_jit = numba.njit(cache=True, nogil=True)
#: double strtod(const char *text, char **end), the addresses passed as integers (the same registers).
_strtod = numba.types.ExternalFunction("strtod", numba.float64(numba.intp, numba.intp))
#: 10^0 … 10^22: the powers of ten a float64 holds exactly.
_POW10 = np.array([10.0 ** k for k in range(23)])
_FAST_DIGITS = 15
_SPACE, _TAB, _LF, _CR = 32, 9, 10, 13
_QUOTE, _BACKSLASH, _COMMA, _COLON = 34, 92, 44, 58
_OPEN, _CLOSE, _OPEN_OBJECT, _CLOSE_OBJECT = 91, 93, 123, 125
_MINUS, _PLUS, _DOT, _ZERO, _NINE = 45, 43, 46, 48, 57


@_jit
def _skip_space(buf, i):
    while i < buf.size and (buf[i] == _SPACE or buf[i] == _TAB or buf[i] == _LF or buf[i] == _CR):
        i += 1
    return i


@_jit
def _after_string(buf, i):
    """The index after the string opened at buf[i] (a quote), or -1."""
    i += 1
    while i < buf.size:
        if buf[i] == _BACKSLASH:
            i += 2
        elif buf[i] == _QUOTE:
            return i + 1
        else:
            i += 1
    return -1


@_jit
def _after_value(buf, i):
    """The index after the value starting at buf[i], or -1: its extent only (orjson judges the rest)."""
    if buf[i] == _QUOTE:
        return _after_string(buf, i)
    if buf[i] == _OPEN or buf[i] == _OPEN_OBJECT:
        depth = 0
        while i < buf.size:
            c = buf[i]
            if c == _QUOTE:
                i = _after_string(buf, i)
                if i < 0:
                    return -1
                continue
            if c == _OPEN or c == _OPEN_OBJECT:
                depth += 1
            elif c == _CLOSE or c == _CLOSE_OBJECT:
                depth -= 1
                if depth == 0:
                    return i + 1
            i += 1
        return -1
    while i < buf.size and buf[i] != _COMMA and buf[i] != _CLOSE_OBJECT and buf[i] != _CLOSE and buf[i] > _SPACE:
        i += 1
    return i


@_jit
def member_span(buf, key):
    """(start, stop) of the value of the top-level member ``key`` (bytes, no escape) of the object in buf, or
    (-1, -1): not an object, no such member, a key with an escape, the member twice."""
    i = _skip_space(buf, 0)
    if i >= buf.size or buf[i] != _OPEN_OBJECT:
        return -1, -1
    i = _skip_space(buf, i + 1)
    start = stop = -1
    while i < buf.size and buf[i] == _QUOTE:
        end = _after_string(buf, i)
        if end < 0:
            return -1, -1
        same = end - i - 2 == key.size
        for k in range(i + 1, end - 1):
            if buf[k] == _BACKSLASH:
                return -1, -1
            if same and buf[k] != key[k - i - 1]:
                same = False
        i = _skip_space(buf, end)
        if i >= buf.size or buf[i] != _COLON:
            return -1, -1
        i = _skip_space(buf, i + 1)
        if i >= buf.size:
            return -1, -1
        value = i
        i = _after_value(buf, i)
        if i < 0:
            return -1, -1
        if same:
            if start >= 0:
                return -1, -1
            start, stop = value, i
        i = _skip_space(buf, i)
        if i < buf.size and buf[i] == _CLOSE_OBJECT:
            return start, stop
        if i >= buf.size or buf[i] != _COMMA:
            return -1, -1
        i = _skip_space(buf, i + 1)
    return -1, -1


@_jit
def _number(buf, i, stop):
    """The JSON number at buf[i:]: (index after it, value, exact); exact False when ``float`` must read it;
    index -1 when it is no JSON number."""
    negative = buf[i] == _MINUS
    if negative:
        i += 1
    if i >= stop or not _ZERO <= buf[i] <= _NINE:
        return -1, 0.0, False
    mantissa, digits, exponent, integer = 0, 0, 0, True
    if buf[i] == _ZERO:
        i += 1
    else:
        while i < stop and _ZERO <= buf[i] <= _NINE:
            digits += 1
            if digits <= _FAST_DIGITS:
                mantissa = mantissa * 10 + (buf[i] - _ZERO)
            else:
                exponent += 1
            i += 1
    if i < stop and buf[i] == _DOT:
        integer = False
        i += 1
        if i >= stop or not _ZERO <= buf[i] <= _NINE:
            return -1, 0.0, False
        while i < stop and _ZERO <= buf[i] <= _NINE:
            if digits > 0 or buf[i] != _ZERO:
                digits += 1
            if digits <= _FAST_DIGITS:
                mantissa = mantissa * 10 + (buf[i] - _ZERO)
                exponent -= 1
            i += 1
    if i < stop and (buf[i] == 101 or buf[i] == 69):          # e, E
        integer = False
        i += 1
        sign = 1
        if i < stop and (buf[i] == _PLUS or buf[i] == _MINUS):
            sign = -1 if buf[i] == _MINUS else 1
            i += 1
        if i >= stop or not _ZERO <= buf[i] <= _NINE:
            return -1, 0.0, False
        power = 0
        while i < stop and _ZERO <= buf[i] <= _NINE:
            power = min(power * 10 + (buf[i] - _ZERO), 100000)
            i += 1
        exponent += sign * power
    if mantissa == 0 and digits == 0:
        return i, (0.0 if integer or not negative else -0.0), True
    if digits > _FAST_DIGITS or not -22 <= exponent <= 22:
        return i, 0.0, False
    value = mantissa * _POW10[exponent] if exponent >= 0 else mantissa / _POW10[-exponent]
    return i, (-value if negative else value), True


@_jit
def read_numbers(buf, start, stop, shape, out):
    """Read the array buf[start:stop], nested shape.size deep, of numbers into out (flat, C order) and its size
    per level into shape. Returns how many numbers it read, or -1 when it is not such an array: another value,
    an empty or ragged level, a level deeper or shallower than shape."""
    depth = shape.size
    for k in range(depth):
        shape[k] = -1
    count = np.zeros(depth + 1, np.int64)
    end_of = np.zeros(1, np.intp)
    level, n, i, value_done = 0, 0, start, False
    while True:
        i = _skip_space(buf, i)
        if i >= stop:
            return -1
        c = buf[i]
        if c == _OPEN:
            if value_done or level == depth:
                return -1
            level += 1
            count[level] = 0
            i += 1
        elif c == _CLOSE:
            if not value_done or level == 0:
                return -1
            size = count[level]
            if shape[level - 1] == -1:
                shape[level - 1] = size
            elif shape[level - 1] != size:
                return -1
            level -= 1
            i += 1
            if level == 0:
                return n if i == stop else -1
            count[level] += 1
        elif c == _COMMA:
            if not value_done:
                return -1
            value_done = False
            i += 1
            continue
        else:
            if value_done or level != depth or n == out.size:
                return -1
            end, value, exact = _number(buf, i, stop)
            if end < 0:
                return -1
            if not exact:
                value = _strtod(buf.ctypes.data + i, end_of.ctypes.data)
                if end_of[0] != buf.ctypes.data + end:
                    return -1
            out[n] = value
            n += 1
            count[level] += 1
            i = end
        value_done = c != _OPEN


@_jit
def top_level_comma(buf, start, stop, depth):
    """The index of a comma between two elements of the array buf[start:stop] (nested ``depth`` deep), found
    from its middle on, spelt as compact JSON spells it: ``depth - 1`` closing brackets, the comma, as many
    opening ones (between two elements, and nowhere else in such an array). -1 when there is none."""
    brackets = depth - 1
    for i in range((start + stop) // 2, stop - brackets):
        if buf[i] != _COMMA or i - brackets <= start:
            continue
        found = True
        for k in range(1, brackets + 1):
            if buf[i - k] != _CLOSE or buf[i + k] != _OPEN:
                found = False
                break
        if found:
            return i
    return -1


_OPENING, _CLOSING = np.array([_OPEN], np.uint8), np.array([_CLOSE], np.uint8)
#: Bytes of an array's text from which two threads read it, a half each (cut at a comma between elements).
SHARED_FROM = 1 << 20


def _read(text: np.ndarray, depth: int) -> tuple[np.ndarray, list[int]] | None:
    """The numbers of the array ``text`` (the whole of it) and its size per level, or None."""
    shape = np.empty(depth, np.int64)
    out = np.empty(text.size // 2 + 1)              # a number and its separator take two bytes at least
    n = read_numbers(text, 0, text.size, shape, out)
    return None if n < 0 else (out[:n], shape.tolist())       # out's pages past n were never touched


def _read_array(buf: np.ndarray, start: int, stop: int, depth: int) -> np.ndarray | None:
    """The array buf[start:stop] read, as a float64 array of its shape; None when it is no such array. A large
    one is read in two halves at once, each an array of its own: a top-level comma splits the text into two
    arrays exactly when the whole is one, and the halves must agree on every size but the first."""
    cut = top_level_comma(buf, start, stop, depth) if stop - start >= SHARED_FROM and threads.cores() > 1 else -1
    if cut < 0:
        read = _read(buf[start:stop], depth)
        return None if read is None else read[0].reshape(read[1])
    halves = [np.concatenate((buf[start:cut], _CLOSING)), np.concatenate((_OPENING, buf[cut + 1:stop]))]
    first, second = threads.pool().map(_read, halves, [depth, depth])
    if first is None or second is None or first[1][1:] != second[1][1:]:
        return None
    return np.concatenate((first[0], second[0])).reshape([first[1][0] + second[1][0], *first[1][1:]])


def numbers_of(body: bytes, key: str, bounds: tuple[tuple[int, int], ...]) -> tuple[np.ndarray, bytes] | None:
    """The top-level member ``key`` of the JSON object ``body`` read as a float64 array, nested len(bounds) deep
    with each size within its (low, high), and the body with that member's value replaced by ``null``; None
    when the member is no such array (the usual decoding then judges it)."""
    if locale.localeconv()["decimal_point"] != ".":
        return None
    buf = np.frombuffer(body, dtype=np.uint8)
    start, stop = member_span(buf, np.frombuffer(key.encode(), dtype=np.uint8))
    if start < 0 or body[start] != _OPEN:
        return None
    array = _read_array(buf, start, stop, len(bounds))
    if array is None or not all(low <= size <= high for size, (low, high) in zip(array.shape, bounds)):
        return None
    if not np.isfinite(array).all():                 # beyond ±1.8e308: the usual path names it
        return None
    return array, body[:start] + b"null" + body[stop:]


def load() -> None:
    """Compile the reader, or load it from numba's cache, with its strtod path (at a process's start)."""
    numbers_of(b'{"q": [[0.5, 1e-300]]}', "q", ((1, 1), (2, 2)))
