"""Ground station script: MAV_CMD_BAMBI_START_STOP_MISSION (2720) to the companion, then watch.

It records, from the wire only: the COMMAND_ACK, the companion's BB_<state> STATUSTEXTs (and the
same state, redundantly, from the companion's HEARTBEAT custom_mode), the
autopilot's modes and landed state, LOCAL_POSITION_NED against POSITION_TARGET_LOCAL_NED (the
setpoint the autopilot is tracking, NED m) and the nearest valid OBSTACLE_DISTANCE reading.
Every wait has a wall-clock deadline.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bambi_fw.companion.mission_controller import McState, companion_mode_starts, decode_companion_mode
from bambi_fw.companion.vehicle import COMPANION_COMPONENT_ID
from bambi_fw.mavlink import px4_modes as pm
from bambi_fw.mavlink.dialect import dialect

M = dialect()


@dataclass(frozen=True)
class TriggerParams:
    """The 2720 parameters (see mavlink_defs/bambi.xml). Altitudes m; lat/lon deg WGS84."""

    takeoff_alt_m: float = 10.0
    ortho_lat_deg: float = 46.452895
    ortho_lon_deg: float = 11.490920
    ortho_alt_amsl_m: float = 1455.0
    scan_alt_m: float = 10.0
    footprint_min_m: float = 0.0

    def params(self, start: bool) -> list[float]:
        return [1.0 if start else 0.0, self.takeoff_alt_m, self.ortho_lat_deg, self.ortho_lon_deg,
                self.ortho_alt_amsl_m, self.scan_alt_m, self.footprint_min_m]


@dataclass
class GcsResult:
    """What the ground station saw. Times are autopilot time (s)."""

    ack_result: int | None = None
    ack_tries: int = 0
    states: list[tuple[float, str]] = field(default_factory=list)
    statustexts: list[tuple[float, int, int, str]] = field(default_factory=list)
    modes: list[tuple[float, str]] = field(default_factory=list)
    completed: bool = False
    landed_disarmed: bool = False
    min_obstacle_m: float = math.inf
    obstacle_messages: int = 0
    track: list[tuple[float, float, float, float, float, float, float]] = field(default_factory=list)
    wall_s: float = 0.0
    t_first_s: float = math.nan
    t_last_s: float = math.nan
    abort_ack: int | None = None
    #: the companion's state from its HEARTBEAT custom_mode: (autopilot time s, state, missions)
    companion_heartbeats: list[tuple[float, str, int]] = field(default_factory=list)
    #: the companion's CRITICAL (or worse) STATUSTEXTs: faults, restarts, failsafes (t, text)
    faults: list[tuple[float, str]] = field(default_factory=list)
    #: companion HEARTBEAT gaps longer than 3 s wall: (autopilot time s at the gap's end, gap s)
    companion_silences: list[tuple[float, float]] = field(default_factory=list)

    @property
    def failsafe(self) -> bool:
        """The companion went through a FAILSAFE_* state (its HEARTBEAT or STATUSTEXT says so)."""
        return any(st.startswith("FAILSAFE") for _, st, _ in self.companion_heartbeats) or \
            any(st.startswith("FAILSAFE") for _, st in self.states)

    @property
    def realtime_factor(self) -> float:
        return (self.t_last_s - self.t_first_s) / self.wall_s if self.wall_s > 0 else math.nan

    def window(self, start_state: str, end_state: str) -> tuple[float, float]:
        t0 = next((t for t, s in self.states if s == start_state), math.nan)
        t1 = next((t for t, s in self.states if s == end_state and t >= t0), math.nan)
        return t0, t1

    def tracking(self, start_state: str = "COVERAGE_FLIGHT", end_state: str = "LANDING") -> dict[str, float]:
        """2D |p - p_sp| (eq. 2.8) over the window, from LOCAL_POSITION_NED vs POSITION_TARGET_LOCAL_NED."""
        return self.tracking_between(*self.window(start_state, end_state))

    def tracking_between(self, t0: float, t1: float) -> dict[str, float]:
        """2D |p - p_sp| (eq. 2.8, m) over autopilot time [t0, t1] s, as received on the wire."""
        a = np.array(self.track) if self.track else np.zeros((0, 7))
        sel = (a[:, 0] >= t0) & (a[:, 0] <= t1) if a.size else np.zeros(0, bool)
        if not sel.any():
            return {"n": 0}
        e = np.hypot(a[sel, 1] - a[sel, 4], a[sel, 2] - a[sel, 5])
        return {"n": int(sel.sum()), "mean_m": float(e.mean()), "std_m": float(e.std()),
                "min_m": float(e.min()), "max_m": float(e.max()), "duration_s": float(t1 - t0)}

    def as_dict(self) -> dict[str, Any]:
        return {"ack_result": self.ack_result, "ack_tries": self.ack_tries, "completed": self.completed,
                "landed_disarmed": self.landed_disarmed, "states": self.states, "modes": self.modes,
                "min_obstacle_m": self.min_obstacle_m if math.isfinite(self.min_obstacle_m) else None,
                "obstacle_messages": self.obstacle_messages, "tracking": self.tracking(),
                "realtime_factor": self.realtime_factor, "wall_s": self.wall_s, "abort_ack": self.abort_ack,
                "companion_heartbeats": self.companion_heartbeats, "faults": self.faults,
                "failsafe": self.failsafe, "companion_silences": self.companion_silences,
                "statustexts": [(t, sys, sev, txt) for t, sys, sev, txt in self.statustexts]}


def connect(url: str, system_id: int = 255, component_id: int = 190, signing_key: bytes | None = None) -> Any:
    """A pymavlink connection speaking the bambi dialect."""
    os.environ.setdefault("MAVLINK20", "1")
    from pymavlink import mavutil

    c = mavutil.mavlink_connection(url, source_system=system_id, source_component=component_id)
    c.mav = M.MAVLink(c, srcSystem=system_id, srcComponent=component_id)
    c.mav.robust_parsing = True
    from bambi_fw.mavlink.link import enlarge_rcvbuf

    if hasattr(c, "port"):
        enlarge_rcvbuf(c.port)
    if signing_key is not None:
        from bambi_fw.mavlink.signing import signing_timestamp_now

        c.setup_signing(signing_key, sign_outgoing=True, initial_timestamp=signing_timestamp_now())
    return c


def run_ground_station(url: str, trigger: TriggerParams | None = None, timeout_s: float = 300.0,
                       abort_at_state: str | None = None, progress: bool = False) -> GcsResult:
    """Send the start trigger, watch until the mission completed and the vehicle is landed and
    disarmed (or timeout_s wall), optionally send the stop trigger when ``abort_at_state`` is seen."""
    trigger = trigger or TriggerParams()
    res = GcsResult()
    c = connect(url)
    wall0 = time.monotonic()
    deadline = wall0 + timeout_s
    hb_wall = -math.inf
    companion_seen = False
    sent_at = -math.inf
    armed = False
    landed = 0
    mode: str | None = None
    pos_sp: tuple[float, float, float] | None = None
    aborted = False
    finished = False
    missions0: int | None = None
    starts0: int | None = None  # the companion's start count before our start
    busy_seen = False
    t_fcu = 0.0
    comp_hb_wall = math.nan
    try:
        while time.monotonic() < deadline:
            now = time.monotonic()
            if now - hb_wall > 1.0:
                hb_wall = now
                c.mav.heartbeat_send(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, M.MAV_STATE_ACTIVE)
            if companion_seen and res.ack_result is None and now - sent_at > 1.0:
                if res.ack_tries >= 10:
                    break
                c.mav.command_long_send(1, COMPANION_COMPONENT_ID, M.MAV_CMD_BAMBI_START_STOP_MISSION,
                                        res.ack_tries, *trigger.params(True))
                res.ack_tries += 1
                sent_at = now
            msg = c.recv_match(blocking=True, timeout=0.05)
            if msg is None:
                continue
            t = msg.get_type()
            src = (msg.get_srcSystem(), msg.get_srcComponent())
            tb = getattr(msg, "time_boot_ms", None)
            if tb is not None and src == (1, 1):
                t_fcu = max(t_fcu, tb / 1000.0)
                if math.isnan(res.t_first_s):
                    res.t_first_s = t_fcu
                res.t_last_s = t_fcu
            if t == "HEARTBEAT":
                if src == (1, COMPANION_COMPONENT_ID):
                    companion_seen = True
                    if math.isfinite(comp_hb_wall) and now - comp_hb_wall > 3.0:
                        res.companion_silences.append((t_fcu, now - comp_hb_wall))
                        if progress:
                            print(f"[{t_fcu:8.2f} s] companion silent for {now - comp_hb_wall:.1f} s", flush=True)
                    comp_hb_wall = now
                    hb_state, missions = decode_companion_mode(msg.custom_mode)
                    starts = companion_mode_starts(msg.custom_mode)
                    if hb_state is not None:
                        if missions0 is None:
                            missions0 = missions
                        if starts0 is None:
                            # the trigger goes out only after the first heartbeat; if every
                            # READY before it was lost, this is already our mission's count
                            ours = hb_state is not McState.READY and res.ack_result == M.MAV_RESULT_ACCEPTED
                            starts0 = (starts - 1) & 0xFF if ours else starts
                        last = res.companion_heartbeats[-1] if res.companion_heartbeats else None
                        if last is None or last[1:] != (hb_state.value, missions):
                            res.companion_heartbeats.append((t_fcu, hb_state.value, missions))
                        if hb_state is not McState.READY:
                            busy_seen = True
                        elif (busy_seen and res.ack_result == M.MAV_RESULT_ACCEPTED and not finished
                              and starts != starts0):
                            # the mission ended even if its BB_READY STATUSTEXT was lost; a
                            # READY with the old start count is a late copy from before the
                            # start (reordered on the link), not the end
                            res.completed = missions > missions0
                            finished = True
                elif src == (1, 1):
                    armed = bool(msg.base_mode & pm.MAV_MODE_FLAG_SAFETY_ARMED)
                    try:
                        name = pm.Px4Mode.from_custom_mode(msg.custom_mode).name
                    except ValueError:
                        name = f"custom {msg.custom_mode}"
                    if name != mode:
                        mode = name
                        res.modes.append((t_fcu, name))
            elif t == "COMMAND_ACK" and msg.command == M.MAV_CMD_BAMBI_START_STOP_MISSION:
                if aborted:
                    res.abort_ack = int(msg.result)
                elif res.ack_result is None:
                    if msg.result == M.MAV_RESULT_TEMPORARILY_REJECTED and res.ack_tries < 10:
                        sent_at = time.monotonic()  # companion not ready yet: retry in 1 s
                        continue
                    res.ack_result = int(msg.result)
                    if res.ack_result != M.MAV_RESULT_ACCEPTED:
                        break
            elif t == "STATUSTEXT":
                text = str(msg.text)
                res.statustexts.append((t_fcu, src[1], int(msg.severity), text))
                if src[1] == COMPANION_COMPONENT_ID and int(msg.severity) <= M.MAV_SEVERITY_CRITICAL:
                    res.faults.append((t_fcu, text))
                if progress:
                    print(f"[{t_fcu:8.2f} s] {'companion' if src[1] == COMPANION_COMPONENT_ID else 'autopilot'}: {text}",
                          flush=True)
                if src[1] == COMPANION_COMPONENT_ID and text.startswith("BB_"):
                    state = text[3:].split("-", 1)[0]
                    res.states.append((t_fcu, state))
                    busy_seen = busy_seen or state != "READY"
                    if abort_at_state is not None and state == abort_at_state and not aborted:
                        aborted = True
                        c.mav.command_long_send(1, COMPANION_COMPONENT_ID, M.MAV_CMD_BAMBI_START_STOP_MISSION,
                                                0, *trigger.params(False))
                    # any state but READY since the start (the ARMING text alone may be lost)
                    if state == "READY" and busy_seen and not finished:
                        res.completed = "mission complete" in text
                        finished = True
            elif t == "EXTENDED_SYS_STATE" and src == (1, 1):
                landed = int(msg.landed_state)
            elif t == "POSITION_TARGET_LOCAL_NED" and src == (1, 1):
                pos_sp = (msg.x, msg.y, msg.z)
            elif t == "LOCAL_POSITION_NED" and src == (1, 1) and pos_sp is not None:
                res.track.append((msg.time_boot_ms / 1000.0, msg.x, msg.y, msg.z, *pos_sp))
            elif t == "OBSTACLE_DISTANCE":
                res.obstacle_messages += 1
                d = np.asarray(msg.distances, dtype=np.int64)
                v = d[(d >= msg.min_distance) & (d <= msg.max_distance)]
                if v.size:
                    res.min_obstacle_m = min(res.min_obstacle_m, float(v.min()) / 100.0)
            if finished and landed == 1 and not armed:
                res.landed_disarmed = True
                break
    finally:
        res.wall_s = time.monotonic() - wall0
        c.close()
    return res
