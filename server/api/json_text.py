"""A large float64 array of an answer written as JSON text in one compiled pass, without a Python object per
number: the writing counterpart of server.api.json_numbers.

orjson spends most of its time per row of a numpy array: ~100 ms for the (100 000, 4, 4) frames of an FK batch
and ~65 ms more for its (100 000, 3) points. The writer here writes the same bytes as orjson: each number is the
shortest decimal that reads back to the same float64 and, of those, the nearest to it (as Python's ``repr``),
laid out as orjson lays it out: positional for 1e-5 <= |x| < 1e16 ("0.00001", "123.0"), else "d.ddde-7" or
"de+16". It holds no GIL, so that a large array's row blocks are written by a thread per core.

How a number's digits are found. With 10^e <= |x| < 10^(e + 2) (e from x's binary exponent), n + r =
|x|·10^(16 - e) is computed with 10^(16 - e) held as two float64s and the product's rounding error taken exactly
by a fused multiply-add: to within ~1e-14 of a unit, where x's rounding interval (±half its ulp) spans 0.55 to 11
units once n + r is brought into [1e16, 1e17). The nearest decimal of 15 significant digits is taken when it lies
within that interval, else the nearest of 16, else the nearest of 17 (within half a unit: always inside). A
decimal of fewer digits within the interval would also be the nearest of 15 (the interval is under a tenth of a
15-digit step), so the chosen digits without their trailing zeros are the shortest. Where a distance lies within
1e-9 of a unit of the interval's edge or of a midpoint between two decimals (an exact edge: 1e23, or a large
integer; ~6 in 10 000 random float64s), the rounding cannot tell which side it is on, and neither does the writer.

Where it does not write a number (that, 0 and ±1 aside, |x| below 1e-280 or above 1e280, NaN, ±inf: beyond its
table of powers of ten) it writes nothing, and the caller lets orjson write the whole array.
"""
from __future__ import annotations

from fractions import Fraction
from typing import Any

import numba
import numpy as np
from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic

from server.api import threads

_jit = numba.njit(cache=True, nogil=True)
_inline = numba.njit(cache=True, nogil=True, inline="always")
#: |x| the writer writes, but 0.
SMALLEST, LARGEST = 1e-280, 1e280
#: Exponents s of the powers 10^s a number of that range is scaled by: s = 16 - e, e from -281 to 280.
_S_LOW, _S_HIGH = -266, 298


def _byte_address(context, builder, array, index):
    data = context.make_array(array)(context, builder, index[0]).data
    return builder.bitcast(builder.gep(data, [index[1]]), ir.IntType(64).as_pointer())


@intrinsic
def _load_8(typing_context, array, at):
    """The 8 bytes array[at:at + 8] of a uint8 array as one uint64 (unaligned, unchecked)."""
    def codegen(context, builder, signature, args):
        return builder.load(_byte_address(context, builder, signature.args[0], args), align=1)
    return types.uint64(array, at), codegen


@intrinsic
def _fma(typing_context, x, y, z):
    """x·y + z, rounded once (the processor's fused multiply-add, where it has one)."""
    def codegen(context, builder, signature, args):
        return builder.fma(*args)
    return types.float64(types.float64, types.float64, types.float64), codegen


@intrinsic
def _store_8(typing_context, array, at, value):
    """Store the uint64 value in the 8 bytes array[at:at + 8] of a uint8 array (unaligned, unchecked)."""
    def codegen(context, builder, signature, args):
        builder.store(args[2], _byte_address(context, builder, signature.args[0], args), align=1)
        return context.get_dummy_value()
    return types.void(array, at, types.uint64), codegen


def _powers_of_ten() -> np.ndarray:
    """Per s in [_S_LOW, _S_HIGH]: 10^s as hi + lo, hi the nearest float64, lo the nearest to the rest."""
    rows = []
    for s in range(_S_LOW, _S_HIGH + 1):
        exact = Fraction(10) ** s
        hi = float(exact)
        rows.append((hi, float(exact - Fraction(hi))))
    return np.array(rows)


_POWERS = _powers_of_ten()
_MARGIN = 1e-9
_E18, _E17, _E16 = 10 ** 18, 10 ** 17, 10 ** 16
_POW10 = np.array([10 ** k for k in range(18)], np.int64)
_EXPONENT_MASK, _FRACTION_MASK = 0x7FF, (1 << 52) - 1
_ZERO, _DOT, _MINUS, _PLUS, _COMMA, _OPEN, _CLOSE, _E = 48, 46, 45, 43, 44, 91, 93, 101
#: 2^(k - 53), half an ulp of a number in [2^k, 2^(k + 1)), from k = _HALF_ULP_LOW.
_HALF_ULP_LOW = 1100
_HALF_ULP = np.ldexp(1.0, np.arange(-_HALF_ULP_LOW, 1024) - 53)
#: Zeros before a number's digits in the scratch (0.00001 has five), and bytes written past a number's end.
_LEAD, _SLACK = 5, 40


