"""VehicleLink against a scripted autopilot on a loopback UDP socket (pymavlink both ends).

What the autopilot sends is decoded into VehicleState field by field (NED, 1e-7 deg, mm), a
2720 trigger goes to the inbox, a COMMAND_ACK completes its command, and a lockstep step request
(TIMESYNC, tc1 = 0) is answered only by answer_step(), echoing ts1.
"""

from __future__ import annotations

import math
import os
import socket
import time
from typing import Any, Iterator

import numpy as np
import pytest

os.environ.setdefault("MAVLINK20", "1")

from bambi_fw.companion.vehicle import COMPANION_COMPONENT_ID, VehicleLink  # noqa: E402
from bambi_fw.mavlink import px4_modes as pm  # noqa: E402
from bambi_fw.mavlink.dialect import dialect  # noqa: E402

M = dialect()


class Autopilot:
    """System 1 component 1 on a bound socket; the link talks to it with udpout."""

    def __init__(self) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.05)
        self.mav = M.MAVLink(None, srcSystem=1, srcComponent=1)
        self.peer: Any = None

    @property
    def port(self) -> int:
        return int(self.sock.getsockname()[1])

    def send(self, msg: Any, src: tuple[int, int] = (1, 1)) -> None:
        self.mav.srcSystem, self.mav.srcComponent = src
        assert self.peer is not None
        self.sock.sendto(bytes(msg.pack(self.mav)), self.peer)

    def receive(self, timeout_s: float = 1.0) -> list[Any]:
        out, end = [], time.monotonic() + timeout_s
        parser = M.MAVLink(None)
        while time.monotonic() < end:
            try:
                data, self.peer = self.sock.recvfrom(65535)
            except socket.timeout:
                if out:
                    break
                continue
            out.extend(m for m in (parser.parse_buffer(data) or []))
        return out


@pytest.fixture
def pair() -> Iterator[tuple[Autopilot, VehicleLink]]:
    ap = Autopilot()
    link = VehicleLink(f"udpout:127.0.0.1:{ap.port}")
    link.poll(0.0)  # our first HEARTBEAT tells the autopilot where we are
    assert any(m.get_type() == "HEARTBEAT" for m in ap.receive())
    yield ap, link
    link.close()
    ap.sock.close()


def _poll_until(link: VehicleLink, pred: Any, timeout_s: float = 2.0) -> None:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end and not pred():
        link.poll(0.01)
    assert pred()


def test_telemetry_is_decoded_field_by_field(pair: tuple[Autopilot, VehicleLink]) -> None:
    ap, link = pair
    ap.send(M.MAVLink_heartbeat_message(M.MAV_TYPE_QUADROTOR, M.MAV_AUTOPILOT_PX4,
                                        pm.MAV_MODE_FLAG_SAFETY_ARMED | pm.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
                                        pm.OFFBOARD.custom_mode, M.MAV_STATE_ACTIVE, 3))
    ap.send(M.MAVLink_local_position_ned_message(12_340, 1.5, -2.5, -10.0, 0.5, -0.25, 0.125))
    ap.send(M.MAVLink_attitude_message(12_360, 0.0, 0.0, 0.75, 0.0, 0.0, 0.0))
    ap.send(M.MAVLink_global_position_int_message(12_380, 464_528_950, 114_909_200, 1_455_000, 10_000, 0, 0, 0, 0))
    ap.send(M.MAVLink_extended_sys_state_message(0, 2))
    ap.send(M.MAVLink_home_position_message(464_528_950, 114_909_200, 1_445_000, 0, 0, 0, [1, 0, 0, 0], 0, 0, 0))
    ap.send(M.MAVLink_gps_global_origin_message(464_528_000, 114_909_000, 1_444_000))
    ap.send(M.MAVLink_mission_item_reached_message(4))
    s = link.state
    _poll_until(link, lambda: s.mission_reached == 4)
    assert s.armed and s.mode == pm.OFFBOARD and s.landed_state == 2
    np.testing.assert_allclose(s.pos_ned, [1.5, -2.5, -10.0])
    np.testing.assert_allclose(s.vel_ned, [0.5, -0.25, 0.125])
    assert s.yaw_rad == pytest.approx(0.75)
    assert (s.lat_deg, s.lon_deg) == pytest.approx((46.452895, 11.49092))
    assert (s.alt_amsl_m, s.rel_alt_m) == pytest.approx((1455.0, 10.0))
    assert s.home == pytest.approx((46.452895, 11.49092, 1445.0))
    assert s.origin == pytest.approx((46.4528, 11.4909, 1444.0))
    assert s.t_s == pytest.approx(12.38)  # the latest time_boot_ms
    assert link.link_alive


