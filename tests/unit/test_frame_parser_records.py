"""FrameParser / Frame / CollisionAvoidanceStatus at the Python layer of the frame path.

Covers what tests/unit/test_frame.py leaves open: the record dtypes against the C
struct layout (bf_frame.h), the braking extension fields of COLLISION_AVOIDANCE_STATUS
and the header fields as pymavlink encodes and decodes them, every bytes-like input
shape the docstring promises (uint8 arrays of any rank, memoryviews of any format),
the wording of every caller-argument error (the project's contract: errors name the
field and the fix), the documented defaults (t0_us 0, byte_ns 0, yaw 0, hover setpoint
(0, 0, -0.5)) checked against the Avoidance API called directly, reset(), empty feeds,
and a feed that completes more records than one C call can hold (65536).

Each test has a per-test alarm: a feed loop that never ends fails instead of hanging.
"""

from __future__ import annotations

import math
import signal
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from bambi_fw._native import ffi
from bambi_fw.avoidance import Avoidance, AvoidanceParams, ObstacleDistance
from bambi_fw.avoidance.messages import OBSTACLE_MSG_DTYPE
from bambi_fw.errors import InputError
from bambi_fw.mavlink import corpus
from bambi_fw.mavlink.corpus import ANCHOR_REALISTIC, ANCHOR_TESTSUITE, build_frame
from bambi_fw.mavlink.dialect import dialect, new_mavlink
from bambi_fw.mavlink.frames import (
    CA_STATUS_DTYPE,
    FRAME_RECORD_DTYPE,
    FrameKind,
    FrameParser,
    FrameResult,
    decode_stream,
    message_info,
)
from bambi_fw.status import Status

D = dialect()


@pytest.fixture(autouse=True)
def _alarm() -> Iterator[None]:
    """Fail a test that runs for more than 30 s (e.g. a feed loop that does not end)."""
    def _timeout(signum: int, frame: Any) -> None:
        raise TimeoutError("test took more than 30 s")

    old = signal.signal(signal.SIGALRM, _timeout)
    signal.alarm(30)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def _scan(seq: int = 0, **kw: object) -> bytes:
    """A BODY_FRD #330 encoded by pymavlink: element 0 (dead ahead) at 3 m, rest clear."""
    fields: dict[str, object] = dict(
        time_usec=5, sensor_type=0, distances=[300] + [1001] * 71, increment=5,
        min_distance=20, max_distance=1000, increment_f=0.0, angle_offset=0.0, frame=12)
    fields.update(kw)
    return corpus.pack(D.MAVLink_obstacle_distance_message(**fields), seq=seq)


def _pymavlink_decode(data: bytes) -> list[Any]:
    """Every message pymavlink finds in data (robust parsing, no signing key)."""
    mav: Any = new_mavlink(255, 0)
    mav.robust_parsing = True
    return list(mav.parse_buffer(data) or [])


def _heartbeat(seq: int = 0) -> bytes:
    return corpus.pack(D.MAVLink_heartbeat_message(2, 3, 0, 0, 4, 3), seq=seq)


# ---- record layouts, as declared in native/include/bambi/bf_frame.h ---------------------

#: bf_frame_ca_status_t, member by member (name, numpy base type, array shape)
CA_STATUS_FIELDS = [
    ("time_usec", np.uint64, ()),
    ("desired_thrust_ned", np.float32, (3,)),
    ("lowest_distance_m", np.float32, ()),
    ("lowest_distance_filtered_m", np.float32, ()),
    ("avoidance_thrust_ne", np.float32, (2,)),
    ("thrust_sp_ne", np.float32, (2,)),
    ("obstacle_bearing_rad", np.float32, ()),
    ("brake_thrust_ne", np.float32, (2,)),
    ("brake_margin_m", np.float32, ()),
    ("last_status", np.int16, ()),
    ("flags", np.uint8, ()),
    ("reserved", np.uint8, ()),
]