@_inline
def _scaled(a, e):
    """(n, r): a·10^(16 - e) = n + r, n an integer, 0 <= r < 1, to ~1e-14: a times 10^(16 - e) held as
    hi + lo, the product hi·a split exactly into its rounding and its error by a fused multiply-add. Its
    rounding is an integer: the product is 1e16 or more, beyond 2^53."""
    hi = _POWERS[16 - e - _S_LOW, 0]
    product = a * hi
    low = _fma(a, _POWERS[16 - e - _S_LOW, 1], _fma(a, hi, -product))
    carry = np.floor(low)
    return np.int64(product) + np.int64(carry), low - carry


@_inline
def _on_grid(q, f, step, half_up, half_down):
    """Of the grid of ``step`` units, the decimal within x's rounding interval (half_up above it, half_down
    below it, in units), the nearest if two are; q is the grid point below x, f the distance to it. Returns
    (its count of steps, 1); (_, 0) when none is within; (_, -1) when it cannot be told from the rounding of
    n + r (a distance within _MARGIN of the interval's edge, or of the midpoint between two grid points but
    on it: a midpoint goes to the even count)."""
    if f != step / 2 and abs(f - step / 2) < _MARGIN and min(f, step - f) < half_up:
        return q, -1
    if f > step / 2 or (f == step / 2 and q % 2 == 1):
        return q + 1, _inside(step - f, half_up)
    below = _inside(f, half_down)
    if below != 0:
        return q, below
    return q + 1, _inside(step - f, half_up)           # a power of two's interval is twice as wide above


@_inline
def _inside(distance, half):
    if abs(distance - half) < _MARGIN:
        return -1
    return 1 if distance < half else 0


@_inline
def _shortest(n, r, half_up, half_down):
    """(d, its count of digits, where): the decimal of 15, else 16, else 17 significant digits nearest n + r
    (n in [1e16 - 1, 1e17)) within the rounding interval, as in :func:`_on_grid`."""
    q = n // 100
    d, where = _on_grid(q, (n - q * 100) + r, 100.0, half_up, half_down)
    if where != 0:
        return d, 15, where
    q = n // 10
    d, where = _on_grid(q, (n - q * 10) + r, 10.0, half_up, half_down)
    if where != 0:
        return d, 16, where
    d, where = _on_grid(n, r, 1.0, half_up, half_down)
    return d, 17, where


@_inline
def _shortest_plain(n, r, half):
    """:func:`_shortest` for an interval of ±half, in straight-line code: whether a number needs 15, 16 or 17
    digits is a coin toss, and a mispredicted jump costs more than the arithmetic. Also returns d padded with
    zeros to 17 digits; ``clear`` is False when a distance lies within _MARGIN of an edge or a midpoint:
    :func:`_shortest` then judges."""
    q_15 = n // 100
    f_15 = (n - q_15 * 100) + r
    distance_15 = min(f_15, 100.0 - f_15)
    q_16 = n // 10
    f_16 = (n - q_16 * 10) + r
    distance_16 = min(f_16, 10.0 - f_16)
    clear = ((abs(distance_15 - half) >= _MARGIN) & (abs(f_15 - 50.0) >= _MARGIN)
             & (abs(distance_16 - half) >= _MARGIN) & (abs(f_16 - 5.0) >= _MARGIN) & (abs(r - 0.5) >= _MARGIN))
    within_15 = distance_15 < half
    within_16 = distance_16 < half
    d_15 = q_15 + (f_15 > 50.0)
    d_16 = q_16 + (f_16 > 5.0)
    d = n + (r > 0.5)
    padded = d
    digits = 17
    d = d_16 if within_16 else d
    padded = d_16 * 10 if within_16 else padded
    digits = 16 if within_16 else digits
    d = d_15 if within_15 else d
    padded = d_15 * 100 if within_15 else padded
    digits = 15 if within_15 else digits
    return d, padded, digits, clear


