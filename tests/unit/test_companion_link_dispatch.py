"""VehicleLink._on, message by message: each message is packed by a pymavlink MAVLink of the
sender it claims (system, component) and parsed back, then handed to the link, so each field
it keeps is checked by hand without a socket in between. The first HEARTBEAT the link sends
(system 1, component 240, MAVLink 2, signed when given a key) is read on a loopback socket.
"""

from __future__ import annotations

import math
import os
import socket
from typing import Any, Iterator

import pytest

os.environ.setdefault("MAVLINK20", "1")

from bambi_fw.companion.vehicle import VehicleLink  # noqa: E402
from bambi_fw.mavlink import px4_modes as pm  # noqa: E402
from bambi_fw.mavlink.dialect import dialect  # noqa: E402

M = dialect()
UNKNOWN_CM = 65535  #: OBSTACLE_DISTANCE's "no reading" value


def _as_from(msg: Any, src: tuple[int, int] = (1, 1)) -> Any:
    mav = M.MAVLink(None, srcSystem=src[0], srcComponent=src[1])
    out = M.MAVLink(None).parse_buffer(bytes(msg.pack(mav)))
    assert out is not None and len(out) == 1
    return out[0]


@pytest.fixture
def link() -> Iterator[VehicleLink]:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    lk = VehicleLink(f"udpout:127.0.0.1:{s.getsockname()[1]}")
    yield lk
    lk.close()
    s.close()


def _obstacle(distances: list[int], lo: int = 20, hi: int = 1000) -> Any:
    d = (distances + [UNKNOWN_CM] * 72)[:72]
    return M.MAVLink_obstacle_distance_message(0, 0, d, 5, lo, hi, 5.0, 0.0, 12)


@pytest.mark.parametrize("distances, nearest_m", [
    ([19, 500, 1001], 5.0),            # below min and above max are not readings
    ([20, 500], 0.2),                  # min_distance itself is one
    ([1000, 1001], 10.0),              # and so is max_distance
    ([1001, 19, 0], math.inf),         # nothing in range
    ([], math.inf),                    # all unknown
    ([750, 333, 900], 3.33),
])
def test_obstacle_distance_keeps_the_nearest_reading_in_range_and_its_time(link: VehicleLink, distances: list[int],
                                                                           nearest_m: float) -> None:
    link.state.t_s = 12.5
    link._on(_as_from(_obstacle(distances)))
    assert link.state.obstacle_min_m == pytest.approx(nearest_m)
    assert link.state.obstacle_t_s == 12.5


@pytest.mark.parametrize("target, inboxed", [
    ((0, 0), True), ((1, 0), True), ((0, 240), True), ((1, 240), True),
    ((2, 240), False), ((1, 1), False), ((1, 239), False), ((2, 0), False),
])
def test_a_trigger_is_taken_when_addressed_to_us_or_broadcast(link: VehicleLink, target: tuple[int, int],
                                                             inboxed: bool) -> None:
    msg = M.MAVLink_command_long_message(*target, M.MAV_CMD_BAMBI_START_STOP_MISSION, 0, 1, 10, 46.4, 11.4, 510, 10, 0)
    link._on(_as_from(msg, (255, 190)))
    assert (len(link.inbox) == 1) is inboxed


def test_another_command_long_is_not_a_trigger(link: VehicleLink) -> None:
    link._on(_as_from(M.MAVLink_command_long_message(1, 240, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0)))
    assert link.inbox == []


