"""The C MAVLink input path (bf_frame_*) through CFFI: hand-worked frames, GIVEN/WHEN/THEN."""

from __future__ import annotations

import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from bambi_fw._native import ffi, lib
from bambi_fw.avoidance import Avoidance, AvoidanceParams
from bambi_fw.errors import InputError, InvalidMessageError
from bambi_fw.mavlink import corpus
from bambi_fw.mavlink.corpus import ANCHOR_REALISTIC, ANCHOR_TESTSUITE, build_frame
from bambi_fw.mavlink.dialect import dialect
from bambi_fw.mavlink.frames import (
    FRAME_RECORD_DTYPE,
    STEP_INGEST,
    FrameKind,
    FrameParser,
    FrameResult,
    decode_stream,
    message_info,
)
from bambi_fw.status import Status

ROOT = Path(__file__).resolve().parents[2]
D = dialect()


def _x25(data: bytes) -> int:
    """Independent X.25 (CRC-16/MCRF4XX), as in the MAVLink spec."""
    crc = 0xFFFF
    for b in data:
        t = (b ^ crc) & 0xFF
        t = (t ^ (t << 4)) & 0xFF
        crc = ((crc >> 8) ^ (t << 8) ^ (t << 3) ^ (t >> 4)) & 0xFFFF
    return crc


def _scan(seq: int = 0, **kw: object) -> bytes:
    """A plausible BODY_FRD scan, encoded by pymavlink."""
    fields: dict[str, object] = dict(
        time_usec=5, sensor_type=0, distances=[300] * 10 + [65535] * 62, increment=5,
        min_distance=20, max_distance=1000, increment_f=0.0, angle_offset=0.0, frame=12)
    fields.update(kw)
    return corpus.pack(D.MAVLink_obstacle_distance_message(**fields), seq=seq)


# ---- the two anchor frames (anchors-collision.md §5) ----------------------------------

def test_anchor_crcs_match_an_independent_x25_with_crc_extra_23() -> None:
    # GIVEN the two documented frames WHEN their CRC is recomputed over header+payload+23
    for frame, crc in corpus.ANCHOR_CRCS.items():
        # THEN it is the documented value, and the frames carry it little-endian at the end
        assert _x25(frame[1:-2] + bytes([23])) == crc
        assert int.from_bytes(frame[-2:], "little") == crc
        assert len(frame) == 179 and frame[1] == 167


def test_anchor_testsuite_frame_decodes_every_field() -> None:
    # GIVEN the c_library_v2 testsuite frame WHEN the C path decodes it
    (f,) = decode_stream(ANCHOR_TESTSUITE)
    # THEN it is accepted and every field is the testsuite value
    assert f.result == FrameResult.OK and f.kind == FrameKind.OBSTACLE
    assert (f.offset, f.length, f.msgid, f.seq, f.sysid, f.compid) == (0, 179, 330, 0, 1, 1)
    assert (f.version, f.payload_len, f.checksum, f.signed) == (2, 167, 0xFAEA, False)
    o = f.obstacle_record
    assert o is not None
    assert int(o["time_usec"]) == 93372036854775807
    assert list(o["distances_cm"]) == list(range(17651, 17723))
    assert (int(o["min_distance_cm"]), int(o["max_distance_cm"])) == (25139, 25243)
    assert (int(o["sensor_type"]), int(o["increment_deg"]), int(o["frame"])) == (217, 28, 119)
    assert (float(o["increment_f_deg"]), float(o["angle_offset_deg"])) == (1123.0, 1151.0)


