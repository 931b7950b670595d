"""The freestanding float32 math of the C core (bf_math) against the C library's double math.

The module cannot call libm (freestanding), so its own sin/cos/atan2/sqrt decide every
bearing and magnitude; here each is compared with Python's math on a dense grid that crosses
every range split (octants, tan(pi/8), signs, zeros). Bounds: a few float32 ulps of the
result (sqrt exact to 1 ulp), absolute for the angles.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bambi_fw._native import ffi, lib


def test_atan2_matches_libm_on_every_octant() -> None:
    # GIVEN points on rings of radius 1e-3 .. 1e3 every 0.37 deg, plus the axes and zeros
    ang = np.radians(np.arange(-180.0, 180.0, 0.37))
    worst = 0.0
    for r in (1e-3, 0.7, 1.0, 42.0, 1e3):
        for a in ang:
            y, x = float(np.float32(r * math.sin(a))), float(np.float32(r * math.cos(a)))
            worst = max(worst, abs(lib.bf_math_atan2(y, x) - math.atan2(y, x)))
    # THEN within 3e-7 rad everywhere (float32 rounding of an angle up to pi)
    assert worst < 3e-7
    for y, x, want in ((0.0, 1.0, 0.0), (1.0, 0.0, math.pi / 2), (0.0, -1.0, math.pi),
                       (-1.0, 0.0, -math.pi / 2), (1.0, 1.0, math.pi / 4), (0.0, 0.0, 0.0)):
        assert lib.bf_math_atan2(y, x) == pytest.approx(want, abs=3e-7)


@pytest.mark.parametrize("fn", ["deg", "rad"])
def test_sincos_matches_libm(fn: str) -> None:
    s, c = ffi.new("float *"), ffi.new("float *")
    worst = 0.0
    for deg in np.arange(-1080.0, 1080.0, 0.61):
        arg = float(np.float32(deg if fn == "deg" else math.radians(deg)))
        (lib.bf_math_sincos_deg if fn == "deg" else lib.bf_math_sincos_rad)(arg, s, c)
        rad = math.radians(arg) if fn == "deg" else arg
        worst = max(worst, abs(s[0] - math.sin(rad)), abs(c[0] - math.cos(rad)))
    assert worst < 4e-7


def test_sqrt_is_correctly_rounded_and_isfinite_sorts_specials() -> None:
    for x in np.float32([0.0, 1e-30, 2.0, 0.5, 3.0, 1e10, 7.25, 1e30]):
        want = np.sqrt(np.float32(x))
        assert abs(lib.bf_math_sqrt(float(x)) - float(want)) <= float(np.spacing(want))
    assert [lib.bf_math_isfinite(v) for v in (1.0, 0.0, -3.4e38, math.inf, -math.inf, math.nan)] == \
        [1, 1, 1, 0, 0, 0]


@pytest.mark.parametrize("fn", ["deg", "rad"])
def test_sincos_of_nan_is_that_of_zero(fn: str) -> None:
    # bf_math.h: a NaN angle maps to 0 (callers validate; this keeps the float -> int step
    # defined whatever reaches it), so sin = 0 and cos = 1 exactly
    s, c = ffi.new("float *"), ffi.new("float *")
    (lib.bf_math_sincos_deg if fn == "deg" else lib.bf_math_sincos_rad)(math.nan, s, c)
    assert (s[0], c[0]) == (0.0, 1.0)