@_inline
def _write_number(x, bits, buf, at, scratch):
    """Write the float64 x (its bits given) at buf[at:]; the index after it, or -1 when it is out of range or
    its digits cannot be told (orjson then writes the array). Writes up to _SLACK bytes past its end."""
    buf[at] = _MINUS
    at += bits < 0
    a = abs(x)
    if a == 0.0 or a == 1.0:
        buf[at], buf[at + 1], buf[at + 2] = _ZERO + (a == 1.0), _DOT, _ZERO
        return at + 3
    if not SMALLEST <= a <= LARGEST:
        return -1
    binary = ((bits >> 52) & _EXPONENT_MASK) - 1023     # 2^binary <= a < 2^(binary + 1)
    e = (binary * 78913) >> 18                          # floor(binary·log10 2): 10^e <= a < 10^(e + 2)
    n, r = _scaled(a, e)                                # in [1e16, 1e18), to ~1e-14
    if n >= _E18 or n < _E16 - 1 or (n == _E16 - 1 and r < 0.5):
        return -1
    row = 16 - e - _S_LOW
    half_up = _POWERS[row, 0] * _HALF_ULP[binary + _HALF_ULP_LOW]                   # in units of n
    big = n >= _E17                                     # a >= 10^(e + 1): a unit is ten of n's
    r = (n % 10 + r) * 0.1 if big else r                # within 1e-16 of a unit: far under _MARGIN
    n = n // 10 if big else n
    half_up = half_up * 0.1 if big else half_up
    e += big
    if (bits & _FRACTION_MASK) != 0:
        d, padded, digits, clear = _shortest_plain(n, r, half_up)
    else:
        clear = False
    if not clear:
        half_down = half_up / 2 if (bits & _FRACTION_MASK) == 0 else half_up   # a power of two's
        d, digits, where = _shortest(n, r, half_up, half_down)
        if where != 1:
            return -1
        padded = d * _POW10[17 - digits]
    if d == _POW10[digits]:                              # 9.99…9 rounded up to 10
        d //= 10
        padded //= 10
        e += 1
    while d % 10 == 0:
        d //= 10
        digits -= 1
    _seventeen_digits(padded, scratch)
    if e < -5 or e >= 16:
        return _scientific(digits, e, buf, at, scratch)
    return _positional(digits, e, buf, at, scratch)


@_inline
def _eight_digits(v):
    """The 8 decimal digits of v (0 <= v < 10^8) as ASCII in one uint64, the first in its lowest byte (as it is
    stored): v splits into halves of 4 digits in 32-bit lanes, each into 2 + 2 in 16-bit lanes, each into
    1 + 1 in bytes, every lane at once (a quotient by 100 or 10 as a product and a shift, exact below 10^4
    and 10^2)."""
    high = v // 10_000
    x = np.uint64(high) | (np.uint64(v - high * 10_000) << np.uint64(32))
    hundreds = ((x * np.uint64(10486)) >> np.uint64(20)) & np.uint64(0x0000007F0000007F)
    x = hundreds | ((x - hundreds * np.uint64(100)) << np.uint64(16))
    tens = ((x * np.uint64(103)) >> np.uint64(10)) & np.uint64(0x000F000F000F000F)
    x = tens | ((x - tens * np.uint64(10)) << np.uint64(8))
    return x + np.uint64(0x3030303030303030)


@_inline
def _seventeen_digits(d, scratch):
    """Write d (10^16 <= d < 10^17) as 17 digits in scratch[_LEAD:_LEAD + 17]."""
    high = d // 100_000_000
    first = high // 100_000_000
    scratch[_LEAD] = _ZERO + first
    _store_8(scratch, _LEAD + 1, _eight_digits(high - first * 100_000_000))
    _store_8(scratch, _LEAD + 9, _eight_digits(d - high * 100_000_000))


@_inline
def _positional(digits, e, buf, at, scratch):
    """Write ddd.ddd, 0.000ddd or ddd000.0 (-5 <= e < 16) from the digits in scratch, which has zeros on both
    sides of them: the integer part and the fraction are both plain slices of it, whatever e."""
    whole = max(e + 1, 1)
    start = _LEAD + e + 1 - whole
    _store_8(buf, at, _load_8(scratch, start))
    _store_8(buf, at + 8, _load_8(scratch, start + 8))
    buf[at + whole] = _DOT
    start = _LEAD + e + 1
    at += whole + 1
    _store_8(buf, at, _load_8(scratch, start))
    _store_8(buf, at + 8, _load_8(scratch, start + 8))
    _store_8(buf, at + 16, _load_8(scratch, start + 16))
    return at + max(digits - e - 1, 1)