def test_anchor_realistic_frame_drives_the_module_through_the_frame_path() -> None:
    # GIVEN the realistic scan (d[0..4] = 5 m, rest max+1, BODY_FRD, Dmax 10 m) and yaw 0
    av = Avoidance(AvoidanceParams(gain=1.0))
    parser = FrameParser(av, t0_us=1_000_000)
    # WHEN it is fed through the C path with ingest, thrust and apply
    (f,) = parser.feed(ANCHOR_REALISTIC)
    # THEN |F| = (10/5 - 1) * coherence, the five equal weights at 0..20 deg giving
    # |sum u| / 5 = (1 + 2 cos 5 + 2 cos 10) / 5, pointing away from their centre at 10 deg
    assert f.checksum == 0xE122 and f.seq == 1
    assert f.ingest_status == Status.BF_OK and f.thrust_status == Status.BF_OK
    coherence = (1 + 2 * math.cos(math.radians(5)) + 2 * math.cos(math.radians(10))) / 5
    assert math.hypot(*f.thrust_ne) == pytest.approx(coherence, rel=1e-6)
    bearing = math.degrees(math.atan2(-f.thrust_ne[1], -f.thrust_ne[0]))
    assert bearing == pytest.approx(10.0, abs=1e-4)
    # and the result equals the module fed the pymavlink-decoded message directly
    ref = Avoidance(AvoidanceParams(gain=1.0))
    ref.ingest(f.obstacle(), 0.0, f.now_us)
    assert tuple(float(x) for x in ref.thrust(f.now_us)) == f.thrust_ne


# ---- acceptance rules -------------------------------------------------------------------

def test_crc_without_crc_extra_23_is_rejected() -> None:
    # GIVEN the realistic payload checksummed with CRC_EXTRA 0 instead of 23
    frame = build_frame(330, ANCHOR_REALISTIC[10:-2], seq=1, extra=0)
    # WHEN decoded THEN the frame is dropped as a bad CRC, whole
    (f,) = decode_stream(frame)
    assert f.result == FrameResult.BAD_CRC and f.length == 179 and f.obstacle_record is None


def test_trimmed_payload_is_zero_extended() -> None:
    # GIVEN a #330 whose fields after element 11 are all 0: MAVLink 2 trims the payload
    frame = _scan(distances=[300] * 12 + [0] * 60, frame=0, increment=0, min_distance=0,
                  max_distance=0)
    assert frame[1] == 8 + 2 * 12  # pymavlink cut the payload after the last non-zero byte
    # WHEN decoded THEN every missing byte reads as zero
    (f,) = decode_stream(frame)
    o = f.obstacle_record
    assert f.result == FrameResult.OK and f.payload_len == 32 and o is not None
    assert list(o["distances_cm"]) == [300] * 12 + [0] * 60
    assert int(o["max_distance_cm"]) == 0 and float(o["increment_f_deg"]) == 0.0


@pytest.mark.parametrize("cut", [0, 1, 100, 157, 158, 166])
def test_payload_cut_anywhere_decodes_like_zero_padding(cut: int) -> None:
    # GIVEN the testsuite payload cut after `cut` bytes, framed with a correct CRC
    payload = ANCHOR_TESTSUITE[10:-2]
    (f,) = decode_stream(build_frame(330, payload[:cut]))
    # THEN the record equals the decode of the payload padded with zeros
    (g,) = decode_stream(build_frame(330, payload[:cut] + bytes(167 - cut)))
    assert f.result == g.result == FrameResult.OK
    assert f.obstacle_record is not None and g.obstacle_record is not None
    assert f.obstacle_record.tobytes() == g.obstacle_record.tobytes()


def test_longer_payload_than_the_message_is_accepted_and_cut() -> None:
    # GIVEN a 200-byte payload for #330 (167 defined)
    payload = ANCHOR_TESTSUITE[10:-2] + bytes(range(33))
    (f,) = decode_stream(build_frame(330, payload))
    # THEN pymavlink's rule holds: accepted, decoded from the first 167 bytes
    assert f.result == FrameResult.OK and f.length == 212
    assert f.obstacle_record is not None and int(f.obstacle_record["frame"]) == 119


def test_unknown_message_id_consumes_its_frame_and_signature() -> None:
    # GIVEN a signed frame of an id that is not in the dialect, then a good frame
    unknown = build_frame(0x00FD00, b"", signature=bytes(13))
    (a, b) = decode_stream(unknown + ANCHOR_REALISTIC)
    # THEN the first is UNKNOWN_ID over 10 + 0 + 2 + 13 bytes, the second is found
    assert (a.result, a.length, a.signed) == (FrameResult.UNKNOWN_ID, 25, True)
    assert (b.result, b.offset) == (FrameResult.OK, 25)