#: bf_frame_record_t without its two nested structs
RECORD_FIELDS = [
    ("offset", np.uint64, ()),
    ("now_us", np.uint64, ()),
    ("msgid", np.uint32, ()),
    ("result", np.int32, ()),
    ("kind", np.int32, ()),
    ("ingest_status", np.int32, ()),
    ("thrust_status", np.int32, ()),
    ("apply_status", np.int32, ()),
    ("steps_run", np.uint32, ()),
    ("length", np.uint16, ()),
    ("checksum", np.uint16, ()),
    ("version", np.uint8, ()),
    ("payload_len", np.uint8, ()),
    ("incompat_flags", np.uint8, ()),
    ("compat_flags", np.uint8, ()),
    ("seq", np.uint8, ()),
    ("sysid", np.uint8, ()),
    ("compid", np.uint8, ()),
    ("is_signed", np.uint8, ()),
    ("thrust_ne", np.float32, (2,)),
    ("thrust_sp_ned", np.float32, (3,)),
    ("reserved", np.uint32, ()),
]


@pytest.mark.parametrize(("dtype", "ctype", "fields", "nested"), [
    (CA_STATUS_DTYPE, "bf_frame_ca_status_t", CA_STATUS_FIELDS, []),
    (FRAME_RECORD_DTYPE, "bf_frame_record_t", RECORD_FIELDS,
     [("obstacle", OBSTACLE_MSG_DTYPE), ("ca_status", CA_STATUS_DTYPE)]),
], ids=["ca_status", "record"])
def test_record_dtype_has_the_c_members_in_order_at_the_compilers_offsets(
        dtype: np.dtype[Any], ctype: str, fields: list[tuple[str, Any, tuple[int, ...]]],
        nested: list[tuple[str, np.dtype[Any]]]) -> None:
    # GIVEN the struct as declared in bf_frame.h, and the C compiler's layout of it (cffi)
    assert dtype.names == tuple(n for n, _, _ in fields) + tuple(n for n, _ in nested)
    assert dtype.itemsize == ffi.sizeof(ctype)
    for name, base, shape in fields:
        sub, off = dtype.fields[name][:2]
        # THEN each member has the C type, the array length and the C offset
        assert (sub.base, sub.shape) == (np.dtype(base), shape), name
        assert off == ffi.offsetof(ctype, name), name
    for name, sub_dtype in nested:
        sub, off = dtype.fields[name][:2]
        assert sub == sub_dtype and off == ffi.offsetof(ctype, name), name


# ---- decoded content against pymavlink ---------------------------------------------------

def test_ca_status_braking_extension_fields_arrive_as_sent() -> None:
    # GIVEN a COLLISION_AVOIDANCE_STATUS with every field, the MAVLink 2 braking extension
    # (brake_thrust_n/e, brake_margin) included, all float32-exact and pairwise distinct
    msg = D.MAVLink_collision_avoidance_status_message(
        77, [0.5, -0.25, -0.5], 4.0, 4.5, 0.125, -1.5, 0.25, 0.75, 1.25, -104, 5,
        brake_thrust_n=0.375, brake_thrust_e=-0.625, brake_margin=2.5)
    frame = corpus.pack(msg)
    (ref,) = _pymavlink_decode(frame)
    # WHEN the C path decodes it
    (f,) = decode_stream(frame)
    c = f.ca_status
    # THEN the extension reaches the Python object in its NE order, as pymavlink reads it
    assert f.kind == FrameKind.CA_STATUS and c is not None
    assert c.brake_thrust_ne == (0.375, -0.625) == (ref.brake_thrust_n, ref.brake_thrust_e)
    assert c.brake_margin_m == 2.5 == ref.brake_margin
    assert isinstance(c.brake_margin_m, float) and all(isinstance(x, float) for x in c.brake_thrust_ne)
    assert c.obstacle_bearing_rad == 1.25 and (c.last_status, c.flags) == (-104, 5)
    # and a CA_STATUS frame carries no obstacle record
    assert f.obstacle_record is None


@pytest.mark.parametrize("make", [
    lambda: _heartbeat(seq=3),
    lambda: _scan(seq=4),
], ids=["heartbeat", "obstacle"])
def test_frames_that_are_not_ca_status_carry_no_ca_status(make: Any) -> None:
    # GIVEN a HEARTBEAT or an OBSTACLE_DISTANCE WHEN decoded THEN ca_status is None
    (f,) = decode_stream(make())
    assert f.result == FrameResult.OK and f.kind != FrameKind.CA_STATUS
    assert f.ca_status is None


