"""Float tables as CSV text in bulk, character for character as ``"%.<digits>g"`` formats
each value (what ``numpy.savetxt(fmt="%.10g", delimiter=",")`` writes), compiled.

Each value is scaled by a power of ten held as a double-double (exact to about 2^-106),
rounded to ``digits`` significant digits and printed the way C's and Python's ``%g`` print
it (fixed notation for decimal exponents -4 to digits - 1, else ``d.ddde+XX``; trailing
zeros and a bare point dropped). A value whose scaled fraction lies within 1e-9 of a
rounding tie, or outside 1e-280..1e280 in magnitude, is left to Python's own ``%``
formatting (its row is formatted there), so the text is always exactly Python's.
"""

from __future__ import annotations

import codecs
import math
from fractions import Fraction

import numpy as np

from ..models._jit import kernel

MAX_DIGITS = 15
"""Most significant digits :func:`format_rows` handles (the rounded value stays below 2^53, exact)."""

_S_MIN, _S_MAX = -290, 300  # decimal scale exponents tabulated (1e-280..1e280 at up to 15 digits)
_SPLIT = 134217729.0  # 2^27 + 1 (Dekker's split)
_TIE_MARGIN = 1e-9  # scaled fractions this close to 0.5 go to Python
_MIN_FAST, _MAX_FAST = 1e-280, 1e280
_LOG10_2 = math.log10(2.0)


def _powers() -> tuple[np.ndarray, np.ndarray]:
    """10^s for s in [_S_MIN, _S_MAX] as double-doubles (hi, lo), exact rational arithmetic."""
    hi = np.empty(_S_MAX - _S_MIN + 1)
    lo = np.empty_like(hi)
    for i, s in enumerate(range(_S_MIN, _S_MAX + 1)):
        exact = Fraction(10) ** s
        hi[i] = float(exact)
        lo[i] = float(exact - Fraction(hi[i]))
    return hi, lo


_POW_HI, _POW_LO = _powers()


@kernel(inline=True)
def _scaled(a, s, pow_hi, pow_lo):
    """a * 10^s as a double-double (hi, lo): Dekker's exact product with the table's hi,
    plus a times its lo."""
    b = pow_hi[s - _S_MIN]
    p = a * b
    c = _SPLIT * a
    ah = c - (c - a)
    al = a - ah
    c = _SPLIT * b
    bh = c - (c - b)
    bl = b - bh
    err = ((ah * bh - p) + ah * bl + al * bh) + al * bl
    lo = err + a * pow_lo[s - _S_MIN]
    hi = p + lo
    return hi, lo - (hi - p)


@kernel(inline=True)
def _put_digits(d, nd, ip, out, pos):
    """The ``nd`` decimal digits of ``d`` at out[pos], a point after the first ``ip`` of them
    if ``ip < nd``; the new position."""
    end = pos + nd + (1 if ip < nd else 0)
    k = end
    for i in range(nd - 1, -1, -1):
        if i == ip - 1 and ip < nd:
            k -= 1
            out[k] = 46  # '.'
        k -= 1
        out[k] = 48 + d % np.uint64(10)
        d //= np.uint64(10)
    return end


