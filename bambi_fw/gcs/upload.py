"""Mission upload with the MAVLink mission protocol (pymavlink), and flying it in mission mode.

Upload (mavlink.io "Mission protocol"): MISSION_COUNT -> the vehicle requests each item with
MISSION_REQUEST_INT (or the older MISSION_REQUEST) -> MISSION_ITEM_INT -> MISSION_ACK. The
ground station re-sends MISSION_COUNT when no request arrives in time and answers repeated
requests, so a lost frame costs a retry, not the upload. A MISSION_ACK other than ACCEPTED
ends the upload with an error that names the MAV_MISSION_RESULT.

Flight: ARM, then MAV_CMD_MISSION_START (PX4 takes off with the mission's NAV_TAKEOFF). A
vehicle that refuses mission mode on the ground gets NAV_TAKEOFF first and MISSION_START once
airborne. The flight is watched until the vehicle has landed and disarmed after the last item.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass, field
from typing import Any, Sequence

from bambi_fw.coverage.mission import MAV_CMD_NAV_TAKEOFF, MissionItem
from bambi_fw.errors import BambiError


class MissionUploadError(BambiError):
    """The vehicle refused the mission or did not answer; the message says which item and why."""


def connect(url: str, system_id: int = 255, component_id: int = 190) -> Any:
    """A pymavlink connection (MAVLink 2, the project's dialect)."""
    os.environ.setdefault("MAVLINK20", "1")
    from pymavlink import mavutil

    from bambi_fw.mavlink.dialect import dialect

    M = dialect()
    c = mavutil.mavlink_connection(url, source_system=system_id, source_component=component_id)
    c.mav = M.MAVLink(c, srcSystem=system_id, srcComponent=component_id)
    c.mav.robust_parsing = True
    return c


class _Heartbeat:
    """A ground station announces itself at 1 Hz, or an autopilot may drop it as an idle client."""

    def __init__(self, conn: Any) -> None:
        self.conn = conn
        self.t_next = 0.0

    def __call__(self) -> None:
        now = time.monotonic()
        if now >= self.t_next:
            self.conn.mav.heartbeat_send(6, 8, 0, 0, 0)  # MAV_TYPE_GCS, MAV_AUTOPILOT_INVALID
            self.t_next = now + 1.0


def _result_name(code: int) -> str:
    from bambi_fw.mavlink.dialect import dialect

    e = dialect().enums["MAV_MISSION_RESULT"]
    return e[code].name if code in e else str(code)


def upload_mission(conn: Any, items: Sequence[MissionItem], target_system: int, target_component: int = 1,
                   timeout_s: float = 30.0, retry_s: float = 1.5) -> int:
    """Send ``items`` with the mission protocol; returns how many item frames were sent."""
    n = len(items)
    if n == 0:
        raise MissionUploadError("the mission has no items")
    mav = conn.mav
    deadline = time.monotonic() + timeout_s
    mav.mission_count_send(target_system, target_component, n, 0)
    last_rx = time.monotonic()
    requested: set[int] = set()
    sent = 0
    beat = _Heartbeat(conn)
    while time.monotonic() < deadline:
        beat()
        msg = conn.recv_match(type=["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"], blocking=True, timeout=0.2)
        if msg is None:
            if time.monotonic() - last_rx > retry_s and not requested:
                mav.mission_count_send(target_system, target_component, n, 0)
                last_rx = time.monotonic()
            continue
        if msg.get_srcSystem() != target_system:
            continue
        last_rx = time.monotonic()
        if msg.get_type() == "MISSION_ACK":
            if getattr(msg, "mission_type", 0) != 0:
                continue
            if msg.type == 0 and len(requested) == n:
                return sent
            if msg.type == 0:
                continue  # an ACK of an earlier transaction
            where = f" after item {max(requested)}" if requested else ""
            bad = items[max(requested)] if requested else None
            what = f" (command {bad.command})" if bad is not None else ""
            raise MissionUploadError(f"vehicle rejected the mission{where}{what}: {_result_name(int(msg.type))}")
        seq = int(msg.seq)
        if not 0 <= seq < n:
            raise MissionUploadError(f"vehicle requested item {seq} of a {n}-item mission")
        it = items[seq]
        mav.mission_item_int_send(target_system, target_component, it.seq, it.frame, it.command,
                                  it.current, it.autocontinue, it.param1, it.param2, it.param3, it.param4,
                                  it.x, it.y, it.z, 0)
        requested.add(seq)
        sent += 1
    raise MissionUploadError(f"no MISSION_ACK within {timeout_s:g} s ({len(requested)}/{n} items requested)")


@dataclass
class FlightResult:
    """What the ground station saw while the mission was flown (autopilot time, s)."""

    uploaded_items: int = 0
    reached: list[tuple[float, int]] = field(default_factory=list)
    modes: list[tuple[float, str]] = field(default_factory=list)
    statustexts: list[str] = field(default_factory=list)
    start_path: str = ""
    completed: bool = False
    landed_disarmed: bool = False
    wall_s: float = 0.0

    def as_dict(self) -> dict[str, Any]:
        return {"uploaded_items": self.uploaded_items, "reached": len(self.reached),
                "last_reached": self.reached[-1][1] if self.reached else None, "start_path": self.start_path,
                "completed": self.completed, "landed_disarmed": self.landed_disarmed,
                "wall_s": self.wall_s, "modes": self.modes[-8:]}


def _command(conn: Any, ts: int, tc: int, cmd: int, params: Sequence[float], timeout_s: float = 5.0) -> int:
    p = list(params) + [0.0] * (7 - len(params))
    for _ in range(3):
        conn.mav.command_long_send(ts, tc, cmd, 0, *p)
        t_end = time.monotonic() + timeout_s / 3.0
        while time.monotonic() < t_end:
            msg = conn.recv_match(type="COMMAND_ACK", blocking=True, timeout=0.2)
            if msg is not None and int(msg.command) == cmd and msg.get_srcSystem() == ts:
                return int(msg.result)
    return -1


def fly_mission(conn: Any, items: Sequence[MissionItem], target_system: int, target_component: int = 1,
                timeout_s: float = 900.0, progress: bool = False) -> FlightResult:
    """Upload, arm, start and watch the mission until landed and disarmed after its last item."""
    from bambi_fw.mavlink import px4_modes as pm
    from bambi_fw.mavlink.dialect import dialect

    M = dialect()
    res = FlightResult()
    t0 = time.monotonic()
    res.uploaded_items = upload_mission(conn, items, target_system, target_component)
    ts, tc = target_system, target_component
    if _command(conn, ts, tc, M.MAV_CMD_COMPONENT_ARM_DISARM, [1.0]) != M.MAV_RESULT_ACCEPTED:
        raise MissionUploadError("vehicle refused to arm")
    r = _command(conn, ts, tc, M.MAV_CMD_MISSION_START, [0.0, float(len(items) - 1)])
    res.start_path = "arm + MISSION_START"
    if r != M.MAV_RESULT_ACCEPTED:
        takeoff = next((it for it in items if it.command == MAV_CMD_NAV_TAKEOFF), None)
        alt = takeoff.z if takeoff is not None else 5.0
        res.start_path = "arm + NAV_TAKEOFF + MISSION_START"
        home_amsl = math.nan
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline and not math.isfinite(home_amsl):
            m = conn.recv_match(type="HOME_POSITION", blocking=True, timeout=0.5)
            if m is not None:
                home_amsl = m.altitude / 1000.0
            else:
                conn.mav.command_long_send(ts, tc, M.MAV_CMD_REQUEST_MESSAGE, 0, M.MAVLINK_MSG_ID_HOME_POSITION, 0, 0, 0, 0, 0, 0)
        if _command(conn, ts, tc, M.MAV_CMD_NAV_TAKEOFF, [0, 0, 0, math.nan, math.nan, math.nan, home_amsl + alt]) != M.MAV_RESULT_ACCEPTED:
            raise MissionUploadError("vehicle refused both MISSION_START on the ground and NAV_TAKEOFF")
        deadline = time.monotonic() + 60.0
        beat = _Heartbeat(conn)
        while time.monotonic() < deadline:
            beat()
            m = conn.recv_match(type="GLOBAL_POSITION_INT", blocking=True, timeout=0.5)
            if m is not None and m.relative_alt / 1000.0 > 0.8 * alt:
                break
        if _command(conn, ts, tc, M.MAV_CMD_MISSION_START, [0.0, float(len(items) - 1)]) != M.MAV_RESULT_ACCEPTED:
            raise MissionUploadError("vehicle refused MISSION_START in the air")
    last = len(items) - 1
    armed = True
    reached_last = False
    deadline = t0 + timeout_s
    beat = _Heartbeat(conn)
    while time.monotonic() < deadline:
        beat()
        msg = conn.recv_match(type=["MISSION_ITEM_REACHED", "HEARTBEAT", "STATUSTEXT", "MISSION_CURRENT"],
                              blocking=True, timeout=0.5)
        if msg is None or msg.get_srcSystem() != ts:
            continue
        t = msg.get_type()
        if t == "MISSION_ITEM_REACHED":
            if not res.reached or res.reached[-1][1] != msg.seq:
                res.reached.append((time.monotonic() - t0, int(msg.seq)))
                if progress:
                    print(f"item {msg.seq}/{last} reached", flush=True)
            if int(msg.seq) >= last - 1:
                reached_last = True
        elif t == "MISSION_CURRENT" and int(msg.seq) == last:
            reached_last = True  # RTL is the last item: it is current until landing
        elif t == "STATUSTEXT":
            res.statustexts.append(str(msg.text))
        elif t == "HEARTBEAT" and msg.get_srcComponent() == tc:
            armed = bool(msg.base_mode & pm.MAV_MODE_FLAG_SAFETY_ARMED)
            try:
                name = pm.Px4Mode.from_custom_mode(msg.custom_mode).name
            except ValueError:
                name = f"custom {msg.custom_mode}"
            if not res.modes or res.modes[-1][1] != name:
                res.modes.append((time.monotonic() - t0, name))
            if reached_last and not armed:
                res.completed = True
                res.landed_disarmed = True
                break
    res.wall_s = time.monotonic() - t0
    return res


def wait_vehicle(conn: Any, timeout_s: float = 20.0) -> tuple[int, int]:
    """(system id, component id) of the first autopilot heartbeat."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        m = conn.recv_match(type="HEARTBEAT", blocking=True, timeout=0.5)
        if m is not None and m.autopilot != 8:  # MAV_AUTOPILOT_INVALID: a GCS or companion
            return m.get_srcSystem(), m.get_srcComponent()
        conn.mav.heartbeat_send(6, 8, 0, 0, 0)  # MAV_TYPE_GCS, MAV_AUTOPILOT_INVALID
    raise MissionUploadError(f"no autopilot heartbeat within {timeout_s:g} s")
