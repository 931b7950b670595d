"""What VehicleLink sends, decoded by pymavlink on the autopilot's end of a loopback UDP socket.

Every field is compared with values worked out by hand from the MAVLink spec (common.xml):
SET_POSITION_TARGET_LOCAL_NED (frame 1 = MAV_FRAME_LOCAL_NED, the mask as given, time_boot_ms
from the vehicle clock, NaN -> 0), the mission upload (MISSION_COUNT, then one MISSION_ITEM_INT
per request: frame 0 = MAV_FRAME_GLOBAL, command 16 = NAV_WAYPOINT, degE7 coordinates, current
only for item 0, bounded MISSION_COUNT retries), COMMAND_LONG for NAV_TAKEOFF (22) and
DO_SET_MODE (176, PX4 main/sub mode), STATUSTEXT, COMMAND_ACK, the HEARTBEAT and poll()'s count.
"""

from __future__ import annotations

import math
import os
import threading
import time
from typing import Any

import numpy as np
import pytest

os.environ.setdefault("MAVLINK20", "1")

from bambi_fw.companion.vehicle import VehicleLink  # noqa: E402
from bambi_fw.mavlink import px4_modes as pm  # noqa: E402
from bambi_fw.mavlink.dialect import dialect  # noqa: E402
from tests.unit.test_companion_vehicle_link import Autopilot, pair  # noqa: E402,F401  (fixture)

M = dialect()

# MAVLink common.xml numbers, written out (not taken from the code under test)
FRAME_GLOBAL = 0
FRAME_LOCAL_NED = 1
CMD_NAV_WAYPOINT = 16
CMD_NAV_TAKEOFF = 22
CMD_DO_SET_MODE = 176
MODE_FLAG_CUSTOM_MODE_ENABLED = 1
MAV_TYPE_ONBOARD_CONTROLLER = 18
MAV_AUTOPILOT_INVALID = 8
MAV_STATE_ACTIVE = 4

Pair = tuple[Autopilot, VehicleLink]


def _of(msgs: list[Any], kind: str) -> list[Any]:
    return [m for m in msgs if m.get_type() == kind]


# ---- SET_POSITION_TARGET_LOCAL_NED ------------------------------------------------------------

@pytest.mark.parametrize("mask", [2048, 2552, 3576])
def test_setpoint_carries_every_field_in_local_ned(pair: Pair, mask: int) -> None:
    ap, link = pair
    link.state.t_s = 12.345
    link.send_setpoint(mask, (1.5, -2.25, -10.0), [0.5, -0.75, 0.125], np.array([0.25, 0.0, -0.5]), 0.75)
    (sp,) = _of(ap.receive(), "SET_POSITION_TARGET_LOCAL_NED")
    assert sp.time_boot_ms == 12345
    assert (sp.target_system, sp.target_component) == (1, 1)
    assert sp.coordinate_frame == FRAME_LOCAL_NED
    assert sp.type_mask == mask
    assert (sp.x, sp.y, sp.z) == (1.5, -2.25, -10.0)
    assert (sp.vx, sp.vy, sp.vz) == (0.5, -0.75, 0.125)
    assert (sp.afx, sp.afy, sp.afz) == (0.25, 0.0, -0.5)
    assert sp.yaw == pytest.approx(0.75)
    assert sp.yaw_rate == 0.0


@pytest.mark.parametrize("yaw", [math.nan, math.inf, -math.inf])
def test_setpoint_with_nan_parts_sends_zeros_not_nan(pair: Pair, yaw: float) -> None:
    # NaN in a used field would make PX4 ignore it; the link sends 0 instead
    ap, link = pair
    link.send_setpoint(2048, (math.nan, 2.0, -5.0), (0.0, math.nan, 0.0), (math.nan, math.nan, 1.0), yaw)
    (sp,) = _of(ap.receive(), "SET_POSITION_TARGET_LOCAL_NED")
    assert (sp.x, sp.y, sp.z) == (0.0, 2.0, -5.0)
    assert (sp.vx, sp.vy, sp.vz) == (0.0, 0.0, 0.0)
    assert (sp.afx, sp.afy, sp.afz) == (0.0, 0.0, 1.0)
    assert sp.yaw == 0.0 and sp.yaw_rate == 0.0


