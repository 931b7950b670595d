"""bambi_fw.avoidance.convert: the strict argument conversion at the Python boundary.

Covers real(), uint(), real_array() and uint64_array() against their documented contracts:
exact boundaries (|v| <= bound, float32's max, 0 and 2**53 for float times), the returned
dtype and C-contiguity, and that every failure is the caller's exception class with a message
naming the field and the offending value. Expected values are hand-computed or numpy's.
"""

from __future__ import annotations

import numpy as np
import pytest

from bambi_fw.avoidance.convert import real, real_array, uint, uint64_array
from bambi_fw.errors import BambiValueError, InputError

F32_MAX = float(np.finfo(np.float32).max)  # 3.4028234663852886e+38
TWO53 = 9007199254740992  # 2**53, written out


class FieldError(BambiValueError):
    """A caller's exception class: conversions must raise exactly this."""


# ---------------------------------------------------------------- real()


def test_real_default_does_not_apply_the_float32_limit() -> None:
    # float32=False by default: 1e39 is a finite float64, refused only when float32 is asked
    assert real("x", 1e39, FieldError) == 1e39
    with pytest.raises(FieldError, match=r"x: 1e\+39 does not fit float32"):
        real("x", 1e39, FieldError, float32=True)


def test_real_accepts_exactly_float32_max_when_float32() -> None:
    assert real("x", F32_MAX, FieldError, float32=True) == F32_MAX
    assert real("x", -F32_MAX, FieldError, float32=True) == -F32_MAX


@pytest.mark.parametrize("v", [2.0, -2.0, 2])
def test_real_accepts_exactly_the_bound(v: float) -> None:
    assert real("x", v, FieldError, bound=2.0) == float(v)


def test_real_refuses_just_above_the_bound() -> None:
    with pytest.raises(FieldError, match=r"x: \|x\| must be <= 2, got 2\.5"):
        real("x", 2.5, FieldError, bound=2.0)


@pytest.mark.parametrize(
    ("value", "pattern"),
    [("0.5", r"yaw: expected a real number, got str '0\.5'"),
     (True, r"yaw: expected a real number, got bool True"),
     (None, r"yaw: expected a real number, got NoneType None")],
)
def test_real_refuses_non_numbers_naming_field_type_and_value(value: object, pattern: str) -> None:
    with pytest.raises(FieldError, match=pattern):
        real("yaw", value, FieldError)


# ---------------------------------------------------------------- uint()


def test_uint_accepts_float_holding_exactly_2_pow_53() -> None:
    v = uint("t", 2.0 ** 53, 64, FieldError)
    assert v == TWO53 and type(v) is int


def test_uint_refuses_float_above_2_pow_53() -> None:
    with pytest.raises(FieldError, match=r"t: expected an integer, got 1\.8014398509481984e\+16"):
        uint("t", 2.0 ** 54, 64, FieldError)


@pytest.mark.parametrize(
    ("value", "pattern"),
    [(True, r"t: expected an integer, got bool True"),
     (np.bool_(False), r"t: expected an integer, got bool (np\.)?False"),
     ("7", r"t: expected an integer, got str '7'"),
     (b"7", r"t: expected an integer, got bytes b'7'")],
)
def test_uint_refuses_bool_and_text_naming_type_and_value(value: object, pattern: str) -> None:
    with pytest.raises(FieldError, match=pattern):
        uint("t", value, 64, FieldError)


@pytest.mark.parametrize(("value", "type_name"),
                         [([1], "list"), (None, "NoneType"), (1 + 0j, "complex")])
def test_uint_refuses_other_types_naming_the_type(value: object, type_name: str) -> None:
    with pytest.raises(FieldError, match=rf"t: expected an integer, got {type_name}$"):
        uint("t", value, 64, FieldError)


@pytest.mark.parametrize(("bits", "top"), [(8, 255), (16, 65535), (64, 2 ** 64 - 1)])
def test_uint_range_is_0_to_2_pow_bits_minus_1(bits: int, top: int) -> None:
    assert uint("t", 0, bits, FieldError) == 0
    assert uint("t", top, bits, FieldError) == top
    with pytest.raises(FieldError, match=rf"t: {top + 1} does not fit uint{bits}"):
        uint("t", top + 1, bits, FieldError)
    with pytest.raises(FieldError, match=rf"t: -1 does not fit uint{bits}"):
        uint("t", -1, bits, FieldError)


# ---------------------------------------------------------------- real_array()


def test_real_array_refuses_bool_in_a_list_naming_it() -> None:
    with pytest.raises(FieldError, match=r"v: expected real numbers, got bool True"):
        real_array("v", [1.0, True, 0.0], (3,), FieldError)
    with pytest.raises(FieldError, match=r"v: expected real numbers, got str '1'"):
        real_array("v", [[1.0, "1"]], (1, 2), FieldError)


def test_real_array_ragged_input_is_the_callers_error() -> None:
    with pytest.raises(FieldError, match=r"v: not a numeric array \("):
        real_array("v", [[1.0, 2.0], [3.0]], (2, 2), FieldError)


def test_real_array_applies_a_given_bound_instead_of_float32_max() -> None:
    with pytest.raises(FieldError, match=r"v: every element must have \|value\| <= 2$"):
        real_array("v", [0.0, -3.0], (2,), FieldError, bound=2.0)


def test_real_array_accepts_exactly_the_bound() -> None:
    out = real_array("v", [2.0, -2.0], (2,), FieldError, bound=2.0)
    np.testing.assert_array_equal(out, np.array([2.0, -2.0], np.float32))


