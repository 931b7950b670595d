"""bambi_fw.avoidance.messages: OBSTACLE_DISTANCE as a dataclass and as a C-layout record.

Covers the OBSTACLE_MSG_DTYPE layout (offsets hand-computed from the declaration of
bf_obstacle_msg_t in bf_obstacle.h, cross-checked with cffi), the field range checks of
ObstacleDistance (each field's C width, errors naming the field and value), the read-only
private copy of distances_cm, and the from_record / from_mavlink / to_mavlink round trips.
"""

from __future__ import annotations

import numpy as np
import pytest

from bambi_fw._native import ffi
from bambi_fw.avoidance import (
    MAV_FRAME_BODY_FRD,
    N_ELEMENTS,
    OBSTACLE_MSG_DTYPE,
    UNUSED,
    ObstacleDistance,
    as_record_array,
)
from bambi_fw.errors import InvalidMessageError
from bambi_fw.mavlink.dialect import dialect

# bf_obstacle_msg_t: uint64 time_usec; uint16 distances_cm[72]; uint16 min, max;
# float increment_f, angle_offset; uint8 sensor_type, increment, frame, reserved
# -> offsets 0, 8, 8 + 2*72 = 152, 154, 156, 160, 164, 165, 166, 167; size 168 (8-aligned)
LAYOUT = [
    ("time_usec", np.uint64, 0, ()),
    ("distances_cm", np.uint16, 8, (72,)),
    ("min_distance_cm", np.uint16, 152, ()),
    ("max_distance_cm", np.uint16, 154, ()),
    ("increment_f_deg", np.float32, 156, ()),
    ("angle_offset_deg", np.float32, 160, ()),
    ("sensor_type", np.uint8, 164, ()),
    ("increment_deg", np.uint8, 165, ()),
    ("frame", np.uint8, 166, ()),
    ("reserved", np.uint8, 167, ()),
]


def _distances(**readings: int) -> np.ndarray:
    d = np.full(N_ELEMENTS, UNUSED, dtype=np.int64)
    d[:36] = 601
    for k, v in readings.items():
        d[int(k[1:])] = v
    return d


def _full_msg() -> ObstacleDistance:
    """Every field away from its default, so a dropped field shows."""
    return ObstacleDistance(
        distances_cm=_distances(e0=150, e3=0, e10=599),
        increment_deg=5,
        min_distance_cm=20,
        max_distance_cm=600,
        increment_f_deg=-2.5,
        angle_offset_deg=12.25,
        frame=MAV_FRAME_BODY_FRD,
        time_usec=2 ** 40 + 7,
        sensor_type=3,
    )


# ---------------------------------------------------------------- dtype layout


def test_n_elements_is_mavlinks_72() -> None:
    assert N_ELEMENTS == 72 and UNUSED == 65535


def test_record_dtype_matches_the_c_struct_by_hand() -> None:
    assert OBSTACLE_MSG_DTYPE.names == tuple(f[0] for f in LAYOUT)
    assert OBSTACLE_MSG_DTYPE.itemsize == 168
    for name, base, offset, shape in LAYOUT:
        dt, off = OBSTACLE_MSG_DTYPE.fields[name][:2]
        assert off == offset, name
        assert dt.shape == shape, name
        assert (dt.base if shape else dt) == np.dtype(base), name


def test_record_dtype_matches_cffi_layout() -> None:
    assert OBSTACLE_MSG_DTYPE.itemsize == ffi.sizeof("bf_obstacle_msg_t")
    for name, *_ in LAYOUT:
        assert OBSTACLE_MSG_DTYPE.fields[name][1] == ffi.offsetof("bf_obstacle_msg_t", name)


def test_record_bytes_decode_as_the_c_struct() -> None:
    m = _full_msg()
    c = ffi.new("bf_obstacle_msg_t *")
    ffi.memmove(c, m.record.tobytes(), 168)
    assert c.time_usec == 2 ** 40 + 7
    assert c.distances_cm[0] == 150 and c.distances_cm[3] == 0 and c.distances_cm[71] == UNUSED
    assert (c.min_distance_cm, c.max_distance_cm) == (20, 600)
    assert (c.increment_f_deg, c.angle_offset_deg) == (-2.5, 12.25)
    assert (c.sensor_type, c.increment_deg, c.frame, c.reserved) == (3, 5, 12, 0)


# ---------------------------------------------------------------- field checks


@pytest.mark.parametrize(
    ("field", "top", "bits"),
    [("min_distance_cm", 65535, 16), ("max_distance_cm", 65535, 16), ("increment_deg", 255, 8),
     ("frame", 255, 8), ("sensor_type", 255, 8)],
)
def test_integer_fields_take_their_c_width_exactly(field: str, top: int, bits: int) -> None:
    # top itself is representable (the C core may still refuse it: that is a later check)
    ObstacleDistance(distances_cm=_distances(), **{field: top})
    with pytest.raises(InvalidMessageError, match=rf"^{field}: {top + 1} does not fit uint{bits} "):
        ObstacleDistance(distances_cm=_distances(), **{field: top + 1})