def test_setpoint_time_boot_ms_wraps_at_32_bits(pair: Pair) -> None:
    ap, link = pair
    link.state.t_s = 4_294_968.5  # 4_294_968_500 ms = 2**32 + 1204 ms
    link.send_setpoint(2552, (0, 0, 0), (0, 0, 0), (0, 0, 0), 0.0)
    (sp,) = _of(ap.receive(), "SET_POSITION_TARGET_LOCAL_NED")
    assert sp.time_boot_ms == 1204


# ---- the mission upload ------------------------------------------------------------------------

WPS = [(46.45289514, 11.49092026, 1455.5), (-33.8567844, 151.2152967, 12.25), (0.0, -0.0000001, -20.0)]
#: the same in degE7 (rounded by hand)
WPS_E7 = [(464_528_951, 114_909_203), (-338_567_844, 1_512_152_967), (0, -1)]


def test_upload_sends_the_count_then_each_requested_item_as_a_global_waypoint(pair: Pair) -> None:
    ap, link = pair
    link.upload_waypoints(WPS)
    assert link.upload_result is None
    (count,) = _of(ap.receive(), "MISSION_COUNT")
    assert (count.target_system, count.target_component, count.count, count.mission_type) == (1, 1, 3, 0)
    # the autopilot asks for the items in reverse order (and with MISSION_REQUEST for one)
    for seq in (2, 1, 0):
        req = M.MAVLink_mission_request_message(1, 240, seq, 0) if seq == 1 else \
            M.MAVLink_mission_request_int_message(1, 240, seq, 0)
        ap.send(req)
        deadline = time.monotonic() + 2.0
        items: list[Any] = []
        while not items and time.monotonic() < deadline:
            link.poll(0.02)
            items = _of(ap.receive(0.1), "MISSION_ITEM_INT")
        (it,) = items
        lat_e7, lon_e7 = WPS_E7[seq]
        assert (it.target_system, it.target_component, it.seq) == (1, 1, seq)
        assert it.frame == FRAME_GLOBAL and it.command == CMD_NAV_WAYPOINT
        assert it.current == (1 if seq == 0 else 0) and it.autocontinue == 1
        # hold 0 s, acceptance radius 1 m, pass-through 0, yaw NaN (= unchanged)
        assert (it.param1, it.param2, it.param3) == (0.0, 1.0, 0.0) and math.isnan(it.param4)
        assert (it.x, it.y) == (lat_e7, lon_e7)
        assert it.z == pytest.approx(WPS[seq][2])
        assert it.mission_type == 0
    ap.send(M.MAVLink_mission_ack_message(240, 240, 0, 0))  # MAV_MISSION_ACCEPTED
    end = time.monotonic() + 2.0
    while link.upload_result is None and time.monotonic() < end:
        link.poll(0.02)
    assert link.upload_result == 0


def test_a_request_for_an_item_that_does_not_exist_is_not_answered(pair: Pair) -> None:
    ap, link = pair
    link.upload_waypoints(WPS[:2])
    ap.receive()
    ap.send(M.MAVLink_mission_request_int_message(1, 240, 2, 0))
    ap.send(M.MAVLink_mission_request_int_message(1, 240, 7, 0))
    link.poll(0.2)
    link.poll(0.05)
    assert not _of(ap.receive(0.2), "MISSION_ITEM_INT")
    assert link.upload_result is None


def test_an_unanswered_upload_is_counted_five_times_then_cancelled(pair: Pair) -> None:
    ap, link = pair
    link.upload_waypoints(WPS[:1])
    counts = len(_of(ap.receive(), "MISSION_COUNT"))
    for _ in range(8):
        if link._upload is not None:
            link._upload["t"] -= 1.5  # its 1 s retry timeout has passed
        link.poll(0.0)
        counts += len(_of(ap.receive(0.1), "MISSION_COUNT"))
    assert counts == 5
    assert link.upload_result == 15  # MAV_MISSION_OPERATION_CANCELLED


def test_an_item_sent_restarts_the_retry_timer(pair: Pair) -> None:
    # GIVEN an upload whose retry timer has nearly run out
    ap, link = pair
    link.upload_waypoints(WPS[:2])
    ap.receive()
    link._upload["t"] -= 0.9  # type: ignore[index]
    # WHEN the autopilot asks for an item THEN it is sent and no MISSION_COUNT follows it at
    # once (the upload is progressing)
    ap.send(M.MAVLink_mission_request_int_message(1, 240, 0, 0))
    link.poll(0.2)
    time.sleep(0.15)
    link.poll(0.0)
    got = ap.receive(0.2)
    assert len(_of(got, "MISSION_ITEM_INT")) == 1 and not _of(got, "MISSION_COUNT")