def test_an_ack_completes_the_first_sent_unanswered_command_of_its_id(link: VehicleLink) -> None:
    arm = link.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1.0)
    mode = link.set_mode(pm.LOITER)
    ack = lambda cmd, res: link._on(_as_from(M.MAVLink_command_ack_message(cmd, res)))  # noqa: E731
    assert arm.sent == mode.sent == 1, "sent at once"
    # WHEN an ACK arrives for a command not sent (yet) THEN it completes nothing
    arm.sent = mode.sent = 0
    ack(M.MAV_CMD_DO_SET_MODE, M.MAV_RESULT_ACCEPTED)
    assert arm.result is None and mode.result is None
    # WHEN both were sent THEN the ACK completes only the command of its id
    arm.sent = mode.sent = 1
    ack(M.MAV_CMD_DO_SET_MODE, M.MAV_RESULT_DENIED)
    assert (arm.result, mode.result) == (None, M.MAV_RESULT_DENIED)
    ack(M.MAV_CMD_COMPONENT_ARM_DISARM, M.MAV_RESULT_ACCEPTED)
    assert arm.result == M.MAV_RESULT_ACCEPTED and mode.result == M.MAV_RESULT_DENIED
    # WHEN a second ACK of an answered command arrives THEN the first answer stands
    ack(M.MAV_CMD_COMPONENT_ARM_DISARM, M.MAV_RESULT_FAILED)
    assert arm.result == M.MAV_RESULT_ACCEPTED


def test_a_heartbeat_with_a_custom_mode_of_no_px4_mode_leaves_the_mode_unknown(link: VehicleLink) -> None:
    link._on(_as_from(M.MAVLink_heartbeat_message(M.MAV_TYPE_QUADROTOR, M.MAV_AUTOPILOT_PX4,
                                                  pm.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, pm.LOITER.custom_mode, 3, 3)))
    assert link.state.mode == pm.LOITER
    link._on(_as_from(M.MAVLink_heartbeat_message(M.MAV_TYPE_QUADROTOR, M.MAV_AUTOPILOT_PX4,
                                                  pm.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 99 << 16, 3, 3)))
    assert link.state.mode is None


def test_a_mission_ack_without_an_upload_is_ignored(link: VehicleLink) -> None:
    assert link.upload_result is None
    link._on(_as_from(M.MAVLink_mission_ack_message(1, 240, M.MAV_MISSION_ACCEPTED)))
    assert link.upload_result is None


def test_statustexts_are_kept_with_the_autopilot_time(link: VehicleLink) -> None:
    link.state.t_s = 3.25
    link._on(_as_from(M.MAVLink_statustext_message(M.MAV_SEVERITY_INFO, b"Takeoff detected")))
    assert link.statustexts == [(3.25, "Takeoff detected")]


def _first_heartbeat(key: bytes | None) -> tuple[Any, bytes]:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    s.settimeout(2.0)
    lk = VehicleLink(f"udpout:127.0.0.1:{s.getsockname()[1]}", signing_key=key)
    try:
        assert lk.heartbeat_custom_mode == 0 and lk.mav.robust_parsing is True
        lk.poll(0.0)
        data, _ = s.recvfrom(65535)
    finally:
        lk.close()
        s.close()
    parser = M.MAVLink(None)
    if key is not None:
        parser.signing.secret_key = key
        parser.signing.sign_outgoing = False
    msgs = parser.parse_buffer(data)
    assert msgs is not None and len(msgs) == 1
    return msgs[0], data


def test_the_first_heartbeat_is_ours_and_carries_no_custom_mode() -> None:
    hb, data = _first_heartbeat(None)
    assert hb.get_type() == "HEARTBEAT" and (hb.get_srcSystem(), hb.get_srcComponent()) == (1, 240)
    assert data[0] == 0xFD, "MAVLink 2"
    assert hb.custom_mode == 0 and hb.base_mode == 0
    assert not hb.get_signed()


def test_a_signing_key_signs_what_the_link_sends_with_a_current_timestamp() -> None:
    from bambi_fw.mavlink.signing import signing_timestamp_now

    key = bytes(range(32))
    before = signing_timestamp_now()
    hb, data = _first_heartbeat(key)
    assert hb.get_signed() and data[2] & 0x01, "the incompat flag says signed"
    ts = int.from_bytes(data[-12:-6], "little")  # link id, 6-byte timestamp, 6-byte signature
    assert before <= ts <= signing_timestamp_now() + 100