def test_regression_signed_bad_crc_frame_ends_after_its_signature() -> None:
    # Found by the fuzz target in its first seconds: for a signed frame whose CRC does
    # not check, mavgen reports BAD_CRC already on the second CRC byte and then still
    # reads 13 signature bytes. The frame path used to close the record there (length
    # 12) and count the signature as garbage.
    stream = bytes.fromhex("fd25a700" "fd00010101a70000fd00" "010101a70001014a")
    parser = FrameParser()
    frames = parser.feed(stream)
    # the signed unknown-id frame at offset 4 still waits for 7 signature bytes
    assert [(f.result, f.offset, f.length) for f in frames] == [(FrameResult.BAD_INCOMPAT, 0, 3)]
    assert parser.stats.garbage_bytes == 1
    (g,) = parser.feed(bytes(7))
    assert (g.result, g.offset, g.length, g.signed) == (FrameResult.UNKNOWN_ID, 4, 25, True)
    assert parser.stats.garbage_bytes == 1


def test_signed_frames_are_accepted_unverified_and_marked() -> None:
    # GIVEN a #330 signed by pymavlink with some key (no key on the receiving side)
    frame = corpus.pack(corpus.obstacle_message(__import__("random").Random(3), kind="scan"),
                        signing_key=bytes(32), link_id=2, timestamp=77)
    (f,) = decode_stream(frame)
    # THEN it is accepted on its CRC, marked signed, 13 bytes longer
    assert f.result == FrameResult.OK and f.signed and f.length == 12 + f.payload_len + 13
    # and a signed frame with a wrong CRC is dropped whole, signature included
    bad = frame[: -15] + bytes([frame[-15] ^ 1]) + frame[-14:]
    (g,) = decode_stream(bad)
    assert g.result == FrameResult.BAD_CRC and g.length == len(frame)


def test_bad_incompat_flags_drop_three_bytes_and_resync_inside() -> None:
    # GIVEN a frame header with incompat_flags 0x02 whose "payload" holds a real frame
    inner = _scan(seq=9)
    stream = bytes([0xFD, len(inner), 0x02]) + inner
    # WHEN decoded THEN the header is dropped after 3 bytes and the inner frame is found
    (a, b) = decode_stream(stream)
    assert (a.result, a.length, a.incompat_flags, a.payload_len) == (
        FrameResult.BAD_INCOMPAT, 3, 0x02, len(inner))
    assert (b.result, b.offset, b.seq) == (FrameResult.OK, 3, 9)


def test_garbage_between_frames_is_skipped_and_counted() -> None:
    # GIVEN frames with garbage before, between and after (no magic bytes in it)
    g1, g2, g3 = b"\x00\x01hello", b"\x55" * 17, b"tail"
    parser = FrameParser()
    frames = parser.feed(g1 + ANCHOR_REALISTIC + g2 + ANCHOR_TESTSUITE + g3)
    # THEN both frames are found at their offsets and every garbage byte is counted
    assert [(f.offset, f.result) for f in frames] == [
        (len(g1), FrameResult.OK), (len(g1) + 179 + len(g2), FrameResult.OK)]
    s = parser.stats
    assert s.garbage_bytes == len(g1 + g2 + g3) and s.bytes == len(g1 + g2 + g3) + 2 * 179
    assert (s.accepted, s.obstacle, s.bad_crc) == (2, 2, 0)


def test_mavlink1_frame_is_accepted() -> None:
    # GIVEN a HEARTBEAT in MAVLink 1 framing
    hb = D.MAVLink_heartbeat_message(2, 3, 0, 0, 4, 3)
    (f,) = decode_stream(corpus.pack(hb, seq=5, version=1))
    # THEN it is accepted with header fields read from the 6-byte header
    assert (f.result, f.version, f.msgid, f.seq, f.length, f.kind) == (
        FrameResult.OK, 1, 0, 5, 6 + 9 + 2, FrameKind.OTHER)


