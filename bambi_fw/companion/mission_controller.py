"""Mission controller FSM (seed-code.md §4.2) with its bugs fixed, and the companion main loop.

Nominal flow: READY -(2720 start)-> ARMING -> TAKING_OFF -> CHANGING_TO_AUTO_MODE ->
STARTING_PHOTO_MISSION -> REACHING_MISSION_START_POINT -> TAKING_ORTHO_PHOTO ->
GENERATING_BOUNDARY -> COVERAGE_PATH_PLANNING -> GENERATING_TRAJECTORY -> COVERAGE_FLIGHT ->
LANDING -> READY. Abort (2720 with param1 = 0): ARMING -> READY; TAKING_OFF -> LANDING;
later states -> MISSION_CANCELLING_RTL (the flight controller is told to stop) -> READY.

Fixes: every trigger is answered with COMMAND_ACK (param1 other than 0/1 -> DENIED, start while
busy -> TEMPORARILY_REJECTED); arming tries bounded and answered by COMMAND_ACK, not assumed;
a takeoff abort waits for the landing; a refused mode change aborts with RTL instead of a dead
end, and WAITING_FOR_RESET is left by a stop trigger once on the ground; the coverage frame is
the local tangent plane about GPS_GLOBAL_ORIGIN (not UTM about home); the trajectory is the
feasible generator (a_max honoured); status texts are formatted correctly and never overflow.
The orthophoto and boundary detection are stubs, as in the original: the field boundary
comes from a file.
"""

from __future__ import annotations

import enum
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bambi_fw.companion.flight_controller import FcConfig, FcState, FlightController
from bambi_fw.companion.vehicle import VehicleLink
from bambi_fw.mavlink import px4_modes as pm
from bambi_fw.mavlink.dialect import dialect

M = dialect()


class McState(enum.Enum):
    INIT = "INIT"
    READY = "READY"
    ARMING = "ARMING"
    TAKING_OFF = "TAKING_OFF"
    CHANGING_TO_AUTO_MODE = "CHANGING_TO_AUTO_MODE"
    STARTING_PHOTO_MISSION = "STARTING_PHOTO_MISSION"
    REACHING_MISSION_START_POINT = "REACHING_MISSION_START_POINT"
    TAKING_ORTHO_PHOTO = "TAKING_ORTHO_PHOTO"
    GENERATING_BOUNDARY = "GENERATING_BOUNDARY"
    COVERAGE_PATH_PLANNING = "COVERAGE_PATH_PLANNING"
    GENERATING_TRAJECTORY = "GENERATING_TRAJECTORY"
    COVERAGE_FLIGHT = "COVERAGE_FLIGHT"
    LANDING = "LANDING"
    MISSION_CANCELLING_RTL = "MISSION_CANCELLING_RTL"
    WAITING_FOR_RESET = "WAITING_FOR_RESET"


_STATES = list(McState)


def encode_companion_mode(state: McState, missions_completed: int) -> int:
    """The companion's HEARTBEAT custom_mode: bits 0-7 = 1 + index of the state in McState,
    bits 8-23 = completed missions. A periodic, redundant copy of the BB_<STATE> STATUSTEXTs
    (one lost STATUSTEXT on UDP must not hide a state from the ground station)."""
    return (_STATES.index(state) + 1) | ((int(missions_completed) & 0xFFFF) << 8)


def decode_companion_mode(custom_mode: int) -> tuple[McState | None, int]:
    """(state, completed missions) from a companion HEARTBEAT custom_mode (state None if 0/unknown)."""
    i = (int(custom_mode) & 0xFF) - 1
    return (_STATES[i] if 0 <= i < len(_STATES) else None), (int(custom_mode) >> 8) & 0xFFFF


ABORT_TO_RTL = {McState.CHANGING_TO_AUTO_MODE, McState.STARTING_PHOTO_MISSION,
                McState.REACHING_MISSION_START_POINT, McState.TAKING_ORTHO_PHOTO,
                McState.GENERATING_BOUNDARY, McState.COVERAGE_PATH_PLANNING,
                McState.GENERATING_TRAJECTORY, McState.COVERAGE_FLIGHT}