@pytest.mark.parametrize("field", ["sensor_type", "frame", "time_usec", "increment_deg"])
def test_integer_field_errors_name_the_field(field: str) -> None:
    with pytest.raises(InvalidMessageError, match=rf"^{field}: expected an integer, got 1\.5$"):
        ObstacleDistance(distances_cm=_distances(), **{field: 1.5})


def test_sensor_type_is_stored() -> None:
    m = ObstacleDistance(distances_cm=_distances(), sensor_type=255)
    assert int(m.record["sensor_type"]) == 255


def test_ragged_distances_are_an_invalid_message() -> None:
    with pytest.raises(InvalidMessageError, match=r"^distances_cm: not an integer array \("):
        ObstacleDistance(distances_cm=[1, [2, 3]] + [0] * 70)


# ---------------------------------------------------------------- distances_cm copy


def test_distances_are_a_read_only_private_copy() -> None:
    src = np.full(N_ELEMENTS, 300, dtype=np.uint16)  # already uint16: no conversion needed
    m = ObstacleDistance(distances_cm=src, increment_deg=5, max_distance_cm=600)
    assert m.distances_cm.dtype == np.uint16
    assert not m.distances_cm.flags.writeable
    with pytest.raises(ValueError):
        m.distances_cm[0] = 1
    # the caller's array is untouched and still theirs
    assert src.flags.writeable
    src[0] = 7
    assert int(m.distances_cm[0]) == 300
    assert int(m.record["distances_cm"][0]) == 300


def test_distances_from_int64_keep_their_values() -> None:
    m = ObstacleDistance(distances_cm=_distances(e0=0, e1=65535, e2=12345))
    assert m.distances_cm.dtype == np.uint16
    assert list(m.distances_cm[:3]) == [0, 65535, 12345]
    assert list(m.record["distances_cm"][:3]) == [0, 65535, 12345]


# ---------------------------------------------------------------- round trips


def test_from_record_restores_every_field() -> None:
    m = _full_msg()
    back = ObstacleDistance.from_record(as_record_array([m])[0])
    assert back == m
    assert back.min_distance_cm == 20 and back.max_distance_cm == 600
    assert back.angle_offset_deg == 12.25 and back.increment_f_deg == -2.5
    assert back.time_usec == 2 ** 40 + 7 and back.sensor_type == 3
    assert back.frame == MAV_FRAME_BODY_FRD and back.increment_deg == 5
    assert back.distances_cm.dtype == np.uint16
    np.testing.assert_array_equal(back.distances_cm, m.distances_cm)


def test_mavlink_round_trip_through_the_wire() -> None:
    m = _full_msg()
    mav = dialect().MAVLink(None, srcSystem=1, srcComponent=1)
    wire = m.to_mavlink().pack(mav)
    decoded = mav.decode(bytearray(wire))
    assert decoded.get_msgId() == 330
    back = ObstacleDistance.from_mavlink(decoded)
    assert back == m
    assert list(back.distances_cm[:4]) == [150, 601, 601, 0]


def test_from_mavlink_refuses_another_message_naming_it() -> None:
    hb = dialect().MAVLink_heartbeat_message(2, 0, 0, 0, 4, 3)
    pattern = r"^msg: expected OBSTACLE_DISTANCE \(#330\), got HEARTBEAT$"
    with pytest.raises(InvalidMessageError, match=pattern):
        ObstacleDistance.from_mavlink(hb)


def _hand_built(distances: list, increment: object = 5) -> object:
    """A pymavlink message object built in Python, not decoded: its fields hold whatever
    the caller put there."""
    return dialect().MAVLink_obstacle_distance_message(7, 0, distances, increment, 20, 600, 0.0, 0.0, 0)


@pytest.mark.parametrize("bad", [1.7, "5", 2 ** 64, -1])
def test_from_mavlink_refuses_a_hand_built_distance_that_is_no_uint16(bad: object) -> None:
    # 1.7 must not become 1, "5" must not be parsed, 2**64 must not escape as OverflowError
    d = [150] * N_ELEMENTS
    d[3] = bad
    with pytest.raises(InvalidMessageError, match="distances_cm"):
        ObstacleDistance.from_mavlink(_hand_built(d))


@pytest.mark.parametrize("bad", [1.7, "5", 256])
def test_from_mavlink_refuses_a_hand_built_increment_that_is_no_uint8(bad: object) -> None:
    with pytest.raises(InvalidMessageError, match="increment_deg"):
        ObstacleDistance.from_mavlink(_hand_built([150] * N_ELEMENTS, increment=bad))


def test_from_mavlink_keeps_an_exact_integer_float() -> None:
    # 5.0 holds the integer 5 exactly: accepted, as the field checks document
    m = ObstacleDistance.from_mavlink(_hand_built([150] * N_ELEMENTS, increment=5.0))
    assert m.increment_deg == 5 and isinstance(m.increment_deg, (int, float))


@pytest.mark.parametrize("bad", [True, None, b"5"])
def test_a_distance_list_with_a_bool_or_none_is_refused(bad: object) -> None:
    # numpy would read True as 1 and b"5" as bytes: a list is looked at element by element
    d: list = [150] * N_ELEMENTS
    d[10] = bad
    with pytest.raises(InvalidMessageError, match="distances_cm"):
        ObstacleDistance(distances_cm=d)