def test_collision_avoidance_status_decodes_every_field() -> None:
    # GIVEN a COLLISION_AVOIDANCE_STATUS with a NaN bearing (no direction known)
    msg = D.MAVLink_collision_avoidance_status_message(
        123, [0.5, -0.25, -0.5], 4.0, 4.5, 0.125, -1.5, 0.25, 0.75, float("nan"), -104, 5)
    (f,) = decode_stream(corpus.pack(msg))
    # THEN every field arrives as sent
    c = f.ca_status
    assert f.kind == FrameKind.CA_STATUS and c is not None
    assert (c.time_usec, c.desired_thrust_ned) == (123, (0.5, -0.25, -0.5))
    assert (c.lowest_distance_m, c.lowest_distance_filtered_m) == (4.0, 4.5)
    assert (c.avoidance_thrust_ne, c.thrust_sp_ne) == ((0.125, -1.5), (0.25, 0.75))
    assert math.isnan(c.obstacle_bearing_rad) and (c.last_status, c.flags) == (-104, 5)


# ---- streaming, capacity, timing -----------------------------------------------------------

def test_splitting_the_stream_anywhere_changes_nothing() -> None:
    # GIVEN a stream of several frames and garbage
    stream = b"xy" + ANCHOR_TESTSUITE + b"\xfd\x01\x04" + ANCHOR_REALISTIC * 2 + b"\xfe"
    whole = FrameParser().feed_records(stream)
    # WHEN fed one byte at a time THEN the records are identical
    p = FrameParser()
    parts = [p.feed_records(stream[i:i + 1]) for i in range(len(stream))]
    assert np.concatenate(parts).tobytes() == whole.tobytes()


def test_full_output_array_stops_consumption_at_a_frame_end() -> None:
    # GIVEN three frames and room for one record WHEN fed in one C call
    p = ffi.new("bf_frame_parser_t *")
    assert lib.bf_frame_parser_init(p) == Status.BF_OK
    data = ANCHOR_REALISTIC * 3
    out = ffi.new("bf_frame_record_t[1]")
    res = ffi.new("bf_frame_feed_result_t *")
    assert lib.bf_frame_feed(p, data, len(data), out, 1, res) == Status.BF_OK
    # THEN it stops right after the first frame, so the caller continues from there
    assert (res.consumed, res.records, res.frames) == (179, 1, 1)
    # and without an output array everything is consumed and counted
    assert lib.bf_frame_feed(p, data, len(data), ffi.NULL, 0, res) == Status.BF_OK
    assert (res.consumed, res.records, res.frames, res.accepted) == (537, 0, 3, 3)


def test_receive_time_is_the_time_of_the_last_byte() -> None:
    # GIVEN a 115200 baud link (86806 ns per byte) starting at t0 = 1 s, 21 garbage bytes
    parser = FrameParser(Avoidance(), t0_us=1_000_000, byte_ns=86806)
    (f,) = parser.feed(b"\x00" * 21 + ANCHOR_REALISTIC)
    # THEN now_us = t0 + 200 bytes * 86.806 us (floored)
    assert f.now_us == 1_000_000 + (200 * 86806) // 1000


def test_rejected_scan_leaves_the_module_untouched() -> None:
    # GIVEN a module that ingested one scan, and a scan with a NaN increment_f
    av = Avoidance()
    parser = FrameParser(av, steps=STEP_INGEST)
    parser.feed(_scan())
    before = av.state_bytes()
    (f,) = parser.feed(_scan(increment_f=float("nan")))
    # THEN the frame is accepted but the ingest rejected, nothing in the module changed
    assert f.result == FrameResult.OK and f.ingest_status == Status.BF_ERR_OBSTACLE_ANGLE
    assert av.state_bytes() == before and parser.stats.ingest_rejected == 1
    # and the Python view of that message raises the documented exception
    with pytest.raises(InvalidMessageError):
        f.obstacle()


def test_every_step_reports_its_status_per_frame() -> None:
    # GIVEN a thesis2018 module and a setpoint that must saturate
    av = Avoidance(AvoidanceParams(profile="thesis2018"))
    parser = FrameParser(av)
    (f,) = parser.feed(_scan(distances=[50] * 72), thrust_sp_ned=(0.0, 0.0, -0.5),
                       vel_ned=(1, 0, 0))
    # THEN each step ran and says what it did
    assert f.steps_run == 7  # ingest | thrust | apply
    assert f.ingest_status == Status.BF_OK and f.apply_status == Status.BF_INFO_SATURATED
    limit = 0.5 * math.tan(math.radians(45))
    assert math.hypot(f.thrust_sp_ned[0], f.thrust_sp_ned[1]) <= limit + 1e-6