def test_real_array_without_bound_accepts_float32_max_and_refuses_beyond() -> None:
    out = real_array("v", [F32_MAX, -F32_MAX], (2,), FieldError)
    assert np.all(np.isfinite(out))
    np.testing.assert_array_equal(out, np.array([F32_MAX, -F32_MAX], np.float32))
    with pytest.raises(FieldError, match=r"v: every element must have \|value\|"):
        real_array("v", [1e39, 0.0], (2,), FieldError)


def test_real_array_returns_c_contiguous_array_of_requested_dtype() -> None:
    src = np.arange(12, dtype=np.int16).reshape(3, 4).T  # Fortran-ordered view
    out = real_array("v", src, (4, 3), FieldError)
    assert out.dtype == np.float32 and out.flags.c_contiguous
    np.testing.assert_array_equal(out, src.astype(np.float32))
    out64 = real_array("v", src, (4, 3), FieldError, dtype=np.float64)
    assert out64.dtype == np.float64 and out64.flags.c_contiguous


# ---------------------------------------------------------------- uint64_array()


def _check_u64(out: np.ndarray, expected: list) -> None:
    assert out.dtype == np.uint64
    assert out.flags.c_contiguous
    np.testing.assert_array_equal(out, np.array(expected, dtype=np.uint64))


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16, np.uint32, np.uint64])
def test_uint64_array_unsigned_input_becomes_contiguous_uint64(dtype: type) -> None:
    src = np.array([[0, 1, 2], [3, 4, 200]], dtype=dtype).T  # non-contiguous view, shape (3, 2)
    _check_u64(uint64_array("t", src, (3, 2), FieldError), [[0, 3], [1, 4], [2, 200]])


@pytest.mark.parametrize("dtype", [np.int8, np.int32, np.int64])
def test_uint64_array_signed_input_with_zero_is_accepted(dtype: type) -> None:
    # 0 is a valid time: the refusal is for negatives only
    _check_u64(uint64_array("t", np.array([0, 5, 0], dtype=dtype), (3,), FieldError), [0, 5, 0])
    _check_u64(uint64_array("t", [0, 7], (2,), FieldError), [0, 7])


def test_uint64_array_negative_int_names_the_value() -> None:
    with pytest.raises(FieldError, match=r"t: negative time -3; times are uint64 microseconds"):
        uint64_array("t", [4, -3, 2], (3,), FieldError)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_uint64_array_float_zero_and_integers_are_accepted(dtype: type) -> None:
    _check_u64(uint64_array("t", np.array([0.0, 3.0], dtype=dtype), (2,), FieldError), [0, 3])


def test_uint64_array_float_exactly_2_pow_53_is_accepted() -> None:
    _check_u64(uint64_array("t", [2.0 ** 53, 1.0], (2,), FieldError), [TWO53, 1])


@pytest.mark.parametrize(
    ("value", "bad"),
    [([1.0, 1.5], r"1\.5"), ([2.0, -1.0, 0.5], r"-1\.0"),
     ([2.0 ** 54, 3.0], r"1\.8014398509481984e\+16"),
     ([0.0, float("nan")], "nan"), ([float("inf"), 1.0], "inf")],
)
def test_uint64_array_bad_float_names_the_first_bad_element(value: list, bad: str) -> None:
    # numpy >= 2 reprs the scalar as np.float64(...): accept either spelling of the value
    pattern = (r"t: every element must be an exact integer in \[0, 2\^53\] when given as float, "
               rf"got (np\.float64\()?{bad}\)?$")
    with pytest.raises(FieldError, match=pattern):
        uint64_array("t", value, (len(value),), FieldError)


def test_uint64_array_object_array_of_ints_is_converted() -> None:
    src = np.array([1, 2 ** 64 - 1], dtype=object)
    _check_u64(uint64_array("t", src, (2,), FieldError), [1, 2 ** 64 - 1])


def test_uint64_array_object_array_keeps_a_2d_shape() -> None:
    src = np.array([[1, 2], [3, 2 ** 63]], dtype=object)
    out = uint64_array("t", src, (2, 2), FieldError)
    assert out.shape == (2, 2)
    _check_u64(out, [[1, 2], [3, 2 ** 63]])


def test_uint64_array_object_element_out_of_range_is_named() -> None:
    # numpy keeps [1, 2**64] as an object array; the element check names the value
    with pytest.raises(FieldError, match=r"t: 18446744073709551616 does not fit uint64"):
        uint64_array("t", [1, 2 ** 64], (2,), FieldError)


def test_uint64_array_wrong_shape_names_both_shapes() -> None:
    with pytest.raises(FieldError, match=r"t: expected shape \(2,\), got \(3,\)"):
        uint64_array("t", [1, 2, 3], (2,), FieldError)


def test_uint64_array_ragged_input_is_the_callers_error() -> None:
    with pytest.raises(FieldError, match=r"t: not an integer array \("):
        uint64_array("t", [[1, 2], [3]], (2, 2), FieldError)


@pytest.mark.parametrize(("value", "dt"),
                         [(np.array([1 + 2j]), "complex128"), (np.array(["1"]), "<U1")])
def test_uint64_array_other_dtypes_are_refused_naming_the_dtype(value: np.ndarray, dt: str) -> None:
    with pytest.raises(FieldError, match=rf"t: expected integers, got dtype {dt}$"):
        uint64_array("t", value, (1,), FieldError)


def test_uint64_array_bool_in_list_is_refused() -> None:
    with pytest.raises(InputError, match=r"now_us: expected real numbers, got bool True"):
        uint64_array("now_us", [1, True], (2,), InputError)