@pytest.mark.parametrize("wp", [(90.0001, 0.0, 10.0), (-90.0001, 0.0, 10.0), (0.0, 180.0001, 10.0),
                                (0.0, -180.0001, 10.0), (0.0, 0.0, math.nan), (0.0, 0.0, math.inf),
                                (0.0, 0.0, 1e6), (0.0, 0.0, -1e6)])
def test_a_waypoint_outside_wgs84_is_refused_and_nothing_is_sent(pair: Pair, wp: tuple[float, float, float]) -> None:
    ap, link = pair
    with pytest.raises(ValueError) as err:
        link.upload_waypoints([(46.0, 11.0, 500.0), wp])
    assert repr(wp[0]) in str(err.value) and repr(wp[1]) in str(err.value)
    assert not _of(ap.receive(0.2), "MISSION_COUNT")


@pytest.mark.parametrize("wp", [(90.0, 180.0, 999_999.0), (-90.0, -180.0, -999_999.0), (0.0, 0.0, 0.0)])
def test_a_waypoint_on_the_wgs84_bounds_is_uploaded(pair: Pair, wp: tuple[float, float, float]) -> None:
    ap, link = pair
    link.upload_waypoints([wp])
    (count,) = _of(ap.receive(), "MISSION_COUNT")
    assert count.count == 1


# ---- commands ------------------------------------------------------------------------------------

def _commands(ap: Autopilot) -> list[Any]:
    return _of(ap.receive(), "COMMAND_LONG")


@pytest.mark.parametrize("alt", [1455.5, 12.0])
def test_takeoff_is_nav_takeoff_to_the_amsl_altitude_with_position_and_yaw_unchanged(pair: Pair,
                                                                                     alt: float) -> None:
    ap, link = pair
    cmd = link.takeoff(alt)
    (c,) = _commands(ap)
    assert (c.target_system, c.target_component, c.command, c.confirmation) == (1, 1, CMD_NAV_TAKEOFF, 0)
    assert (c.param1, c.param2, c.param3) == (0.0, 0.0, 0.0)
    assert math.isnan(c.param4) and math.isnan(c.param5) and math.isnan(c.param6)
    assert c.param7 == alt
    assert cmd.command == CMD_NAV_TAKEOFF and cmd.tries == 3
    # a retry after the 1 s timeout is the same command, confirmation 1
    cmd.t_sent -= 1.5
    link.poll(0.0)
    (r,) = _commands(ap)
    assert (r.command, r.confirmation, r.param7) == (CMD_NAV_TAKEOFF, 1, alt)


@pytest.mark.parametrize("mode, main, sub", [(pm.OFFBOARD, 6, 0), (pm.MISSION, 4, 4), (pm.LOITER, 4, 3),
                                             (pm.RTL, 4, 5), (pm.LAND, 4, 6), (pm.POSCTL, 3, 0)])
def test_set_mode_is_do_set_mode_with_px4_main_and_sub_mode(pair: Pair, mode: pm.Px4Mode, main: int,
                                                            sub: int) -> None:
    ap, link = pair
    cmd = link.set_mode(mode)
    (c,) = _commands(ap)
    assert (c.target_system, c.target_component, c.command) == (1, 1, CMD_DO_SET_MODE)
    assert (c.param1, c.param2, c.param3) == (MODE_FLAG_CUSTOM_MODE_ENABLED, main, sub)
    assert (c.param4, c.param5, c.param6, c.param7) == (0.0, 0.0, 0.0, 0.0)
    ap.send(M.MAVLink_command_ack_message(CMD_DO_SET_MODE, 0))
    end = time.monotonic() + 2.0
    while not cmd.done and time.monotonic() < end:
        link.poll(0.02)
    assert cmd.accepted


# ---- STATUSTEXT, COMMAND_ACK, HEARTBEAT -----------------------------------------------------------

@pytest.mark.parametrize("severity, text", [(6, "BB_READY-"), (2, "x" * 49), (4, "y" * 50 + "tail")])
def test_statustext_sends_severity_and_at_most_50_characters(pair: Pair, severity: int, text: str) -> None:
    ap, link = pair
    link.statustext(severity, text)
    (st,) = _of(ap.receive(), "STATUSTEXT")
    assert st.severity == severity
    assert st.text == text[:50]