@dataclass(frozen=True)
class MissionTrigger:
    """MAV_CMD_BAMBI_START_STOP_MISSION (2720) parameters (the documented layout, no hotfix)."""

    start: bool
    takeoff_alt_m: float          #: above home; also the returning altitude
    ortho_lat_deg: float
    ortho_lon_deg: float
    ortho_alt_amsl_m: float
    scan_alt_m: float             #: above ground
    footprint_min_m: float        #: smallest ground-footprint dimension at scan_alt_m

    @classmethod
    def from_command(cls, msg: Any) -> "MissionTrigger":
        return cls(msg.param1 == 1, msg.param2, msg.param3, msg.param4, msg.param5, msg.param6, msg.param7)


@dataclass(frozen=True)
class McConfig:
    """Mission settings. Speeds m/s, accelerations m/s^2, jerk m/s^3, times s (autopilot time)."""

    field_path: Path | None = None   #: field boundary (GeoJSON/KML); None = the sample field
    speed_m_s: float = 4.0
    a_max_m_s2: float = 3.0
    j_max_m_s3: float = 4.0
    rate_hz: float = 50.0
    turn: str = "arc"
    arm_interval_s: float = 2.0
    max_arming_tries: int = 5
    auto_mode_delay_s: float = 2.0
    obstacle_stale_s: float = 0.5
    #: the return leg reaches the returning altitude this far (horizontally, m) before home and
    #: flies the rest level; the descent from the scanning altitude spreads over the leg before
    low_return_leg_m: float = 60.0
    fc: FcConfig = field(default_factory=FcConfig)


