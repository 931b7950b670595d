"""The companion's view of the autopilot over MAVLink (pymavlink), for PX4 or our SITL alike.

It keeps the latest telemetry, the autopilot clock, and runs commands and the mission upload
as non-blocking exchanges with bounded retries. Frames: LOCAL_POSITION_NED is NED about
GPS_GLOBAL_ORIGIN; yaw NED; the clock is the autopilot's ``time_boot_ms`` (simulated time
in SITL), so every timer of the state machines runs on vehicle time.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bambi_fw.mavlink import px4_modes as pm
from bambi_fw.mavlink.dialect import dialect

M = dialect()

#: the component id the original's mavros bridge used, and so the 2720 target
COMPANION_COMPONENT_ID = 240
#: messages one VehicleLink.poll reads at most (a 50 Hz loop's worth of a flooding link)
MAX_POLL_BATCH = 2000


@dataclass
class Command:
    """One COMMAND_LONG exchange: sent up to ``tries`` times, ``timeout_s`` (wall) apart."""

    command: int
    params: tuple[float, ...]
    tries: int = 3
    timeout_s: float = 1.0
    sent: int = 0
    t_sent: float = -math.inf
    result: int | None = None

    @property
    def done(self) -> bool:
        return self.result is not None or (self.sent >= self.tries and time.monotonic() - self.t_sent > self.timeout_s)

    @property
    def accepted(self) -> bool:
        return self.result == M.MAV_RESULT_ACCEPTED


@dataclass
class VehicleState:
    """Latest telemetry. Positions NED m about GPS_GLOBAL_ORIGIN, yaw NED rad."""

    t_s: float = 0.0
    heartbeat_wall: float = -math.inf
    armed: bool = False
    mode: pm.Px4Mode | None = None
    landed_state: int = 0
    pos_ned: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    vel_ned: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    yaw_rad: float = math.nan
    lat_deg: float = math.nan
    lon_deg: float = math.nan
    alt_amsl_m: float = math.nan
    rel_alt_m: float = math.nan
    home: tuple[float, float, float] | None = None
    origin: tuple[float, float, float] | None = None
    obstacle_t_s: float = -math.inf
    obstacle_min_m: float = math.inf
    mission_reached: int = -1


class VehicleLink:
    """pymavlink connection to the autopilot (system 1, component 1).

    Args:
        url: pymavlink connection string, e.g. "udpout:127.0.0.1:14540".
        system_id / component_id: our identity (the vehicle's system id, component 240).
        signing_key: 32-byte MAVLink 2 key, or None.
    """

    def __init__(self, url: str, system_id: int = 1, component_id: int = COMPANION_COMPONENT_ID,
                 signing_key: bytes | None = None) -> None:
        os.environ.setdefault("MAVLINK20", "1")
        from pymavlink import mavutil

        self.conn = mavutil.mavlink_connection(url, source_system=system_id, source_component=component_id,
                                               autoreconnect=True)
        self.conn.mav = M.MAVLink(self.conn, srcSystem=system_id, srcComponent=component_id)
        self.conn.mav.robust_parsing = True
        from bambi_fw.mavlink.link import enlarge_rcvbuf

        if hasattr(self.conn, "port"):
            enlarge_rcvbuf(self.conn.port)
        if signing_key is not None:
            from bambi_fw.mavlink.signing import signing_timestamp_now

            self.conn.setup_signing(signing_key, sign_outgoing=True, initial_timestamp=signing_timestamp_now())
        self.mav = self.conn.mav
        self.target = (1, 1)
        self.state = VehicleState()
        self.commands: list[Command] = []
        self.inbox: list[Any] = []  # messages for the mission controller (2720 commands)
        self._hb_wall = -math.inf
        self._upload: dict[str, Any] | None = None
        self.upload_result: int | None = None
        self.statustexts: list[tuple[float, str]] = []
        #: custom_mode of our HEARTBEAT (the mission controller puts its state there, see
        #: mission_controller.encode_companion_mode); 0 = none
        self.heartbeat_custom_mode = 0
        self.acks_sent = 0
        #: ts1 (ns) of the autopilot's latest unanswered step request (TIMESYNC, tc1 = 0)
        self.step_request: int | None = None

    def close(self) -> None:
        self.conn.close()

    # -- I/O ---------------------------------------------------------------------------------------
    def poll(self, timeout_s: float = 0.005) -> int:
        """Read waiting messages (blocking up to timeout_s for the first); returns how many.

        At most :data:`MAX_POLL_BATCH` a call, so a flood of messages cannot hold the 50 Hz loop
        (the rest is read on the next call)."""
        n = 0
        deadline = time.monotonic() + timeout_s
        while True:
            msg = self.conn.recv_match(blocking=n == 0, timeout=max(0.0, deadline - time.monotonic()))
            if msg is None:
                break
            n += 1
            self._on(msg)
            if n >= MAX_POLL_BATCH:
                break
        self._service()
        return n

    def _on(self, msg: Any) -> None:
        t = msg.get_type()
        s = self.state
        src = (msg.get_srcSystem(), msg.get_srcComponent())
        if t == "COMMAND_LONG" and msg.command == M.MAV_CMD_BAMBI_START_STOP_MISSION:
            if msg.target_system in (0, self.mav.srcSystem) and msg.target_component in (0, self.mav.srcComponent):
                self.inbox.append(msg)
            return
        if src != self.target:
            return
        if t == "TIMESYNC":
            if msg.tc1 == 0:
                self.step_request = int(msg.ts1)
            return
        tb = getattr(msg, "time_boot_ms", None)
        if tb is not None:
            s.t_s = max(s.t_s, tb / 1000.0)
        if t == "HEARTBEAT":
            s.heartbeat_wall = time.monotonic()
            s.armed = bool(msg.base_mode & pm.MAV_MODE_FLAG_SAFETY_ARMED)
            try:
                s.mode = pm.Px4Mode.from_custom_mode(msg.custom_mode)
            except ValueError:
                s.mode = None
        elif t == "LOCAL_POSITION_NED":
            s.pos_ned = np.array([msg.x, msg.y, msg.z])
            s.vel_ned = np.array([msg.vx, msg.vy, msg.vz])
        elif t == "ATTITUDE":
            s.yaw_rad = msg.yaw
        elif t == "GLOBAL_POSITION_INT":
            s.lat_deg, s.lon_deg = msg.lat * 1e-7, msg.lon * 1e-7
            s.alt_amsl_m, s.rel_alt_m = msg.alt / 1000.0, msg.relative_alt / 1000.0
        elif t == "EXTENDED_SYS_STATE":
            s.landed_state = int(msg.landed_state)
        elif t == "HOME_POSITION":
            s.home = (msg.latitude * 1e-7, msg.longitude * 1e-7, msg.altitude / 1000.0)
        elif t == "GPS_GLOBAL_ORIGIN":
            s.origin = (msg.latitude * 1e-7, msg.longitude * 1e-7, msg.altitude / 1000.0)
        elif t == "OBSTACLE_DISTANCE":
            s.obstacle_t_s = s.t_s
            d = np.asarray(msg.distances, dtype=np.int64)
            v = d[(d >= msg.min_distance) & (d <= msg.max_distance)]
            s.obstacle_min_m = float(v.min()) / 100.0 if v.size else math.inf
        elif t == "MISSION_ITEM_REACHED":
            s.mission_reached = int(msg.seq)
        elif t == "COMMAND_ACK":
            for c in self.commands:
                if c.command == msg.command and c.result is None and c.sent > 0:
                    c.result = int(msg.result)
                    break
        elif t in ("MISSION_REQUEST_INT", "MISSION_REQUEST") and self._upload is not None:
            self._send_item(int(msg.seq))
        elif t == "MISSION_ACK" and self._upload is not None:
            self.upload_result = int(msg.type)
            self._upload = None
        elif t == "STATUSTEXT":
            self.statustexts.append((s.t_s, str(msg.text)))

    def _service(self) -> None:
        now = time.monotonic()
        if now - self._hb_wall >= 1.0:
            self._hb_wall = now
            cm = int(self.heartbeat_custom_mode)
            self.mav.heartbeat_send(M.MAV_TYPE_ONBOARD_CONTROLLER, M.MAV_AUTOPILOT_INVALID,
                                    pm.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED if cm else 0, cm, M.MAV_STATE_ACTIVE)
        for c in self.commands:
            if c.result is None and c.sent < c.tries and now - c.t_sent > c.timeout_s:
                p = list(c.params) + [0.0] * (7 - len(c.params))
                self.mav.command_long_send(*self.target, c.command, c.sent, *p)
                c.sent += 1
                c.t_sent = now
        self.commands = [c for c in self.commands if not (c.done and now - c.t_sent > 5.0)]
        if self._upload is not None and now - self._upload["t"] > 1.0:
            if self._upload["tries"] >= 5:
                self.upload_result = int(M.MAV_MISSION_OPERATION_CANCELLED)
                self._upload = None
            else:
                self._upload["tries"] += 1
                self._upload["t"] = now
                self.mav.mission_count_send(*self.target, len(self._upload["items"]), 0)

    def answer_step(self) -> None:
        """Answer the pending step request (TIMESYNC: tc1 our clock in ns, ts1 echoed)."""
        if self.step_request is not None:
            self.mav.timesync_send(max(1, time.monotonic_ns()), self.step_request)
            self.step_request = None

    def heartbeat_now(self) -> None:
        """Send our HEARTBEAT at the next service (e.g. after a state change)."""
        self._hb_wall = -math.inf

    @property
    def link_alive(self) -> bool:
        return time.monotonic() - self.state.heartbeat_wall < 3.0

    # -- actions -------------------------------------------------------------------------------------
    def command(self, command: int, *params: float, tries: int = 3) -> Command:
        """Send ``command`` (COMMAND_LONG to the autopilot) with up to ``tries`` tries.

        A new request replaces an unanswered older one of the same command: a COMMAND_ACK
        names the command, not the request, so with the older one still pending the ACK of
        the new one would complete the old one, and each later retry's ACK the one before
        it (a lost ACK then made every ARM retry look unanswered)."""
        c = Command(int(command), tuple(float(p) for p in params), tries=tries)
        self.commands = [o for o in self.commands if not (o.command == c.command and o.result is None)]
        self.commands.append(c)
        self._service()
        return c

    def arm(self) -> Command:
        return self.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1.0, tries=1)

    def takeoff(self, alt_amsl_m: float) -> Command:
        return self.command(M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, math.nan, math.nan, math.nan, alt_amsl_m)

    def set_mode(self, mode: pm.Px4Mode) -> Command:
        return self.command(M.MAV_CMD_DO_SET_MODE, *pm.set_mode_params(mode))

    def upload_waypoints(self, wps: list[tuple[float, float, float]]) -> None:
        """Upload NAV_WAYPOINTs (lat_deg, lon_deg, alt_m AMSL, MAV_FRAME_GLOBAL); see upload_result."""
        for lat, lon, alt in wps:
            if not (-90 <= lat <= 90 and -180 <= lon <= 180 and math.isfinite(alt) and abs(alt) < 1e6):
                raise ValueError(f"waypoint ({lat}, {lon}, {alt}): outside the WGS84 ranges")
        self.upload_result = None
        self._upload = {"items": wps, "t": time.monotonic(), "tries": 1}
        self.mav.mission_count_send(*self.target, len(wps), 0)

    def _send_item(self, seq: int) -> None:
        assert self._upload is not None
        items = self._upload["items"]
        if not 0 <= seq < len(items):
            return
        lat, lon, alt = items[seq]
        self._upload["t"] = time.monotonic()
        self.mav.mission_item_int_send(*self.target, seq, M.MAV_FRAME_GLOBAL, M.MAV_CMD_NAV_WAYPOINT,
                                       int(seq == 0), 1, 0.0, 1.0, 0.0, math.nan,
                                       int(round(lat * 1e7)), int(round(lon * 1e7)), float(alt), 0)

    def send_setpoint(self, type_mask: int, pos: Any, vel: Any, acc: Any, yaw: float) -> None:
        """SET_POSITION_TARGET_LOCAL_NED, MAV_FRAME_LOCAL_NED (NED m, m/s, m/s^2; yaw NED rad)."""
        p, v, a = (np.nan_to_num(np.asarray(x, float)) for x in (pos, vel, acc))
        self.mav.set_position_target_local_ned_send(int(self.state.t_s * 1000) & 0xFFFFFFFF, *self.target,
                                                    M.MAV_FRAME_LOCAL_NED, int(type_mask),
                                                    *map(float, p), *map(float, v), *map(float, a),
                                                    float(yaw) if math.isfinite(yaw) else 0.0, 0.0)

    def statustext(self, severity: int, text: str) -> None:
        self.mav.statustext_send(int(severity), text[:50].encode())

    def ack(self, msg: Any, result: int, result_param2: int = 0) -> None:
        """COMMAND_ACK to the sender; ``result_param2``: for DENIED, the index of the bad parameter."""
        self.acks_sent += 1
        self.mav.command_ack_send(msg.command, int(result), 0, int(result_param2), msg.get_srcSystem(),
                                  msg.get_srcComponent())

    def drop_exchanges(self) -> None:
        """Forget pending commands and the mission upload (after a fault: none of them is trusted)."""
        self.commands.clear()
        self._upload = None