class _Sender:
    command = 2720

    def get_srcSystem(self) -> int:
        return 255

    def get_srcComponent(self) -> int:
        return 190


def test_ack_goes_to_the_sender_with_the_result_and_counts(pair: Pair) -> None:
    ap, link = pair
    link.ack(_Sender(), 0)
    link.ack(_Sender(), 2, result_param2=5)
    acks = _of(ap.receive(), "COMMAND_ACK")
    assert [(a.command, a.result, a.progress, a.result_param2, a.target_system, a.target_component)
            for a in acks] == [(2720, 0, 0, 0, 255, 190), (2720, 2, 0, 5, 255, 190)]
    assert link.acks_sent == 2


def test_heartbeat_now_sends_one_at_the_next_service_with_the_custom_mode(pair: Pair) -> None:
    ap, link = pair
    link.poll(0.0)
    assert not _of(ap.receive(0.2), "HEARTBEAT")  # the fixture's one was < 1 s ago
    link.heartbeat_custom_mode = 0x0102_0305
    link.heartbeat_now()
    link.poll(0.0)
    (hb,) = _of(ap.receive(), "HEARTBEAT")
    assert (hb.type, hb.autopilot, hb.system_status) == (MAV_TYPE_ONBOARD_CONTROLLER, MAV_AUTOPILOT_INVALID,
                                                         MAV_STATE_ACTIVE)
    assert hb.base_mode == MODE_FLAG_CUSTOM_MODE_ENABLED and hb.custom_mode == 0x0102_0305


# ---- poll ------------------------------------------------------------------------------------------

def _guarded_poll(link: VehicleLink, *args: float) -> int:
    """link.poll(*args) that fails the test instead of hanging (a poll must return)."""
    out: list[int] = []
    th = threading.Thread(target=lambda: out.append(link.poll(*args)), daemon=True)
    th.start()
    th.join((args[0] if args else 0.005) + 3.0)
    assert out, "poll() did not return"
    return out[0]


def test_poll_returns_how_many_messages_it_read(pair: Pair) -> None:
    ap, link = pair
    for k in range(3):
        ap.send(M.MAVLink_mission_item_reached_message(k))
    time.sleep(0.1)
    assert _guarded_poll(link, 0.5) == 3
    assert link.state.mission_reached == 2
    assert _guarded_poll(link, 0.0) == 0


def test_poll_blocks_for_the_first_message_up_to_its_timeout(pair: Pair) -> None:
    ap, link = pair
    timer = threading.Timer(0.2, lambda: ap.send(M.MAVLink_mission_item_reached_message(9)))
    timer.start()
    try:
        assert _guarded_poll(link, 3.0) == 1
    finally:
        timer.join()
    assert link.state.mission_reached == 9


@pytest.mark.parametrize("timeout_s", [0.0, 0.1])
def test_poll_with_nothing_to_read_returns_after_its_timeout(pair: Pair, timeout_s: float) -> None:
    _ap, link = pair
    t0 = time.monotonic()
    assert _guarded_poll(link, timeout_s) == 0
    assert time.monotonic() - t0 < timeout_s + 0.6  # loose: not 1 s or more


def test_poll_default_timeout_is_short(pair: Pair) -> None:
    _ap, link = pair
    t0 = time.monotonic()
    assert _guarded_poll(link) == 0
    assert time.monotonic() - t0 < 0.5


def test_a_flood_of_telemetry_is_read_in_bounded_batches_and_still_serviced(pair: Pair) -> None:
    # GIVEN 2100 messages waiting (packed 100 to a datagram, so the socket buffer keeps them all)
    ap, link = pair
    buf = b""
    for k in range(2100):
        ap.mav.srcSystem, ap.mav.srcComponent = 1, 1
        buf += bytes(M.MAVLink_mission_item_reached_message(k).pack(ap.mav))
        if (k + 1) % 100 == 0:
            ap.sock.sendto(buf, ap.peer)
            buf = b""
    time.sleep(0.2)
    link.heartbeat_now()
    # WHEN polled THEN the first poll stops early but still services the link (its HEARTBEAT)
    first = _guarded_poll(link, 0.3)
    assert 0 < first < 2100
    assert _of(ap.receive(), "HEARTBEAT")
    # and the rest comes with the next polls, nothing lost
    total = first + sum(_guarded_poll(link, 0.3) for _ in range(3))
    assert total == 2100 and link.state.mission_reached == 2099