@kernel(inline=True)
def _put_value(x, x_bits, digits, low, high, out, pos, pow_hi, pow_lo):
    """Write ``x`` (bits ``x_bits``) as ``%.<digits>g`` at out[pos]; the new position, or -1
    if the value is left to Python (near a rounding tie, or outside the tabulated range)."""
    if x != x:
        out[pos], out[pos + 1], out[pos + 2] = 110, 97, 110  # 'nan'
        return pos + 3
    a = abs(x)
    if x < 0.0 or (x == 0.0 and math.copysign(1.0, x) < 0.0):
        out[pos] = 45  # '-'
        pos += 1
    if a == math.inf:
        out[pos], out[pos + 1], out[pos + 2] = 105, 110, 102  # 'inf'
        return pos + 3
    if a == 0.0:
        out[pos] = 48
        return pos + 1
    if a < _MIN_FAST or a > _MAX_FAST:
        return -1
    # decimal exponent e of a: from its binary one b (a in [2^(b-1), 2^b), a normal number), then
    # one comparison
    b = np.int64((x_bits >> np.uint64(52)) & np.uint64(0x7FF)) - 1022
    e = int(math.floor(b * _LOG10_2))
    if a < pow_hi[e - _S_MIN]:
        e -= 1
    hi, lo = _scaled(a, digits - 1 - e, pow_hi, pow_lo)
    if hi < low or (hi == low and lo < 0.0):
        e -= 1
        hi, lo = _scaled(a, digits - 1 - e, pow_hi, pow_lo)
    elif hi > high or (hi == high and lo >= 0.0):
        e += 1
        hi, lo = _scaled(a, digits - 1 - e, pow_hi, pow_lo)
    n = np.floor(hi)
    f = (hi - n) + lo
    if f < 0.0:
        n -= 1.0
        f += 1.0
    elif f >= 1.0:
        n += 1.0
        f -= 1.0
    if abs(f - 0.5) < _TIE_MARGIN:
        return -1
    d = np.uint64(n) + np.uint64(1 if f > 0.5 else 0)
    if d >= np.uint64(high):
        d //= np.uint64(10)
        e += 1
    nd = digits  # significant digits left once trailing zeros are dropped
    while nd > 1 and d % np.uint64(10) == 0:
        d //= np.uint64(10)
        nd -= 1
    if -4 <= e < digits:  # fixed notation
        if e < 0:
            out[pos], out[pos + 1] = 48, 46  # '0.'
            pos += 2
            for _ in range(-e - 1):
                out[pos] = 48
                pos += 1
            return _put_digits(d, nd, nd, out, pos)
        if nd <= e + 1:  # an integer: the digits, then zeros
            pos = _put_digits(d, nd, nd, out, pos)
            for _ in range(e + 1 - nd):
                out[pos] = 48
                pos += 1
            return pos
        return _put_digits(d, nd, e + 1, out, pos)
    pos = _put_digits(d, nd, 1, out, pos)
    out[pos] = 101  # 'e'
    out[pos + 1] = 45 if e < 0 else 43
    pos += 2
    e = abs(e)
    n_exp = 3 if e >= 100 else 2
    for i in range(n_exp - 1, -1, -1):
        out[pos + i] = 48 + e % 10
        e //= 10
    return pos + n_exp


@kernel
def _put_rows(table, digits, start, out, pow_hi, pow_lo):
    """Rows table[start:] into ``out``, ',' between values and '\\n' after each row, up to
    the first row holding a value left to Python; returns (bytes written, that row or
    table.shape[0]). A value equal to the one above it (bit for bit) copies its text."""
    n_cols = table.shape[1]
    low, high = 10.0 ** (digits - 1), 10.0 ** digits
    bits = table.view(np.uint64)
    at = np.zeros(n_cols, np.int64)  # where the text of each column's last value starts in out
    size = np.full(n_cols, -1, np.int64)  # and its length (-1: none yet)
    pos = 0
    for r in range(start, table.shape[0]):
        row_start = pos
        for j in range(n_cols):
            if j:
                out[pos] = 44  # ','
                pos += 1
            n = size[j]
            if n >= 0 and bits[r, j] == bits[r - 1, j]:
                src = at[j]
                for i in range(n):
                    out[pos + i] = out[src + i]
            else:
                end = _put_value(table[r, j], bits[r, j], digits, low, high, out, pos, pow_hi, pow_lo)
                if end < 0:
                    return row_start, r
                n = end - pos
                size[j] = n
            at[j] = pos
            pos += n
        out[pos] = 10
        pos += 1
    return pos, table.shape[0]


MAX_CHARS = 24
"""Upper bound of the characters of one value and its separator (``-1.23456789012345e-100,``)."""


def format_rows(table: np.ndarray, digits: int = 10) -> str:
    """The rows of the 2-d float array ``table`` as CSV text: each value as
    ``"%.<digits>g" % value``, ``,`` between values, ``\\n`` after each row."""
    if not 1 <= digits <= MAX_DIGITS:
        raise ValueError(f"digits={digits}: expected 1 to {MAX_DIGITS}")
    table = np.ascontiguousarray(table, dtype=np.float64)
    if table.ndim != 2:
        raise ValueError(f"table has {table.ndim} dimensions, expected 2")
    out = np.empty(table.shape[0] * (table.shape[1] * MAX_CHARS + 1), np.uint8)
    row_format = ",".join([f"%.{digits}g"] * table.shape[1]) + "\n"
    parts = []
    start = 0
    while start < table.shape[0]:
        n, stop = _put_rows(table, digits, start, out, _POW_HI, _POW_LO)
        parts.append(codecs.ascii_decode(out[:n].data)[0])  # (one copy, not two as tobytes().decode())
        if stop < table.shape[0]:
            parts.append(row_format % tuple(table[stop].tolist()))
        start = stop + 1
    return "".join(parts)