@_inline
def _scientific(digits, e, buf, at, scratch):
    """Write d.ddde-7 or de+16 from the digits in scratch."""
    buf[at] = scratch[_LEAD]
    if digits > 1:
        buf[at + 1] = _DOT
        for k in range(1, digits):
            buf[at + 1 + k] = scratch[_LEAD + k]
        at += digits + 1
    else:
        at += 1
    buf[at] = _E
    buf[at + 1] = _MINUS if e < 0 else _PLUS
    power = abs(e)
    width = 1 if power < 10 else (2 if power < 100 else 3)
    for k in range(width - 1, -1, -1):
        buf[at + 2 + k] = _ZERO + power % 10
        power //= 10
    return at + 2 + width


@_jit
def write_array(values, bits, shape, buf):
    """Write values (flat, C order; bits: the same memory as int64) as JSON arrays nested to ``shape`` into
    buf. Returns the bytes written, or -1 when a value is out of range (then buf holds nothing of use).

    Row by row of the last dimension: its numbers and their commas, then the brackets that close and open
    after it, counted on the outer levels (once a row, not once a number)."""
    depth = shape.size
    width = shape[depth - 1]
    index = np.zeros(depth, np.int64)                   # the row's place on each outer level
    scratch = np.full(_LEAD + 17 + 32, _ZERO, np.uint8)
    at = 0
    for _ in range(depth):
        buf[at] = _OPEN
        at += 1
    for row in range(values.size // width):
        for i in range(row * width, row * width + width):
            at = _write_number(values[i], bits[i], buf, at, scratch)
            if at < 0:
                return -1
            buf[at] = _COMMA
            at += 1
        buf[at - 1] = _CLOSE                            # the row's last comma
        closed = 1
        level = depth - 2
        while level >= 0:
            index[level] += 1
            if index[level] < shape[level]:
                break
            index[level] = 0
            buf[at] = _CLOSE
            at += 1
            closed += 1
            level -= 1
        if level >= 0:
            buf[at] = _COMMA
            at += 1
            for _ in range(closed):
                buf[at] = _OPEN
                at += 1
    return at


#: Bytes a number takes at most ("-0.0000" and 17 digits, or "-d." 16 digits "e-280") and its comma.
_NUMBER_BYTES = 25
#: Numbers written per task: an array of more is written in row blocks of about this many, shared out between
#: a thread per core (the writer holds no GIL). A block's buffer then takes 4 MB or more, which numpy backs by
#: huge pages: the first writes to fresh memory cost a fault per 4 kB page otherwise (~30 ms for an FK batch).
PER_TASK = 250_000
def _text(array: np.ndarray) -> memoryview | None:
    """The JSON text of a C-contiguous float64 array, or None (a value out of range)."""
    values = array.reshape(-1)
    brackets = 2 * int(sum(np.prod(array.shape[:k]) for k in range(array.ndim)))
    buf = np.empty(values.size * _NUMBER_BYTES + brackets + _SLACK, np.uint8)
    size = write_array(values, values.view(np.int64), np.array(array.shape, np.int64), buf)
    return None if size < 0 else buf.data[:size]


def _written(array: Any) -> bool:
    return isinstance(array, np.ndarray) and array.dtype == np.float64 and array.ndim > 0 and array.size > 0


def arrays_text(arrays: list[Any]) -> list[list[memoryview | bytes] | None]:
    """Per array, its JSON text (nested lists, as orjson writes it) in pieces to be joined; None for an array the
    writer does not take: not float64, no dimension or an empty one, a value out of its range (NaN, ±inf,
    beyond 1e±280). The arrays' row blocks are written together, on the pool's threads when there are several."""
    blocks: list[list[np.ndarray]] = []
    for array in arrays:
        if not _written(array):
            blocks.append([])
            continue
        array = np.ascontiguousarray(array)
        blocks.append(np.array_split(array, max(1, min(len(array), array.size // PER_TASK))))
    tasks = [block for parts in blocks for block in parts]
    texts = iter(list(threads.pool().map(_text, tasks)) if len(tasks) > 1 else [_text(block) for block in tasks])
    answers: list[list[memoryview | bytes] | None] = []
    for parts in blocks:
        written = [text for text in (next(texts) for _ in parts) if text is not None]
        if not parts or len(written) < len(parts):
            answers.append(None)
            continue
        pieces: list[memoryview | bytes] = [written[0][:-1]]     # each block's rows, without its brackets
        for text in written[1:]:
            pieces += [b",", text[1:-1]]
        answers.append([*pieces, b"]"])
    return answers


def load() -> None:
    """Compile the writer, or load it from numba's cache (at a process's start)."""
    arrays_text([np.array([[0.5, -1e-7], [1e16, 0.0]])])