class MissionController:
    """The whole companion: mission FSM + flight controller over one VehicleLink."""

    def __init__(self, link: VehicleLink, cfg: McConfig | None = None) -> None:
        self.link = link
        self.cfg = cfg or McConfig()
        self.fc = FlightController(link, self.cfg.fc)
        self.state = McState.INIT
        self.trigger: MissionTrigger | None = None
        self._t_state = 0.0
        self._cmd: Any = None
        self._arm_tries = 0
        self.home: tuple[float, float, float] | None = None
        self.trajectory: Any = None
        self.path: Any = None
        self.history: list[tuple[float, str]] = []
        self.missions_completed = 0
        self.aborts = 0
        self.stale_obstacle_events = 0
        self._stale = False

    # -- helpers -----------------------------------------------------------------------------
    def _go(self, s: McState, note: str = "") -> None:
        self.state = s
        self._t_state = self.link.state.t_s
        self.history.append((self._t_state, s.value))
        self.link.statustext(M.MAV_SEVERITY_INFO, f"BB_{s.value}-{note}"[:50])
        self.link.heartbeat_custom_mode = encode_companion_mode(s, self.missions_completed)
        self.link.heartbeat_now()

    def _info(self, text: str, severity: int = M.MAV_SEVERITY_INFO) -> None:
        self.link.statustext(severity, text[:50])

    # -- the trigger ----------------------------------------------------------------------------
    def on_trigger(self, msg: Any) -> None:
        if msg.param1 not in (0.0, 1.0):
            self.link.ack(msg, M.MAV_RESULT_DENIED)
            self._info(f"BB trigger denied: param1={msg.param1:g}", M.MAV_SEVERITY_WARNING)
            return
        trig = MissionTrigger.from_command(msg)
        if trig.start:
            if self.state is not McState.READY:
                self.link.ack(msg, M.MAV_RESULT_TEMPORARILY_REJECTED)
                return
            bad = [n for n, v in (("takeoff", trig.takeoff_alt_m), ("scan", trig.scan_alt_m))
                   if not (math.isfinite(v) and v > 0)]
            if bad or not (math.isfinite(trig.ortho_lat_deg) and math.isfinite(trig.ortho_lon_deg)):
                self.link.ack(msg, M.MAV_RESULT_DENIED)
                self._info("BB trigger denied: bad altitudes/position", M.MAV_SEVERITY_WARNING)
                return
            self.trigger = trig
            self.link.ack(msg, M.MAV_RESULT_ACCEPTED)
            self._arm_tries = 0
            self._cmd = None
            self._go(McState.ARMING)
        else:
            self.link.ack(msg, M.MAV_RESULT_ACCEPTED)
            self.abort("stop trigger")

    def abort(self, why: str) -> None:
        s = self.state
        self.aborts += 1
        self.fc.stop()
        if s is McState.ARMING:
            self._go(McState.READY, "aborted")
        elif s is McState.TAKING_OFF:
            self._cmd = self.link.set_mode(pm.LAND)
            self._go(McState.LANDING, "aborted")
        elif s in ABORT_TO_RTL:
            self._cmd = self.link.set_mode(pm.RTL)
            self._go(McState.MISSION_CANCELLING_RTL, why)
        elif s is McState.WAITING_FOR_RESET:
            if self.link.state.landed_state == 1:
                self._go(McState.READY, "reset")
            else:
                self._cmd = self.link.set_mode(pm.RTL)
                self._go(McState.MISSION_CANCELLING_RTL, "reset")

    # -- the loop ---------------------------------------------------------------------------------
    def tick(self) -> None:
        for msg in self.link.inbox:
            self.on_trigger(msg)
        self.link.inbox.clear()
        st = self.link.state
        t = st.t_s
        s = self.state
        self.fc.tick()
        self._watch_obstacles(t)
        if s is McState.INIT:
            if math.isfinite(st.lat_deg) and st.origin is not None and st.home is not None:
                self._go(McState.READY)
        elif s is McState.ARMING:
            self._arming(t)
        elif s is McState.TAKING_OFF:
            assert self.trigger is not None
            if self._cmd is not None and self._cmd.done and not self._cmd.accepted:
                self._info("BB takeoff refused", M.MAV_SEVERITY_ERROR)
                self._go(McState.READY, "takeoff refused")
            elif st.rel_alt_m > self.trigger.takeoff_alt_m - 0.3:
                tr = self.trigger
                self.link.upload_waypoints([(tr.ortho_lat_deg, tr.ortho_lon_deg, tr.ortho_alt_amsl_m)])
                self._cmd = None
                self._go(McState.CHANGING_TO_AUTO_MODE)
        elif s is McState.CHANGING_TO_AUTO_MODE:
            if self.link.upload_result not in (None, M.MAV_MISSION_ACCEPTED):
                self._refused("mission upload failed")
            elif self.link.upload_result == M.MAV_MISSION_ACCEPTED and t - self._t_state >= self.cfg.auto_mode_delay_s:
                st.mission_reached = -1
                self._cmd = self.link.set_mode(pm.MISSION)
                self._go(McState.STARTING_PHOTO_MISSION)
        elif s is McState.STARTING_PHOTO_MISSION:
            if st.mode == pm.MISSION:
                self._go(McState.REACHING_MISSION_START_POINT)
            elif self._cmd is not None and self._cmd.done and not self._cmd.accepted:
                self._refused("AUTO.MISSION refused")
        elif s is McState.REACHING_MISSION_START_POINT:
            if st.mission_reached >= 0 or self._at_ortho_point():
                self._go(McState.TAKING_ORTHO_PHOTO, "stub: boundary from file")
            elif st.mode not in (pm.MISSION, None):
                self._refused(f"left AUTO.MISSION ({st.mode.name if st.mode else '?'})")
        elif s is McState.TAKING_ORTHO_PHOTO:
            self._go(McState.GENERATING_BOUNDARY)
        elif s is McState.GENERATING_BOUNDARY:
            self._go(McState.COVERAGE_PATH_PLANNING)
        elif s is McState.COVERAGE_PATH_PLANNING:
            self._plan()
        elif s is McState.GENERATING_TRAJECTORY:
            self._trajectory()
        elif s is McState.COVERAGE_FLIGHT:
            if self.fc.state is FcState.REACHED_HOME:
                self._cmd = self.link.set_mode(pm.LAND)
                self.fc.stop()
                self._go(McState.LANDING)
            elif self.fc.state is FcState.FAILED:
                self._info("BB flight controller failed: RTL", M.MAV_SEVERITY_ERROR)
                self.abort("offboard lost")
        elif s in (McState.LANDING, McState.MISSION_CANCELLING_RTL):
            if st.landed_state == 1 and not st.armed:
                if s is McState.LANDING and self.history and any(h[1] == "COVERAGE_FLIGHT" for h in self.history[-4:]):
                    self.missions_completed += 1
                    self._go(McState.READY, "mission complete")
                else:
                    self._go(McState.READY, "on ground")

    def _at_ortho_point(self, radius_m: float = 1.0, speed_m_s: float = 0.3) -> bool:
        """At rest within radius_m of the orthophoto point: MISSION_ITEM_REACHED is sent once,
        and a lossy link may drop it."""
        st = self.link.state
        tr = self.trigger
        if tr is None or st.origin is None or st.mode != pm.MISSION or not np.all(np.isfinite(st.pos_ned)):
            return False
        from bambi_fw.geo import LocalTangentPlane

        goal = LocalTangentPlane(*st.origin).to_ned(tr.ortho_lat_deg, tr.ortho_lon_deg, tr.ortho_alt_amsl_m)[0]
        return bool(np.linalg.norm(st.pos_ned - goal) < radius_m and np.linalg.norm(st.vel_ned) < speed_m_s)

    def _refused(self, why: str) -> None:
        self._info(f"BB {why}", M.MAV_SEVERITY_ERROR)
        self.fc.stop()
        self._cmd = self.link.set_mode(pm.RTL)
        self._go(McState.MISSION_CANCELLING_RTL, why)

    def _arming(self, t: float) -> None:
        st = self.link.state
        c = self._cmd
        if c is None or (c.done and not c.accepted and t - self._t_state >= self.cfg.arm_interval_s):
            if self._arm_tries >= self.cfg.max_arming_tries:
                self._go(McState.READY, "arming failed")
                return
            self._arm_tries += 1
            self._t_state = t
            self._cmd = self.link.arm()
            return
        if c.accepted and st.armed and c.command == M.MAV_CMD_COMPONENT_ARM_DISARM:
            assert self.trigger is not None
            self.home = st.home
            alt = (st.home[2] if st.home else st.alt_amsl_m) + self.trigger.takeoff_alt_m
            self._cmd = self.link.takeoff(alt)
            self._go(McState.TAKING_OFF)

    def _watch_obstacles(self, t: float) -> None:
        st = self.link.state
        flying = self.state in (McState.COVERAGE_FLIGHT, McState.REACHING_MISSION_START_POINT)
        stale = flying and t - st.obstacle_t_s > self.cfg.obstacle_stale_s
        if stale and not self._stale:
            self.stale_obstacle_events += 1
            self._info(f"BB obstacle data stale > {self.cfg.obstacle_stale_s:g} s", M.MAV_SEVERITY_WARNING)
        elif self._stale and not stale and flying:
            self._info("BB obstacle data back")
        self._stale = stale

    # -- planning -----------------------------------------------------------------------------------
    def _plan(self) -> None:
        from bambi_fw.coverage import Camera, Field, load_sample_field, plan_coverage
        from bambi_fw.geo import LocalTangentPlane

        tr = self.trigger
        st = self.link.state
        assert tr is not None and st.origin is not None
        try:
            fld = Field.load(self.cfg.field_path) if self.cfg.field_path else load_sample_field()
            cam = Camera(altitude_agl_m=tr.scan_alt_m)
            if math.isfinite(tr.footprint_min_m) and tr.footprint_min_m > 0:
                vfov = math.degrees(2 * math.atan(tr.footprint_min_m / (2 * tr.scan_alt_m)))
                cam = Camera(altitude_agl_m=tr.scan_alt_m, hfov_deg=vfov * 45.0 / 37.0, vfov_deg=vfov)
            ltp = LocalTangentPlane(*st.origin)
            self.path = plan_coverage(fld, cam, origin=ltp, turn=self.cfg.turn)  # type: ignore[arg-type]
        except Exception as exc:
            self._refused(f"planning failed: {type(exc).__name__}")
            return
        self._go(McState.GENERATING_TRAJECTORY, f"{self.path.n_lanes} lanes")

    def _trajectory(self) -> None:
        from bambi_fw.trajectory import generate_feasible

        tr = self.trigger
        st = self.link.state
        assert tr is not None and self.path is not None
        wps = np.asarray(self.path.waypoints_ned, float).copy()
        # the original's layout: from the current position, the lanes at scanning altitude,
        # back home at the returning altitude (= take-off altitude, relative to home)
        home_ned = np.array([0.0, 0.0, 0.0])
        if st.home is not None and st.origin is not None:
            from bambi_fw.geo import LocalTangentPlane

            home_ned = LocalTangentPlane(*st.origin).to_ned(st.home[0], st.home[1], st.home[2])[0]
        body = wps[1:-1]
        ret = np.array([home_ned[0], home_ned[1], home_ned[2] - tr.takeoff_alt_m])
        path = np.vstack([st.pos_ned, body, return_leg(body[-1], ret, self.cfg.low_return_leg_m)])
        keep = np.ones(len(path), bool)
        keep[1:] = np.linalg.norm(np.diff(path, axis=0), axis=1) > 0.05
        path = path[keep]
        try:
            self.trajectory = generate_feasible(path, self.cfg.speed_m_s, self.cfg.a_max_m_s2, self.cfg.j_max_m_s3,
                                                rate_hz=self.cfg.rate_hz, drag_coeff_per_s=_drag_per_s())
        except Exception as exc:
            self._refused(f"trajectory failed: {type(exc).__name__}")
            return
        self.fc.stop()
        self.fc.start(self.trajectory)
        self._go(McState.COVERAGE_FLIGHT, f"{self.trajectory.t_s[-1]:.0f} s")

    def status(self) -> dict[str, Any]:
        return {"state": self.state.value, "fc": self.fc.status(), "missions_completed": self.missions_completed,
                "aborts": self.aborts, "stale_obstacle_events": self.stale_obstacle_events,
                "history": self.history}