# ---- C API edges -----------------------------------------------------------------------

def test_null_arguments_are_rejected_without_side_effects() -> None:
    p = ffi.new("bf_frame_parser_t *")
    lib.bf_frame_parser_init(p)
    res = ffi.new("bf_frame_feed_result_t *")
    av = ffi.new("bf_avoidance_t *")
    assert lib.bf_frame_feed(ffi.NULL, b"x", 1, ffi.NULL, 0, res) == Status.BF_ERR_NULL
    assert lib.bf_frame_feed(p, ffi.NULL, 1, ffi.NULL, 0, res) == Status.BF_ERR_NULL
    assert lib.bf_frame_feed(p, b"x", 1, ffi.NULL, 0, ffi.NULL) == Status.BF_ERR_NULL
    assert lib.bf_frame_feed_avoid(p, av, ffi.NULL, b"x", 1, ffi.NULL, 0, res) == Status.BF_ERR_NULL
    assert lib.bf_frame_feed(p, ffi.NULL, 0, ffi.NULL, 0, res) == Status.BF_OK
    assert lib.bf_frame_parser_init(ffi.NULL) == Status.BF_ERR_NULL
    assert lib.bf_frame_cycle_default(ffi.NULL) == Status.BF_ERR_NULL
    assert lib.bf_frame_get_stats(p, ffi.NULL) == Status.BF_ERR_NULL
    assert lib.bf_frame_msg_lookup(1, ffi.NULL) == Status.BF_ERR_NULL
    s = ffi.new("bf_frame_stats_t *")
    lib.bf_frame_get_stats(p, s)
    assert s.bytes == 0  # nothing was consumed by the rejected calls


def test_python_arguments_are_checked_before_any_c_call() -> None:
    parser = FrameParser(Avoidance())
    with pytest.raises(InputError):
        parser.feed("not bytes")
    with pytest.raises(InputError):
        parser.feed(b"", yaw_rad=float("nan"))
    with pytest.raises(InputError):
        parser.feed(b"", vel_ned=(1, 2))
    with pytest.raises(InputError):
        parser.feed(b"", thrust_sp_ned=(0, 0, float("inf")))
    with pytest.raises(InputError):
        FrameParser(steps=64)
    with pytest.raises(InputError):
        FrameParser(byte_ns=-1)
    with pytest.raises(InputError):
        decode_stream(corpus.pack(D.MAVLink_heartbeat_message(2, 3, 0, 0, 4, 3)))[0].obstacle()
    assert parser.stats.bytes == 0


def test_message_table_is_the_dialect_pymavlink_knows() -> None:
    # GIVEN mavgen's C CRC_EXTRA table and pymavlink's message map, both from bambi.xml
    classes = corpus.message_classes()
    for msgid, cls in classes.items():
        info = message_info(msgid)
        assert info.known and info.crc_extra == cls.crc_extra and info.max_len == cls.unpacker.size
        assert info.min_len <= info.max_len
    assert message_info(330).crc_extra == 23 and message_info(330).min_len == 158
    # THEN no id outside the dialect is known to C (all 16-bit ids, a sample above)
    unknown = [i for i in list(range(65536)) + [65536, 52329, 1 << 23, (1 << 24) - 1, 1 << 24]
               if i not in classes]
    assert not any(message_info(i).known for i in unknown)


def test_record_dtype_mirrors_the_c_struct() -> None:
    assert FRAME_RECORD_DTYPE.itemsize == ffi.sizeof("bf_frame_record_t")
    # every byte belongs to a field, so numpy copies (concatenate, slicing) keep them all
    sizes = sum(FRAME_RECORD_DTYPE.fields[n][0].itemsize for n in FRAME_RECORD_DTYPE.names)
    assert sizes == FRAME_RECORD_DTYPE.itemsize
    for enum_cls, ctype, prefix in ((FrameResult, "bf_frame_result_t", "BF_FRAME_"),
                                    (FrameKind, "bf_frame_kind_t", "BF_FRAME_KIND_")):
        c_enum = ffi.typeof(ctype).relements
        assert {m.name: m.value for m in enum_cls} == {
            k.removeprefix(prefix): v for k, v in c_enum.items()}


@pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc not installed")
def test_frame_path_is_freestanding_and_stateless(tmp_path: Path) -> None:
    # GIVEN bf_frame.c compiled alone, freestanding, with only native/include on the path
    obj = tmp_path / "bf_frame.o"
    subprocess.run(["gcc", "-std=c99", "-O2", "-ffreestanding", "-Wall", "-Wextra", "-Wconversion",
                    "-Werror", f"-I{ROOT / 'native/include'}", "-c",
                    str(ROOT / "native/src/bf_frame.c"), "-o", str(obj)], check=True)
    syms = subprocess.run(["nm", str(obj)], capture_output=True, text=True, check=True).stdout
    kinds = {(line.split()[-2], line.split()[-1]) for line in syms.splitlines()}
    # THEN it needs nothing but memcpy/memset and the avoidance module ...
    undefined = {name for kind, name in kinds if kind == "U"}
    assert undefined <= {"memcpy", "memset", "bf_avoidance_ingest", "bf_avoidance_thrust",
                         "bf_avoidance_apply"}
    # ... and holds no writable state: no .data/.bss symbols (mavgen's channel globals unused)
    assert not [name for kind, name in kinds if kind in "bBdDcC"]


def test_frame_path_passes_yaw_and_velocity_like_the_module_called_directly() -> None:
    # GIVEN one element 3 m ahead (BODY_FRD, Dmax 10 m), yaw 30 deg, closing on it at 3 m/s
    # and a setpoint of 0.1 towards it; repulsion on (gain 0.1)
    yaw = math.radians(30.0)
    u = (math.cos(yaw), math.sin(yaw))  # the element's NED direction
    vel = (3.0 * u[0], 3.0 * u[1], 0.0)
    sp = (0.1 * u[0], 0.1 * u[1], -0.5)
    params = AvoidanceParams(gain=0.1)
    frame = _scan(distances=[300] + [65535] * 71, max_distance=1000)
    # WHEN it goes through the frame path
    (f,) = FrameParser(Avoidance(params), t0_us=1_000_000).feed(
        frame, yaw_rad=yaw, vel_ned=vel, thrust_sp_ned=sp)
    # THEN the repulsion is eq. 3.12 on the element's NED bearing yaw + 0: 0.1 (10/3 - 1)
    # pointing to 210 deg (a frame path ingesting at yaw 0 would push to 180 deg)
    assert f.ingest_status == Status.BF_OK and f.thrust_status == Status.BF_OK
    assert math.hypot(*f.thrust_ne) == pytest.approx(0.1 * (10.0 / 3.0 - 1.0), rel=1e-6)
    assert math.degrees(math.atan2(f.thrust_ne[1], f.thrust_ne[0])) % 360.0 == pytest.approx(210.0, abs=1e-4)
    # AND the velocity reached the braking layer: 3 m/s at 3 m cannot stop short of d_keep,
    # so the braked setpoint pushes away at the whole tilt limit, 0.5 tan 45 = 0.5, along -u,
    # not setpoint + repulsion = (0.1 - 0.2333) u as without a velocity
    ne = f.thrust_sp_ned[:2]
    assert f.apply_status == Status.BF_INFO_SATURATED
    assert ne[0] == pytest.approx(-0.5 * u[0], abs=1e-5) and ne[1] == pytest.approx(-0.5 * u[1], abs=1e-5)
    # AND every output equals the module fed the same message, yaw and velocity directly
    ref = Avoidance(params)
    assert ref.ingest(f.obstacle(), yaw, f.now_us) == Status.BF_OK
    assert tuple(float(x) for x in ref.thrust(f.now_us, vel)) == f.thrust_ne
    assert tuple(float(x) for x in ref.apply(sp)) == f.thrust_sp_ned
    # (and without the velocity the module would not have braked: the case tells them apart)
    bare = Avoidance(params)
    bare.ingest(f.obstacle(), yaw, f.now_us)
    bare.thrust(f.now_us)
    free = bare.apply(sp)
    assert free[0] == pytest.approx((0.1 - 0.1 * (10.0 / 3.0 - 1.0)) * u[0], abs=1e-6)
