"""The Python boundary of the MAVLink input path: nothing that arrives from the wire can
raise anything but the documented exceptions, and the module's invariants hold for any
byte stream (hypothesis; the C side gets the same treatment under libFuzzer)."""

from __future__ import annotations

import math
import random
from typing import Any

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bambi_fw.avoidance import Avoidance, AvoidanceParams, ObstacleDistance
from bambi_fw.errors import BambiError, InputError, InvalidMessageError
from bambi_fw.fuzz import differential as diff
from bambi_fw.mavlink import corpus
from bambi_fw.mavlink.dialect import new_mavlink
from bambi_fw.mavlink.frames import MAX_FRAME_LEN, STEP_INGEST, FrameKind, FrameParser

SETTINGS = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])

_profiles = st.sampled_from([AvoidanceParams(), AvoidanceParams(profile="thesis2018"),
                             AvoidanceParams(filter_cutoff_hz=5.0, approach_gain=1.0)])
_streams = st.one_of(
    st.binary(max_size=800),
    st.integers(0, 2**32 - 1).map(lambda s: diff.random_stream(random.Random(s))),
    st.lists(st.sampled_from(diff.frame_pool()), max_size=6).map(b"".join),
)
_vec = st.none() | st.tuples(*[st.floats(-1000, 1000, allow_nan=False)] * 3)
_sp = st.none() | st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 0))


def _check_frame_view(frame: Any) -> None:
    """Frame -> ObstacleDistance -> Avoidance.ingest: only the documented exceptions."""
    if frame.kind != FrameKind.OBSTACLE:
        return
    try:
        msg = frame.obstacle()
    except InvalidMessageError:
        rec = frame.obstacle_record
        assert not (math.isfinite(float(rec["increment_f_deg"]))
                    and math.isfinite(float(rec["angle_offset_deg"])))
        return
    try:
        Avoidance().ingest(msg, 0.0, 1_000_000)
    except (InvalidMessageError, InputError):
        pass


@SETTINGS
@given(stream=_streams, params=_profiles, yaw=st.floats(-10, 10), vel=_vec, sp=_sp,
       byte_ns=st.sampled_from([0, 86806, 10**6]), cut=st.integers(0, 800))
def test_any_stream_goes_through_the_harness_without_raising(
        stream: bytes, params: AvoidanceParams, yaw: float, vel: Any, sp: Any, byte_ns: int,
        cut: int) -> None:
    av = Avoidance(params)
    parser = FrameParser(av, t0_us=1_000_000, byte_ns=byte_ns)
    # WHEN the stream arrives in two pieces, cut anywhere THEN no exception at all
    frames = parser.feed(stream[:cut], yaw_rad=yaw, vel_ned=vel, thrust_sp_ned=sp)
    frames += parser.feed(stream[cut:], yaw_rad=yaw, vel_ned=vel, thrust_sp_ned=sp)
    for f in frames:
        _check_frame_view(f)
        if f.thrust_status >= 0 and f.steps_run & 2:
            assert all(math.isfinite(x) for x in f.thrust_ne)
        if f.apply_status >= 0 and f.steps_run & 4:
            assert all(math.isfinite(x) for x in f.thrust_sp_ned)
            tz = abs(f.thrust_sp_ned[2])
            limit = min(tz * math.tan(params.tilt_max_rad),
                        math.sqrt(max(0.0, params.thr_max**2 - tz**2)))
            assert math.hypot(f.thrust_sp_ned[0], f.thrust_sp_ned[1]) <= limit * (1 + 1e-5) + 1e-7
    r = av.report
    assert all(math.isfinite(x) for x in (*r.desired_thrust_ned, *r.avoidance_thrust_ne,
                                          *r.thrust_sp_ne, r.lowest_distance_m))
    # and every byte is accounted for: garbage + frames + at most one frame in progress
    s = parser.stats
    framed = sum(f.length for f in frames)
    assert s.bytes == len(stream) and s.garbage_bytes + framed <= s.bytes
    assert s.bytes - s.garbage_bytes - framed < MAX_FRAME_LEN
    assert s.accepted + s.bad_crc + s.unknown_id + s.bad_incompat == len(frames)


@SETTINGS
@given(stream=_streams, params=_profiles)
def test_module_state_changes_only_through_accepted_ingests(stream: bytes,
                                                            params: AvoidanceParams) -> None:
    av = Avoidance(params)
    before = av.state_bytes()
    frames = FrameParser(av, steps=STEP_INGEST).feed(stream)
    if not any(f.ingest_status >= 0 for f in frames if f.steps_run):
        assert av.state_bytes() == before


@SETTINGS
@given(stream=_streams)
def test_pymavlink_decodes_of_the_same_bytes_raise_only_documented_errors(stream: bytes) -> None:
    # the other way in: pymavlink (robust parsing) -> ObstacleDistance.from_mavlink
    mav: Any = new_mavlink()
    mav.robust_parsing = True
    for m in mav.parse_buffer(stream) or []:
        if m.get_msgId() == corpus.MSGID_OBSTACLE_DISTANCE:
            try:
                ObstacleDistance.from_mavlink(m)
            except InvalidMessageError:
                assert not (math.isfinite(m.increment_f) and math.isfinite(m.angle_offset))


@settings(max_examples=50, deadline=None)
@given(data=st.one_of(st.text(max_size=5), st.integers(), st.none(), st.lists(st.integers())))
def test_non_bytes_input_is_an_input_error(data: Any) -> None:
    try:
        FrameParser().feed(data)
    except InputError:
        return
    except BambiError as exc:  # pragma: no cover - would be a wrong exception class
        raise AssertionError(f"{type(exc).__name__} instead of InputError") from exc
    raise AssertionError("no exception for a non-bytes input")
