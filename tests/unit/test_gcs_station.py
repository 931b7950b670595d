"""The ground station (run_ground_station) against a scripted companion and autopilot on a
loopback UDP socket: what it concludes from what reaches it when part of the story is lost.
"""

from __future__ import annotations

import os
import socket
import threading
import time
from typing import Any

os.environ.setdefault("MAVLINK20", "1")

from bambi_fw.companion.mission_controller import McState, encode_companion_mode  # noqa: E402
from bambi_fw.companion.vehicle import COMPANION_COMPONENT_ID  # noqa: E402
from bambi_fw.gcs import TriggerParams  # noqa: E402
from bambi_fw.gcs.station import run_ground_station  # noqa: E402
from bambi_fw.mavlink import px4_modes as pm  # noqa: E402
from bambi_fw.mavlink.dialect import dialect  # noqa: E402

M = dialect()


class ScriptedVehicle(threading.Thread):
    """Companion (1, 240) and autopilot (1, 1) on one socket. Until the start trigger comes the
    companion heartbeats READY (no start yet); then it ACKs the trigger and sends ``texts``:
    a string is a BB_ progress STATUSTEXT, a (state, completed missions, starts) tuple a
    companion HEARTBEAT (nothing else arrives: the other busy heartbeats are lost), and the
    autopilot says landed and disarmed."""

    def __init__(self, texts: list[str | tuple[McState, int, int]]) -> None:
        super().__init__(daemon=True)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.05)
        self.mav = M.MAVLink(None)
        self.texts = texts
        self.peer: Any = None
        self.triggers = 0
        self.done = threading.Event()

    @property
    def port(self) -> int:
        return int(self.sock.getsockname()[1])

    def _send(self, msg: Any, comp: int) -> None:
        if self.peer is not None:
            self.mav.srcSystem, self.mav.srcComponent = 1, comp
            self.sock.sendto(bytes(msg.pack(self.mav)), self.peer)

    def _read(self) -> None:
        try:
            data, self.peer = self.sock.recvfrom(65535)
        except socket.timeout:
            return
        for m in self.mav.parse_buffer(data) or []:
            if m.get_type() == "COMMAND_LONG" and m.command == M.MAV_CMD_BAMBI_START_STOP_MISSION:
                self.triggers += 1

    def run(self) -> None:
        end = time.monotonic() + 10.0
        while time.monotonic() < end and self.triggers == 0:
            self._read()
            self._send(M.MAVLink_heartbeat_message(M.MAV_TYPE_ONBOARD_CONTROLLER, M.MAV_AUTOPILOT_INVALID,
                                                   pm.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
                                                   encode_companion_mode(McState.READY, 0), M.MAV_STATE_ACTIVE, 3),
                       COMPANION_COMPONENT_ID)
        self._send(M.MAVLink_command_ack_message(M.MAV_CMD_BAMBI_START_STOP_MISSION, M.MAV_RESULT_ACCEPTED),
                   COMPANION_COMPONENT_ID)
        for item in self.texts:
            if isinstance(item, str):
                msg = M.MAVLink_statustext_message(M.MAV_SEVERITY_INFO, item.encode())
            else:
                msg = M.MAVLink_heartbeat_message(M.MAV_TYPE_ONBOARD_CONTROLLER, M.MAV_AUTOPILOT_INVALID,
                                                  pm.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
                                                  encode_companion_mode(*item), M.MAV_STATE_ACTIVE, 3)
            self._send(msg, COMPANION_COMPONENT_ID)
            time.sleep(0.01)  # in this order at the station
        while time.monotonic() < end and not self.done.is_set():
            self._read()
            self._send(M.MAVLink_heartbeat_message(M.MAV_TYPE_QUADROTOR, M.MAV_AUTOPILOT_PX4,
                                                   pm.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, pm.LOITER.custom_mode,
                                                   M.MAV_STATE_STANDBY, 3), 1)
            self._send(M.MAVLink_extended_sys_state_message(0, 1), 1)  # MAV_LANDED_STATE_ON_GROUND
            time.sleep(0.05)
        self.sock.close()


def _fly(texts: list[str | tuple[McState, int, int]]) -> Any:
    v = ScriptedVehicle(texts)
    v.start()
    try:
        return run_ground_station(f"udpout:127.0.0.1:{v.port}", TriggerParams(), timeout_s=8.0)
    finally:
        v.done.set()
        v.join(timeout=5)


def test_the_end_of_a_mission_is_read_even_when_its_arming_text_was_lost() -> None:
    # GIVEN a mission whose BB_ARMING STATUSTEXT and busy HEARTBEATs were all lost
    res = _fly(["BB_TAKING_OFF-", "BB_COVERAGE_FLIGHT-94 s", "BB_LANDING-", "BB_READY-mission complete"])
    # THEN the READY after the other states ends it: completed, landed and disarmed, well
    # before the station's timeout
    assert res.ack_result == M.MAV_RESULT_ACCEPTED
    assert res.completed and res.landed_disarmed and res.wall_s < 6.0
    assert [st for _, st in res.states] == ["TAKING_OFF", "COVERAGE_FLIGHT", "LANDING", "READY"]


def test_a_ready_without_any_state_since_the_start_ends_nothing() -> None:
    # GIVEN a companion that only ever says READY (it never left it)
    res = _fly(["BB_READY-"])
    # THEN the station waits (to its timeout), nothing is completed
    assert res.ack_result == M.MAV_RESULT_ACCEPTED
    assert not res.completed and not res.landed_disarmed and res.wall_s >= 7.5


def test_a_late_ready_heartbeat_from_before_the_start_ends_nothing() -> None:
    # GIVEN a link that reorders: the READY heartbeat sent just before the start (start count
    # 0) arrives after the mission's ARMING heartbeat (start count 1), and nothing follows
    res = _fly([(McState.ARMING, 0, 1), (McState.READY, 0, 0)])
    # THEN it is not the end of the mission: the station waits (to its timeout)
    assert res.ack_result == M.MAV_RESULT_ACCEPTED
    assert not res.completed and not res.landed_disarmed and res.wall_s >= 7.5
    assert [st for _, st, _ in res.companion_heartbeats] == ["READY", "ARMING", "READY"]


def test_the_ready_heartbeat_of_this_start_ends_the_mission() -> None:
    # GIVEN the same late READY, then the mission's own heartbeats to its READY (one mission
    # completed, start count 1), and every STATUSTEXT lost
    res = _fly([(McState.ARMING, 0, 1), (McState.READY, 0, 0), (McState.TAKING_OFF, 0, 1),
                (McState.LANDING, 0, 1), (McState.READY, 1, 1)])
    # THEN that READY ends it, completed, well before the timeout
    assert res.ack_result == M.MAV_RESULT_ACCEPTED
    assert res.completed and res.landed_disarmed and res.wall_s < 6.0