def test_messages_of_another_component_are_not_the_autopilot(pair: tuple[Autopilot, VehicleLink]) -> None:
    ap, link = pair
    ap.send(M.MAVLink_local_position_ned_message(5_000, 9.0, 9.0, 9.0, 0, 0, 0), src=(1, 191))
    ap.send(M.MAVLink_local_position_ned_message(1_000, 1.0, 2.0, 3.0, 0, 0, 0))
    _poll_until(link, lambda: not math.isnan(link.state.pos_ned[0]))
    np.testing.assert_allclose(link.state.pos_ned, [1.0, 2.0, 3.0])
    assert link.state.t_s == pytest.approx(1.0)


def test_a_trigger_goes_to_the_inbox_and_an_ack_completes_its_command(pair: tuple[Autopilot, VehicleLink]) -> None:
    ap, link = pair
    ap.send(M.MAVLink_command_long_message(1, COMPANION_COMPONENT_ID, M.MAV_CMD_BAMBI_START_STOP_MISSION, 0,
                                           1, 10, 46.4, 11.4, 1455, 10, 0), src=(255, 190))
    ap.send(M.MAVLink_command_long_message(1, 99, M.MAV_CMD_BAMBI_START_STOP_MISSION, 0, 1, 0, 0, 0, 0, 0, 0),
            src=(255, 190))  # for another component
    _poll_until(link, lambda: len(link.inbox) >= 1)
    link.poll(0.05)
    assert len(link.inbox) == 1 and link.inbox[0].param1 == 1
    cmd = link.arm()
    sent = [m for m in ap.receive() if m.get_type() == "COMMAND_LONG"]
    assert [(m.command, m.param1, m.target_system, m.target_component) for m in sent] == \
        [(M.MAV_CMD_COMPONENT_ARM_DISARM, 1.0, 1, 1)]
    assert not cmd.done
    ap.send(M.MAVLink_command_ack_message(M.MAV_CMD_COMPONENT_ARM_DISARM, M.MAV_RESULT_ACCEPTED))
    _poll_until(link, lambda: cmd.done)
    assert cmd.accepted and cmd.result == M.MAV_RESULT_ACCEPTED


def test_a_retry_after_a_lost_ack_is_completed_by_its_own_ack(pair: tuple[Autopilot, VehicleLink]) -> None:
    # GIVEN an ARM whose single try went unanswered (its ACK was lost on the link)
    ap, link = pair
    first = link.arm()
    first.t_sent -= 2.0  # its 1 s timeout has passed (and it is kept 5 s for a late ACK)
    assert first.done and not first.accepted
    ap.receive()
    # WHEN the companion arms again and the autopilot ACKs that request
    second = link.arm()
    assert [m.command for m in ap.receive() if m.get_type() == "COMMAND_LONG"] == [M.MAV_CMD_COMPONENT_ARM_DISARM]
    ap.send(M.MAVLink_command_ack_message(M.MAV_CMD_COMPONENT_ARM_DISARM, M.MAV_RESULT_ACCEPTED))
    # THEN the ACK completes the new request (the one the caller waits on), not the stale one
    _poll_until(link, lambda: second.done)
    assert second.accepted and first.result is None


def test_a_step_request_is_answered_by_answer_step_only(pair: tuple[Autopilot, VehicleLink]) -> None:
    ap, link = pair
    ap.send(M.MAVLink_timesync_message(0, 1_234_000_000))
    _poll_until(link, lambda: link.step_request == 1_234_000_000)
    # polling alone does not answer (the controller step comes first)
    link.poll(0.05)
    assert not [m for m in ap.receive(0.2) if m.get_type() == "TIMESYNC"]
    link.answer_step()
    answers = [m for m in ap.receive() if m.get_type() == "TIMESYNC"]
    assert len(answers) == 1 and answers[0].ts1 == 1_234_000_000 and answers[0].tc1 > 0
    assert link.step_request is None
    link.answer_step()  # nothing pending: nothing sent
    assert not [m for m in ap.receive(0.2) if m.get_type() == "TIMESYNC"]
    # an answer of another client (tc1 != 0, forwarded by the autopilot) is not a request
    ap.send(M.MAVLink_timesync_message(5, 99))
    link.poll(0.1)
    assert link.step_request is None


def test_a_new_request_replaces_only_an_unanswered_one_of_the_same_command(pair: tuple[Autopilot, VehicleLink]) -> None:
    ap, link = pair
    mode = link.set_mode(pm.LOITER)
    arm = link.arm()
    assert link.commands == [mode, arm]  # another command: both pending
    again = link.set_mode(pm.RTL)
    assert link.commands == [arm, again]  # the unanswered DO_SET_MODE replaced
    arm.result = M.MAV_RESULT_ACCEPTED  # answered: kept beside a new ARM
    arm2 = link.arm()
    assert link.commands == [arm, again, arm2]