def test_obstacle_record_is_a_0d_record_of_the_message_dtype_with_pymavlinks_values() -> None:
    frame = _scan(seq=7, time_usec=123456789, angle_offset=-12.5, increment_f=2.5)
    (ref,) = _pymavlink_decode(frame)
    (f,) = decode_stream(frame)
    o = f.obstacle_record
    assert o is not None and o.shape == () and o.dtype == OBSTACLE_MSG_DTYPE
    assert list(o["distances_cm"]) == list(ref.distances)
    assert int(o["time_usec"]) == ref.time_usec and float(o["angle_offset_deg"]) == ref.angle_offset
    assert f.obstacle() == ObstacleDistance.from_mavlink(ref)


@pytest.mark.parametrize("compat", [0, 1, 0x81])
def test_compat_flags_are_the_header_byte_pymavlink_reads(compat: int) -> None:
    # GIVEN a HEARTBEAT payload framed with compat_flags set (they do not affect acceptance)
    payload = _heartbeat()[10:-2]
    frame = build_frame(0, payload, seq=9, sysid=42, compid=17, compat=compat)
    (ref,) = _pymavlink_decode(frame)
    h = ref.get_header()
    # WHEN decoded THEN the header fields are the ones pymavlink reads
    (f,) = decode_stream(frame)
    assert f.result == FrameResult.OK
    assert f.compat_flags == compat == h.compat_flags
    assert (f.seq, f.sysid, f.compid, f.incompat_flags) == (9, 42, 17, 0)
    assert (h.seq, h.srcSystem, h.srcComponent) == (9, 42, 17)


def test_obstacle_on_a_non_obstacle_frame_names_the_frame_offset() -> None:
    # GIVEN a HEARTBEAT after 5 garbage bytes: its magic is at stream position 5
    (f,) = decode_stream(b"\x00" * 5 + _heartbeat())
    assert f.offset == 5
    # WHEN asked for the #330 THEN the error says which frame and what is missing
    with pytest.raises(InputError, match=r"^frame at offset 5 carries no decoded OBSTACLE_DISTANCE$"):
        f.obstacle()


# ---- every bytes-like shape -----------------------------------------------------------------

def _stream() -> bytes:
    """Two known frames and garbage, an even number of bytes (for a 'H' view)."""
    s = b"ab" + ANCHOR_TESTSUITE + b"c" + ANCHOR_REALISTIC
    return s + b"z" * (len(s) % 2)


def _expected_frames() -> list[tuple[int, int, int]]:
    # (offset, msgid, seq) by hand: 2 garbage bytes, 179-byte testsuite frame, 1 garbage byte
    return [(2, 330, 0), (2 + 179 + 1, 330, 1)]


