"""Argument conversion at the Python boundary of the avoidance module: once, strictly.

Every public argument goes through one of these before it reaches C. Numbers must be real
numbers (bool and str are refused, "0.5" is not 0.5), finite, in range, and representable in
the C type they go into: a float that float32 would turn into inf, an integer time that
uint64 would wrap, and a fraction where an integer is expected are refused, never rounded
or wrapped. Every failure is the caller's exception class (a bambi_fw.errors ValueError)
naming the field; TypeError / OverflowError never escape.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np

from bambi_fw.errors import BambiValueError

FLOAT32_MAX = float(np.finfo(np.float32).max)
UINT64_LIMIT = 1 << 64
#: above this a float64 no longer holds every integer exactly
EXACT_FLOAT_INT = 1 << 53


def _is_real(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def real(name: str, value: Any, exc: type[BambiValueError], bound: float | None = None,
         float32: bool = False) -> float:
    """A finite real number, |value| <= bound, representable in float32 if asked."""
    if not _is_real(value):
        raise exc(f"{name}: expected a real number, got {type(value).__name__} {value!r:.40}")
    try:
        v = float(value)
    except OverflowError:
        raise exc(f"{name}: {value!r:.40} is too large for a float") from None
    if not math.isfinite(v):
        raise exc(f"{name}: must be finite, got {v}")
    if bound is not None and abs(v) > bound:
        raise exc(f"{name}: |{name}| must be <= {bound:g}, got {v:g}")
    if float32 and abs(v) > FLOAT32_MAX:
        raise exc(f"{name}: {v:g} does not fit float32 (|value| <= {FLOAT32_MAX:.4g})")
    return v


def uint(name: str, value: Any, bits: int, exc: type[BambiValueError]) -> int:
    """An exact integer in [0, 2**bits): int / numpy integer, or a float holding an integer
    exactly; 1.7, NaN, -1 and 2**bits are refused."""
    if isinstance(value, (bool, np.bool_)) or isinstance(value, (str, bytes)):
        raise exc(f"{name}: expected an integer, got {type(value).__name__} {value!r:.40}")
    if isinstance(value, (int, np.integer)):
        v = int(value)
    elif isinstance(value, (float, np.floating)):
        f = float(value)
        if not (math.isfinite(f) and f.is_integer() and abs(f) <= EXACT_FLOAT_INT):
            raise exc(f"{name}: expected an integer, got {f!r}")
        v = int(f)
    else:
        raise exc(f"{name}: expected an integer, got {type(value).__name__}")
    if not 0 <= v < (1 << bits):
        raise exc(f"{name}: {v} does not fit uint{bits} (0 ... 2^{bits} - 1)")
    return v


def no_bool_or_str(name: str, value: Any, exc: type[BambiValueError]) -> None:
    """numpy turns [2000, True] into [2000, 1] and ["1", 2] into strings: look first."""
    if isinstance(value, (list, tuple)):
        for x in value:
            if isinstance(x, (bool, np.bool_, str, bytes)) or x is None:
                raise exc(f"{name}: expected real numbers, got {type(x).__name__} {x!r:.40}")
            no_bool_or_str(name, x, exc)


def real_array(name: str, value: Any, shape: tuple[int, ...], exc: type[BambiValueError],
               bound: float | None = None, dtype: Any = np.float32) -> np.ndarray:
    """A C-contiguous array of ``dtype`` with that shape, every element finite (and within
    bound, or float32's range); strings, objects and booleans are refused, not parsed."""
    no_bool_or_str(name, value, exc)
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError, OverflowError) as e:
        raise exc(f"{name}: not a numeric array ({e})") from None
    if arr.dtype.kind not in "iuf":
        raise exc(f"{name}: expected real numbers, got dtype {arr.dtype}")
    if arr.shape != shape:
        raise exc(f"{name}: expected shape {shape}, got {arr.shape}")
    a64 = arr.astype(np.float64)
    if not np.all(np.isfinite(a64)):
        raise exc(f"{name}: every element must be finite")
    limit = FLOAT32_MAX if bound is None else bound
    if a64.size and float(np.max(np.abs(a64))) > limit:
        raise exc(f"{name}: every element must have |value| <= {limit:g}")
    return np.ascontiguousarray(arr, dtype=dtype)


def uint64_array(name: str, value: Any, shape: tuple[int, ...], exc: type[BambiValueError]) -> np.ndarray:
    """A C-contiguous uint64 array; elements must be exact integers in [0, 2**64)."""
    no_bool_or_str(name, value, exc)
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError, OverflowError) as e:
        raise exc(f"{name}: not an integer array ({e})") from None
    if arr.shape != shape:
        raise exc(f"{name}: expected shape {shape}, got {arr.shape}")
    if arr.dtype.kind == "u":
        return np.ascontiguousarray(arr, dtype=np.uint64)
    if arr.dtype.kind == "i":
        if arr.size and int(arr.min()) < 0:
            raise exc(f"{name}: negative time {int(arr.min())}; times are uint64 microseconds")
        return np.ascontiguousarray(arr, dtype=np.uint64)
    if arr.dtype.kind == "f":
        a = arr.astype(np.float64)
        ok = np.isfinite(a) & (a == np.floor(a)) & (a >= 0) & (a <= EXACT_FLOAT_INT)
        if not np.all(ok):
            bad = a[~ok][0]
            raise exc(f"{name}: every element must be an exact integer in [0, 2^53] when given as "
                      f"float, got {bad!r}")
        return np.ascontiguousarray(a, dtype=np.uint64)
    if arr.dtype == object:
        try:
            vals = [uint(name, x, 64, exc) for x in arr.ravel()]
        except BambiValueError:
            raise
        return np.array(vals, dtype=np.uint64).reshape(shape)
    raise exc(f"{name}: expected integers, got dtype {arr.dtype}")