def return_leg(last_ned: np.ndarray, home_ned: np.ndarray, low_leg_m: float) -> np.ndarray:
    """Waypoints of the return leg (NED m) from the last lane end to ``home_ned`` (at the
    returning altitude): a straight line that reaches the returning altitude ``low_leg_m``
    (horizontal) before home, so that the last part of the leg is level and low."""
    last = np.asarray(last_ned, float)
    home = np.asarray(home_ned, float)
    d = home[:2] - last[:2]
    dist = float(np.hypot(*d))
    if dist <= low_leg_m + 1.0 or abs(last[2] - home[2]) < 0.05:
        return home[None, :]
    knee = np.array([*(home[:2] - d / dist * low_leg_m), home[2]])
    return np.vstack([knee, home])


def _drag_per_s() -> float:
    from bambi_fw.sim import VehicleParams

    return float(VehicleParams().drag_per_s_at_hover)


def run_companion(url: str, cfg: McConfig | None = None, max_wall_s: float | None = None,
                  signing_key: bytes | None = None, stop_after_missions: int | None = None,
                  stop: Any = None) -> dict[str, Any]:
    """Run the companion until max_wall_s, stop_after_missions completed missions or ``stop``
    (a threading.Event) is set; returns status()."""
    link = VehicleLink(url, signing_key=signing_key)
    mc = MissionController(link, cfg)
    t0 = time.monotonic()
    last_t = -1.0
    try:
        while (max_wall_s is None or time.monotonic() - t0 < max_wall_s) and not (stop is not None and stop.is_set()):
            link.poll(0.01)
            if link.state.t_s != last_t:  # one tick per autopilot time step
                last_t = link.state.t_s
                mc.tick()
            elif mc.state is McState.READY and link.inbox:
                mc.tick()
            if stop_after_missions is not None and mc.missions_completed >= stop_after_missions:
                break
    finally:
        link.close()
    return mc.status()