@pytest.mark.parametrize("wrap", [
    bytes,
    bytearray,
    lambda s: memoryview(s),
    lambda s: np.frombuffer(s, dtype=np.uint8),
    lambda s: np.frombuffer(s, dtype=np.uint8).reshape(1, -1),
    lambda s: np.frombuffer(s, dtype=np.uint8).reshape(-1, 2),
    lambda s: np.frombuffer(s, dtype=np.uint8).reshape(-1, 1),
    lambda s: memoryview(s).cast("H"),
    lambda s: memoryview(s).cast("b"),
    lambda s: memoryview(s).cast("B", shape=[2, len(s) // 2]),
], ids=["bytes", "bytearray", "memoryview", "u8", "u8_1xN", "u8_Nx2", "u8_Nx1", "mv_H",
        "mv_b", "mv_2d"])
def test_any_bytes_like_shape_is_read_as_all_its_bytes(wrap: Any) -> None:
    # GIVEN the same bytes as a buffer of any format / number of dimensions
    s = _stream()
    data = wrap(s)
    # WHEN fed THEN every byte is read, in memory order
    parser = FrameParser()
    frames = parser.feed(data)
    assert [(f.offset, f.msgid, f.seq) for f in frames] == _expected_frames()
    assert all(f.result == FrameResult.OK for f in frames)
    assert parser.stats.bytes == len(s)


@pytest.mark.parametrize(("data", "pattern"), [
    ("fd", r"^data: expected bytes-like, got str$"),
    ([0xFD], r"^data: expected bytes-like, got list$"),
    (None, r"^data: expected bytes-like, got NoneType$"),
    (np.zeros(4, dtype=np.float64), r"^data: expected a uint8 array, got dtype float64$"),
    (np.zeros(4, dtype=np.int8), r"^data: expected a uint8 array, got dtype int8$"),
    (np.zeros(8, dtype=np.uint8)[::2], r"^data: the buffer must be C-contiguous$"),
], ids=["str", "list", "none", "float64", "int8", "strided"])
def test_bad_data_argument_names_what_is_wrong(data: Any, pattern: str) -> None:
    parser = FrameParser()
    with pytest.raises(InputError, match=pattern):
        parser.feed(data)
    assert parser.stats.bytes == 0


def test_released_memoryview_is_not_a_buffer() -> None:
    view = memoryview(bytearray(ANCHOR_REALISTIC))
    view.release()
    with pytest.raises(InputError, match=r"^data: not a buffer \(.*released"):
        FrameParser().feed(view)


@pytest.mark.parametrize("with_avoidance", [False, True])
def test_empty_feed_returns_no_records_of_the_record_dtype(with_avoidance: bool) -> None:
    parser = FrameParser(Avoidance() if with_avoidance else None)
    for empty in (b"", bytearray(), np.zeros(0, dtype=np.uint8)):
        recs = parser.feed_records(empty)
        assert recs.shape == (0,) and recs.dtype == FRAME_RECORD_DTYPE
        assert parser.feed(empty) == []
    assert parser.stats.bytes == 0


# ---- more frames in one call than one C call can hold ------------------------------------

def test_feed_of_more_than_65536_frames_returns_every_record_in_order() -> None:
    # GIVEN 66000 three-byte frames (a MAVLink 2 header with incompat_flags 0x02, dropped
    # after its third byte), then the realistic #330: 66001 frames in one feed call,
    # more than the 65536 records one C call is given room for
    n_bad = 66000
    stream = bytes([0xFD, 0x00, 0x02]) * n_bad + ANCHOR_REALISTIC
    parser = FrameParser()
    recs = parser.feed_records(stream)
    # THEN every frame is there, at its hand-computed position, and every byte was read once
    assert recs.dtype == FRAME_RECORD_DTYPE and recs.shape == (n_bad + 1,)
    assert np.array_equal(recs["offset"][:n_bad], np.arange(n_bad, dtype=np.uint64) * 3)
    assert np.all(recs["result"][:n_bad] == FrameResult.BAD_INCOMPAT)
    assert np.all(recs["length"][:n_bad] == 3) and np.all(recs["incompat_flags"][:n_bad] == 2)
    last = recs[-1]
    assert (int(last["offset"]), int(last["result"]), int(last["kind"])) == (
        3 * n_bad, FrameResult.OK, FrameKind.OBSTACLE)
    (ref,) = _pymavlink_decode(ANCHOR_REALISTIC)
    assert list(last["obstacle"]["distances_cm"]) == list(ref.distances)
    s = parser.stats
    assert (s.bytes, s.bad_incompat, s.accepted, s.garbage_bytes) == (len(stream), n_bad, 1, 0)
    # and the records equal those of the same stream fed in small pieces (any chunking)
    p2 = FrameParser()
    pieces = [p2.feed_records(stream[i:i + 30000]) for i in range(0, len(stream), 30000)]
    assert np.concatenate(pieces).tobytes() == recs.tobytes()


# ---- reset --------------------------------------------------------------------------------

def test_reset_drops_a_half_frame_and_restarts_positions_and_counters() -> None:
    # GIVEN a parser that has seen garbage and half a frame
    parser = FrameParser()
    assert parser.feed(b"xyz" + ANCHOR_REALISTIC[:100]) == []
    assert parser.stats.bytes == 103
    # WHEN reset THEN every counter is 0 ...
    parser.reset()
    assert parser.stats.bytes == 0 and parser.stats.garbage_bytes == 0
    # ... and the next whole frame starts at position 0 (the half frame is forgotten)
    (f,) = parser.feed(ANCHOR_REALISTIC)
    assert (f.result, f.offset, f.length) == (FrameResult.OK, 0, 179)
    assert parser.stats.bytes == 179 and parser.stats.accepted == 1


def test_reset_keeps_the_avoidance() -> None:
    av = Avoidance()
    parser = FrameParser(av)
    parser.reset()
    assert parser.avoidance is av


# ---- caller-argument errors name the field -------------------------------------------------

@pytest.mark.parametrize(("kwargs", "pattern"), [
    (dict(avoidance="av"), r"^avoidance: expected Avoidance or None, got str$"),
    (dict(avoidance=AvoidanceParams()),
     r"^avoidance: expected Avoidance or None, got AvoidanceParams$"),
    (dict(steps=-1), r"^steps: -1 does not fit uint32"),
    (dict(steps=1 << 32), r"^steps: 4294967296 does not fit uint32"),
    (dict(steps="1"), r"^steps: expected an integer"),
    (dict(steps=64 | 1), r"^steps: unknown bits 0x40; use STEP_\* only$"),
    (dict(steps=0x30 | 7), r"^steps: unknown bits 0x30; use STEP_\* only$"),
    (dict(t0_us=-1), r"^t0_us: -1 does not fit uint64"),
    (dict(t0_us=1 << 64), r"^t0_us: 18446744073709551616 does not fit uint64"),
    (dict(byte_ns=-1), r"^byte_ns: -1 does not fit uint32"),
    (dict(byte_ns=1 << 32), r"^byte_ns: 4294967296 does not fit uint32"),
    (dict(byte_ns=0.5), r"^byte_ns: expected an integer"),
], ids=["avoidance_str", "avoidance_params", "steps_neg", "steps_2^32", "steps_str",
        "steps_0x41", "steps_0x37", "t0_neg", "t0_2^64", "byte_ns_neg", "byte_ns_2^32",
        "byte_ns_frac"])
def test_parser_arguments_errors_name_the_field(kwargs: dict[str, Any], pattern: str) -> None:
    with pytest.raises(InputError, match=pattern):
        FrameParser(**kwargs)


def test_parser_arguments_at_their_c_limits_are_accepted() -> None:
    # uint64 t0_us and uint32 byte_ns/steps (bf_frame_cycle_t): the largest values are fine
    parser = FrameParser(Avoidance(), t0_us=(1 << 64) - 1, byte_ns=(1 << 32) - 1, steps=15)
    assert parser.feed(b"") == [] and parser.stats.bytes == 0


@pytest.mark.parametrize(("kwargs", "pattern"), [
    (dict(yaw_rad=1_000_000.5), r"^yaw_rad: "),
    (dict(yaw_rad=-1_000_000.5), r"^yaw_rad: "),
    (dict(yaw_rad="0"), r"^yaw_rad: expected a real number"),
    (dict(vel_ned=(1001.0, 0.0, 0.0)), r"^vel_ned: every element must have \|value\| <= 1000$"),
    (dict(vel_ned=(0.0, -1000.5, 0.0)), r"^vel_ned: every element must have \|value\| <= 1000$"),
    (dict(vel_ned=(1.0, 2.0)), r"^vel_ned: expected shape \(3,\)"),
    (dict(thrust_sp_ned=(0.0, 0.0, 1000.5)),
     r"^thrust_sp_ned: every element must have \|value\| <= 1000$"),
    (dict(thrust_sp_ned=(0.0, float("nan"), 0.0)), r"^thrust_sp_ned: every element must be finite$"),
], ids=["yaw_big", "yaw_small", "yaw_str", "vel_1001", "vel_1000.5", "vel_shape", "sp_big",
        "sp_nan"])
def test_cycle_argument_errors_name_the_field(kwargs: dict[str, Any], pattern: str) -> None:
    # GIVEN a parser with a module: the cycle arguments are checked before any byte is read
    parser = FrameParser(Avoidance())
    with pytest.raises(InputError, match=pattern):
        parser.feed(_scan(), **kwargs)
    assert parser.stats.bytes == 0


def test_velocity_and_setpoint_bounds_are_the_avoidance_apis() -> None:
    # GIVEN the Avoidance API's own bounds (1000 per element for vel_ned and thrust_sp_ned)
    av = Avoidance()
    for bad in ((1000.5, 0.0, 0.0), (0.0, 0.0, -1001.0)):
        with pytest.raises(InputError, match="vel_ned"):
            av.thrust(0, bad)
        with pytest.raises(InputError, match="thrust_sp_ned"):
            av.apply(bad)
    # THEN the frame path accepts exactly what the module accepts: 1000 is in range
    parser = FrameParser(Avoidance())
    (f,) = parser.feed(_scan(), vel_ned=(1000.0, -1000.0, 0.0), thrust_sp_ned=(0.0, 0.0, -0.5))
    assert f.ingest_status == Status.BF_OK


def test_yaw_at_the_c_bound_is_accepted() -> None:
    # |yaw_rad| <= 1e6 is the C ingest's documented bound (BF_ERR_INGEST_YAW)
    (f,) = FrameParser(Avoidance()).feed(_scan(), yaw_rad=1.0e6)
    assert f.ingest_status == Status.BF_OK


@pytest.mark.parametrize(("msgid", "pattern"), [
    (-1, r"^msgid: -1 does not fit uint32"),
    (1 << 32, r"^msgid: 4294967296 does not fit uint32"),
    ("330", r"^msgid: expected an integer"),
])
def test_message_info_errors_name_msgid(msgid: Any, pattern: str) -> None:
    with pytest.raises(InputError, match=pattern):
        message_info(msgid)


@pytest.mark.parametrize("msgid", [0, 330, 52330])
def test_message_info_echoes_the_id_with_pymavlinks_crc_extra(msgid: int) -> None:
    cls = corpus.message_classes()[msgid]
    info = message_info(msgid)
    assert info.msgid == msgid and info.known and info.crc_extra == cls.crc_extra


def test_message_info_of_an_unknown_id_echoes_the_id() -> None:
    info = message_info(0x00FD00)
    assert info.msgid == 0x00FD00 and not info.known


# ---- documented defaults, against the module called directly ------------------------------

def test_default_t0_and_byte_ns_stamp_every_frame_at_zero() -> None:
    # GIVEN defaults: t0_us 0 and byte_ns 0 ("0 stamps every frame with t0_us")
    parser = FrameParser(Avoidance())
    # WHEN a frame ends after 3000 bytes THEN it is stamped 0 (even 1 ns per byte would give 3 us)
    (f,) = parser.feed(b"\x00" * 2821 + _scan())
    assert f.now_us == 0 and f.ingest_status == Status.BF_OK


def test_default_byte_ns_is_zero_with_a_given_t0() -> None:
    (f,) = FrameParser(Avoidance(), t0_us=7_000).feed(b"\x00" * 5000 + _scan())
    assert f.now_us == 7_000


def test_explicit_byte_ns_stamps_the_last_byte() -> None:
    # 1 ns per byte: the frame's last byte is at position 5000 + 155 - 1 -> (5155 * 1) // 1000 us
    scan = _scan()
    (f,) = FrameParser(Avoidance(), t0_us=7_000, byte_ns=1).feed(b"\x00" * 5000 + scan)
    assert f.now_us == 7_000 + (5000 + len(scan)) // 1000


def test_default_yaw_is_zero_and_default_setpoint_is_hover() -> None:
    # GIVEN one element dead ahead at 3 m in BODY_FRD, gain 1, Dmax 10 m
    params = AvoidanceParams(gain=1.0)
    frame = _scan()
    # WHEN fed with no yaw / setpoint given
    (f,) = FrameParser(Avoidance(params), t0_us=1_000_000).feed(frame)
    assert f.steps_run == 7
    # THEN the repulsion is that of yaw 0: (10/3 - 1) pointing south (180 deg), not rotated
    assert math.hypot(*f.thrust_ne) == pytest.approx(10.0 / 3.0 - 1.0, rel=1e-6)
    assert math.degrees(math.atan2(f.thrust_ne[1], f.thrust_ne[0])) % 360.0 == pytest.approx(
        180.0, abs=1e-4)
    # and every output equals the module called directly with yaw 0 and hover (0, 0, -0.5)
    ref = Avoidance(params)
    assert ref.ingest(f.obstacle(), 0.0, f.now_us) == Status.BF_OK
    assert tuple(float(x) for x in ref.thrust(f.now_us)) == f.thrust_ne
    assert tuple(float(x) for x in ref.apply((0.0, 0.0, -0.5))) == f.thrust_sp_ned


def test_default_setpoint_without_obstacles_is_hover_unchanged() -> None:
    # GIVEN a scan with nothing in range: no repulsion, nothing to saturate
    frame = _scan(distances=[1001] * 72)
    (f,) = FrameParser(Avoidance()).feed(frame)
    # THEN the apply step returns hover, (0, 0, -0.5), exactly
    assert f.thrust_ne == (0.0, 0.0)
    assert f.thrust_sp_ned == (0.0, 0.0, -0.5)


@pytest.mark.parametrize("sp", [(0.05, 0.1, -0.5), (-0.1, 0.05, -0.4), (0.0, -0.2, -0.6)])
def test_setpoint_reaches_the_apply_step_component_by_component(sp: tuple[float, ...]) -> None:
    # GIVEN a scan with nothing in range and a setpoint with distinct components
    frame = _scan(distances=[1001] * 72)
    (f,) = FrameParser(Avoidance()).feed(frame, thrust_sp_ned=sp)
    # THEN the output is the module's apply of that very setpoint
    ref = Avoidance()
    ref.ingest(f.obstacle(), 0.0, f.now_us)
    ref.thrust(f.now_us)
    assert tuple(float(x) for x in ref.apply(sp)) == f.thrust_sp_ned
    assert f.thrust_sp_ned == pytest.approx(sp, abs=1e-7)


@pytest.mark.parametrize("vel", [(0.0, 3.0, 0.0), (2.0, 2.0, 1.0), (0.0, 2.5, -2.0)])
def test_velocity_reaches_the_thrust_step_component_by_component(vel: tuple[float, ...]) -> None:
    # GIVEN one element at 3 m, 90 deg to the right (east at yaw 0), braking on, approach on
    params = AvoidanceParams(gain=0.1, approach_gain=1.0)
    frame = _scan(distances=[65535] * 18 + [300] + [65535] * 53)
    # WHEN fed with a velocity whose components differ
    (f,) = FrameParser(Avoidance(params), t0_us=1_000_000).feed(
        frame, vel_ned=vel, thrust_sp_ned=(0.0, 0.1, -0.5))
    assert f.steps_run == 7 and f.ingest_status == Status.BF_OK
    # THEN thrust and apply equal the module fed the same velocity directly
    ref = Avoidance(params)
    ref.ingest(f.obstacle(), 0.0, f.now_us)
    assert tuple(float(x) for x in ref.thrust(f.now_us, vel)) == f.thrust_ne
    assert tuple(float(x) for x in ref.apply((0.0, 0.1, -0.5))) == f.thrust_sp_ned


def test_feed_records_default_yaw_is_zero() -> None:
    # GIVEN the same element dead ahead at 3 m, fed through feed_records without a yaw
    params = AvoidanceParams(gain=1.0)
    (rec,) = FrameParser(Avoidance(params), t0_us=1_000_000).feed_records(_scan())
    t = (float(rec["thrust_ne"][0]), float(rec["thrust_ne"][1]))
    # THEN the push is straight south (yaw 0), as the module ingesting at yaw 0 computes
    assert math.degrees(math.atan2(t[1], t[0])) % 360.0 == pytest.approx(180.0, abs=1e-4)
    ref = Avoidance(params)
    ref.ingest(ObstacleDistance.from_record(rec["obstacle"]), 0.0, int(rec["now_us"]))
    assert tuple(float(x) for x in ref.thrust(int(rec["now_us"]))) == t
