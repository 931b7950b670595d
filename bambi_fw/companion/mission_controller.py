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
import os
import signal
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bambi_fw.companion.flight_controller import FcConfig, FcState, FlightController
from bambi_fw.companion.trigger import MissionTrigger, TriggerError, TriggerLimits, validate_trigger
from bambi_fw.companion.vehicle import VehicleLink
from bambi_fw.errors import BambiValueError
from bambi_fw.mavlink import px4_modes as pm
from bambi_fw.mavlink.dialect import dialect

M = dialect()


class InjectedFault(RuntimeError):
    """Raised by the fault injection of the tests (McConfig.inject_fault)."""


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
    #: safe states after a fault (appended: the HEARTBEAT indices of the states above stay)
    FAILSAFE_HOLD = "FAILSAFE_HOLD"
    FAILSAFE_RTL = "FAILSAFE_RTL"
    FAILSAFE_LAND = "FAILSAFE_LAND"


_STATES = list(McState)


def encode_companion_mode(state: McState, missions_completed: int, missions_started: int = 0) -> int:
    """The companion's HEARTBEAT custom_mode: bits 0-7 = 1 + index of the state in McState,
    bits 8-23 = completed missions, bits 24-31 = accepted starts (mod 256). A periodic,
    redundant copy of the BB_<STATE> STATUSTEXTs (one lost STATUSTEXT on UDP must not hide a
    state from the ground station). The start count tells a late READY HEARTBEAT from before
    a start (a link that reorders delivers it after the start's ARMING) from the READY that
    ends the mission."""
    return ((_STATES.index(state) + 1) | ((int(missions_completed) & 0xFFFF) << 8)
            | ((int(missions_started) & 0xFF) << 24))


def decode_companion_mode(custom_mode: int) -> tuple[McState | None, int]:
    """(state, completed missions) from a companion HEARTBEAT custom_mode (state None if 0/unknown)."""
    i = (int(custom_mode) & 0xFF) - 1
    return (_STATES[i] if 0 <= i < len(_STATES) else None), (int(custom_mode) >> 8) & 0xFFFF


def companion_mode_starts(custom_mode: int) -> int:
    """Accepted starts (mod 256) from a companion HEARTBEAT custom_mode."""
    return (int(custom_mode) >> 24) & 0xFF


#: a restarted companion counts its starts from here, so that its READY differs from the
#: READY its predecessor sent before the mission it took over
RESTARTED_STARTS = 0x80


#: uploads of the orthophoto waypoint before the mission is cancelled
MAX_UPLOAD_TRIES = 3

ABORT_TO_RTL = {McState.CHANGING_TO_AUTO_MODE, McState.STARTING_PHOTO_MISSION,
                McState.REACHING_MISSION_START_POINT, McState.TAKING_ORTHO_PHOTO,
                McState.GENERATING_BOUNDARY, McState.COVERAGE_PATH_PLANNING,
                McState.GENERATING_TRAJECTORY, McState.COVERAGE_FLIGHT}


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
    #: physical ranges of the 2720 parameters (ceiling AGL, range from home, footprint)
    limits: TriggerLimits = field(default_factory=TriggerLimits)
    #: after a fault in the air: hold (AUTO.LOITER) this long, then RTL; s autopilot time
    failsafe_hold_s: float = 5.0
    #: a requested mode not in effect after this long counts as refused (RTL -> LAND), s
    failsafe_mode_timeout_s: float = 5.0
    #: RTL not on the ground after this long -> LAND, s
    failsafe_rtl_timeout_s: float = 600.0
    #: fault injection for tests: "raise:STATE" or "kill:STATE" (STATE a McState name or
    #: FC_<FcState name>): raise an exception / SIGKILL this process at the first tick there
    inject_fault: str | None = None

    def __post_init__(self) -> None:
        for name, lo, hi in (("speed_m_s", 0.1, 30.0), ("a_max_m_s2", 0.1, 20.0), ("j_max_m_s3", 0.1, 100.0),
                             ("rate_hz", 1.0, 500.0), ("arm_interval_s", 0.1, 60.0), ("auto_mode_delay_s", 0.0, 60.0),
                             ("obstacle_stale_s", 0.01, 60.0), ("low_return_leg_m", 0.0, 10000.0),
                             ("failsafe_hold_s", 0.0, 600.0), ("failsafe_mode_timeout_s", 0.5, 600.0),
                             ("failsafe_rtl_timeout_s", 1.0, 36000.0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and lo <= v <= hi):
                raise BambiValueError(f"{name}: must be a finite number in [{lo:g}, {hi:g}], got {v!r}")
        if isinstance(self.max_arming_tries, bool) or not isinstance(self.max_arming_tries, int) \
                or not 1 <= self.max_arming_tries <= 100:
            raise BambiValueError(f"max_arming_tries: must be an integer in [1, 100], got {self.max_arming_tries!r}")
        if self.turn not in ("arc", "corner"):
            raise BambiValueError(f"turn: must be 'arc' or 'corner', got {self.turn!r}")
        if self.inject_fault is not None:
            kind, _, where = self.inject_fault.partition(":")
            names = {m.value for m in McState} | {"FC_" + f.value for f in FcState}
            if kind not in ("raise", "kill") or where not in names:
                raise BambiValueError(f"inject_fault: expected raise:STATE or kill:STATE with STATE one of "
                                      f"{sorted(names)}, got {self.inject_fault!r}")


class MissionController:
    """The whole companion: mission FSM + flight controller over one VehicleLink."""

    def __init__(self, link: VehicleLink, cfg: McConfig | None = None) -> None:
        self.link = link
        self.cfg = cfg or McConfig()
        self.fc = self._new_fc()
        self.state = McState.INIT
        self.trigger: MissionTrigger | None = None
        self._trigger_src: tuple[int, int] | None = None  #: who sent the accepted start
        self._t_state = 0.0
        self._cmd: Any = None
        self._upload_tries = 0
        self._arm_tries = 0
        self.home: tuple[float, float, float] | None = None
        self.trajectory: Any = None
        self.path: Any = None
        self.history: list[tuple[float, str]] = []
        self.missions_completed = 0
        self.missions_started = 0  #: accepted starts (mod 256 on the wire); see encode_companion_mode
        self.aborts = 0
        self.stale_obstacle_events = 0
        self._stale = False
        self.denied = 0
        self.faults = 0
        self.failsafes = 0
        self.fault_log: list[tuple[float, str, str]] = []
        #: why the previous companion process ended, when this one replaces it (the supervisor
        #: says so); None for a first start
        self.restart_reason: str | None = None
        self._told_restart = False
        self._fs_t_req = 0.0
        self._mode_t_req = -math.inf
        #: LAND / RTL asked again because the vehicle was still in OFFBOARD or AUTO.LOITER
        self.mode_rerequests = 0
        self._injected = False
        #: what "kill:STATE" does (tests in one process replace it)
        self.kill_hook: Any = lambda: os.kill(os.getpid(), signal.SIGKILL)
        self._waiting_note = False

    @property
    def restarted(self) -> bool:
        return self.restart_reason is not None

    # -- helpers -----------------------------------------------------------------------------
    def _new_fc(self) -> FlightController:
        fc = FlightController(self.link, self.cfg.fc)
        fc.on_enter = lambda st: self._inject("FC_" + st.value)
        return fc

    def _publish_mode(self, s: McState) -> None:
        """Set the state and counters that every HEARTBEAT of the link carries from now on."""
        self.link.heartbeat_custom_mode = encode_companion_mode(s, self.missions_completed, self.missions_started)

    def _go(self, s: McState, note: str = "") -> None:
        self.state = s
        self._t_state = self.link.state.t_s
        self.history.append((self._t_state, s.value))
        self._publish_mode(s)
        self.link.heartbeat_now()
        self.link.statustext(M.MAV_SEVERITY_INFO, f"BB_{s.value}-{note}"[:50])
        self._inject(s.value)

    def _info(self, text: str, severity: int = M.MAV_SEVERITY_INFO) -> None:
        self.link.statustext(severity, text[:50])

    # -- the trigger ----------------------------------------------------------------------------
    def answer(self, msg: Any) -> None:
        """Answer one 2720 COMMAND_LONG; a fault while doing so is answered with FAILED and
        moves the vehicle to the safe state (every command gets exactly one COMMAND_ACK)."""
        acks = self.link.acks_sent
        try:
            self.on_trigger(msg)
        except Exception as exc:
            if self.link.acks_sent == acks:  # not answered yet
                try:
                    self.link.ack(msg, M.MAV_RESULT_FAILED)
                except Exception:
                    pass
            self.fault(exc, "trigger")

    def on_trigger(self, msg: Any) -> None:
        try:
            trig = validate_trigger(msg, self.cfg.limits, self.link.state.home)
        except TriggerError as err:
            self.link.ack(msg, M.MAV_RESULT_DENIED, result_param2=err.param)
            self._info(err.statustext, M.MAV_SEVERITY_WARNING)
            self.denied += 1
            return
        if trig.start:
            if self.state is not McState.READY and self._retransmission(msg, trig):
                # the ground station did not get our ACCEPTED (lost on the link) and sent the
                # same request again: it gets the same answer, and nothing starts twice
                self.link.ack(msg, M.MAV_RESULT_ACCEPTED)
                return
            if self.state is not McState.READY or self.link.state.home is None:
                self.link.ack(msg, M.MAV_RESULT_TEMPORARILY_REJECTED)
                return
            self.trigger = trig
            self._trigger_src = (msg.get_srcSystem(), msg.get_srcComponent())
            self.link.ack(msg, M.MAV_RESULT_ACCEPTED)
            self._arm_tries = 0
            self._cmd = None
            self.missions_started += 1
            self._go(McState.ARMING)
        else:
            self.link.ack(msg, M.MAV_RESULT_ACCEPTED)
            self.abort("stop trigger")

    def _retransmission(self, msg: Any, trig: MissionTrigger) -> bool:
        """A retry of the start this mission answered: MAVLink's command protocol counts a
        retry in ``confirmation`` (0 for the first transmission); same sender, same
        parameters. A fresh start (confirmation 0) while busy is a second mission."""
        try:
            retry = int(getattr(msg, "confirmation", 0)) > 0
        except (TypeError, ValueError):
            return False
        return retry and trig == self.trigger and \
            (msg.get_srcSystem(), msg.get_srcComponent()) == self._trigger_src

    def abort(self, why: str) -> None:
        s = self.state
        self.aborts += 1
        self.fc.stop()
        if s is McState.ARMING:
            self._go(McState.READY, "aborted")
        elif s is McState.TAKING_OFF:
            self._cmd = self.link.set_mode(pm.LAND)
            self._go(McState.LANDING, "aborted")
        elif s in ABORT_TO_RTL or s is McState.FAILSAFE_HOLD:
            self._cmd = self.link.set_mode(pm.RTL)
            self._go(McState.FAILSAFE_RTL if s is McState.FAILSAFE_HOLD else McState.MISSION_CANCELLING_RTL, why)
        elif s is McState.WAITING_FOR_RESET:
            if self.link.state.landed_state == 1:
                self._go(McState.READY, "reset")
            else:
                self._cmd = self.link.set_mode(pm.RTL)
                self._go(McState.MISSION_CANCELLING_RTL, "reset")

    # -- faults and the safe state -------------------------------------------------------------
    def fault(self, exc: BaseException, where: str = "") -> None:
        """An exception escaped a state machine: report it and fly the safe state.

        Nothing of the failed controller is trusted any more: the flight controller is
        replaced, pending exchanges are dropped, and the autopilot's own modes do the
        flying (AUTO.LOITER to hold, AUTO.RTL, AUTO.LAND), so the vehicle never depends on
        the code that just failed. A fault inside the safe state itself falls back to LAND."""
        self.faults += 1
        state = self.state
        name = type(exc).__name__
        self.fault_log.append((self.link.state.t_s, state.value, f"{where}: {name}: {exc}"[:200]))
        print(f"companion fault in {state.value} ({where}): {name}: {exc}", file=sys.stderr)
        traceback.print_exception(type(exc), exc, exc.__traceback__, file=sys.stderr)
        try:
            self._info(f"BB fault in {state.value}: {name}", M.MAV_SEVERITY_CRITICAL)
        except Exception:
            pass
        try:
            if state in (McState.FAILSAFE_HOLD, McState.FAILSAFE_RTL, McState.FAILSAFE_LAND) or self.faults > 20:
                self._failsafe_land("fault in failsafe")
            else:
                self.enter_failsafe(f"fault {name}")
        except Exception:
            self._failsafe_land("fault entering failsafe")

    def _failsafe_land(self, why: str) -> None:
        """The last resort of the companion: ask for AUTO.LAND, as little code as possible."""
        self.fc = self._new_fc()
        self.state = McState.FAILSAFE_LAND
        self._t_state = self.link.state.t_s
        self._fs_t_req = self._t_state
        self._publish_mode(McState.FAILSAFE_LAND)
        try:
            self.link.drop_exchanges()
            self._cmd = self.link.set_mode(pm.LAND)
            self._go(McState.FAILSAFE_LAND, why)
        except Exception:
            pass

    def enter_failsafe(self, why: str) -> None:
        """Hold (AUTO.LOITER) in the air, then RTL, then LAND; keep what the autopilot is
        already doing if that is RTL or LAND; on the ground wait for the disarm."""
        self.fc = self._new_fc()
        self.link.drop_exchanges()
        self.failsafes += 1
        st = self.link.state
        self._fs_t_req = st.t_s
        if self._on_ground():
            if not st.armed:  # back to INIT, which checks the telemetry again before READY
                self._go(McState.INIT, f"on ground after {why}"[:40])
                return
            self._cmd = self.link.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 0.0)
            self._go(McState.FAILSAFE_HOLD, f"on ground, disarming: {why}"[:40])
        elif st.mode == pm.LAND:
            self._cmd = None
            self._go(McState.FAILSAFE_LAND, why)
        elif st.mode == pm.RTL:
            self._cmd = None
            self._go(McState.FAILSAFE_RTL, why)
        else:
            self._cmd = self.link.set_mode(pm.LOITER)
            self._go(McState.FAILSAFE_HOLD, why)

    def _on_ground(self) -> bool:
        st = self.link.state
        return st.landed_state == 1 or (st.landed_state == 0 and not st.armed)

    def _failsafe_tick(self, t: float) -> None:
        st = self.link.state
        s = self.state
        c = self.cfg
        if self._on_ground() and not st.armed:
            self._go(McState.INIT, "on ground after failsafe")
            return
        if s is McState.FAILSAFE_HOLD:
            if self._on_ground():
                if t - self._fs_t_req >= c.failsafe_mode_timeout_s:  # disarm again
                    self._fs_t_req = t
                    self._cmd = self.link.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 0.0)
            elif t - self._t_state >= c.failsafe_hold_s:
                self._cmd = self.link.set_mode(pm.RTL)
                self._fs_t_req = t
                self._go(McState.FAILSAFE_RTL, f"held {c.failsafe_hold_s:g} s")
            elif st.mode != pm.LOITER and t - self._fs_t_req >= c.failsafe_mode_timeout_s:
                self._fs_t_req = t
                self._cmd = self.link.set_mode(pm.LOITER)
        elif s is McState.FAILSAFE_RTL:
            refused = self._cmd is not None and self._cmd.done and not self._cmd.accepted
            if refused or (st.mode != pm.RTL and t - self._fs_t_req >= c.failsafe_mode_timeout_s) \
                    or t - self._t_state >= c.failsafe_rtl_timeout_s:
                self._info("BB failsafe: RTL failed, landing", M.MAV_SEVERITY_CRITICAL)
                self._cmd = self.link.set_mode(pm.LAND)
                self._fs_t_req = t
                self._go(McState.FAILSAFE_LAND, "RTL failed")
        elif s is McState.FAILSAFE_LAND:
            if st.mode != pm.LAND and t - self._fs_t_req >= c.failsafe_mode_timeout_s:
                self._fs_t_req = t
                self._cmd = self.link.set_mode(pm.LAND)

    def _inject(self, where: str) -> None:
        """Fault injection (McConfig.inject_fault), once: on entering the state, or at the
        first tick in it (INIT is never entered)."""
        spec = self.cfg.inject_fault
        if spec is None or self._injected:
            return
        kind, _, target = spec.partition(":")
        if where != target:
            return
        self._injected = True
        if kind == "kill":
            self.kill_hook()
        raise InjectedFault(f"injected fault in {where}")

    # -- the loop ---------------------------------------------------------------------------------
    def tick(self) -> None:
        """One step: answer the triggers, run both state machines; any exception -> fault()."""
        inbox = list(self.link.inbox)
        self.link.inbox.clear()
        for msg in inbox:
            self.answer(msg)
        try:
            self._tick()
        except Exception as exc:
            self.fault(exc, "tick")

    def _tick(self) -> None:
        st = self.link.state
        t = st.t_s
        s = self.state
        self._inject(s.value)
        self.fc.tick()
        self._watch_obstacles(t)
        if self.restart_reason is not None and not self._told_restart and math.isfinite(st.heartbeat_wall):
            self._told_restart = True
            self._info(f"BB companion restarted: {self.restart_reason}", M.MAV_SEVERITY_CRITICAL)
        if s is McState.INIT:
            # armed / in the air is known from HEARTBEAT and EXTENDED_SYS_STATE alone: a
            # restarted companion takes over at once, without waiting for home and origin
            known = math.isfinite(st.heartbeat_wall) and st.landed_state != 0
            if known and (not self._on_ground() or st.armed):
                if self.restarted or st.mode == pm.OFFBOARD:
                    self._info("BB vehicle armed/in air at start: failsafe", M.MAV_SEVERITY_CRITICAL)
                    self.enter_failsafe("restart in air" if self.restarted else "no controller")
                elif not self._waiting_note:
                    self._waiting_note = True
                    self._info("BB waiting: vehicle armed or in air", M.MAV_SEVERITY_WARNING)
            elif known and math.isfinite(st.lat_deg) and st.origin is not None and st.home is not None:
                self._go(McState.READY)
        elif s in (McState.FAILSAFE_HOLD, McState.FAILSAFE_RTL, McState.FAILSAFE_LAND):
            self._failsafe_tick(t)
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
                self._upload_tries = 1
                self._cmd = None
                self._go(McState.CHANGING_TO_AUTO_MODE)
        elif s is McState.CHANGING_TO_AUTO_MODE:
            if self.link.upload_result not in (None, M.MAV_MISSION_ACCEPTED):
                # a duplicated item can draw an error ack that overtakes the acceptance on a
                # lossy link: upload again, a bounded number of times
                if self._upload_tries < MAX_UPLOAD_TRIES:
                    assert self.trigger is not None
                    tr = self.trigger
                    self._upload_tries += 1
                    self.link.upload_waypoints([(tr.ortho_lat_deg, tr.ortho_lon_deg, tr.ortho_alt_amsl_m)])
                else:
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
            else:
                self._insist_mode(t, pm.LAND if s is McState.LANDING else pm.RTL)

    def _insist_mode(self, t: float, mode: pm.Px4Mode) -> None:
        """Ask for ``mode`` again while the vehicle is still where the companion left it.

        The request is a COMMAND_LONG with bounded retries; when all of them are lost, the
        vehicle stays in OFFBOARD with no setpoints, and the offboard-loss failsafe holds it in
        the air (AUTO.LOITER) for good. Only those two modes are overridden: any other mode is
        the autopilot's or the pilot's choice (a manual mode, or RTL/LAND already)."""
        st = self.link.state
        if st.mode not in (pm.OFFBOARD, pm.LOITER) or st.landed_state == 1:
            return
        if (self._cmd is not None and not self._cmd.done) or \
                t - max(self._t_state, self._mode_t_req) < self.cfg.failsafe_mode_timeout_s:
            return
        self._mode_t_req = t
        self.mode_rerequests += 1
        self._info(f"BB still {st.mode.name}: {mode.name} again", M.MAV_SEVERITY_WARNING)
        self._cmd = self.link.set_mode(mode)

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
        if len(body) == 0:
            # only the two transit points: nothing to scan (and no lane end to return from)
            self._refused("trajectory failed: no lane points")
            return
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
                "denied": self.denied, "faults": self.faults, "failsafes": self.failsafes,
                "mode_rerequests": self.mode_rerequests,
                "fault_log": self.fault_log, "restarted": self.restart_reason, "history": self.history}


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


#: wall s the companion keeps heartbeating after its last mission (run_companion's
#: stop_after_missions) before it exits
FINAL_LINGER_S = 2.5


def run_companion(url: str, cfg: McConfig | None = None, max_wall_s: float | None = None,
                  signing_key: bytes | None = None, stop_after_missions: int | None = None,
                  stop: Any = None, restarted: str | None = None, lockstep: bool = False) -> dict[str, Any]:
    """Run the companion until max_wall_s, stop_after_missions completed missions or ``stop``
    (a threading.Event) is set; returns status().

    ``lockstep``: one controller step per step request of a lockstep autopilot (TIMESYNC, see
    bambi_fw.sitl.pacing.LockstepPacer), answered after the step's setpoints and commands are
    sent, so the autopilot applies them before its next tick whatever the machine's load.

    ``restarted``: why the previous companion process ended (set by the supervisor); this one
    then takes over a vehicle it finds armed or in the air (failsafe) and tells the ground
    station. An exception in the link or in a state machine never ends the loop: it moves
    the vehicle to the safe state and the companion goes on heartbeating and answering."""
    link = VehicleLink(url, signing_key=signing_key)
    mc = MissionController(link, cfg)
    mc.restart_reason = restarted
    if restarted is not None:
        mc.missions_started = RESTARTED_STARTS
    t0 = time.monotonic()
    last_t = -1.0
    last_step: int | None = None
    done_wall = math.inf  # when stop_after_missions was reached
    try:
        while (max_wall_s is None or time.monotonic() - t0 < max_wall_s) and not (stop is not None and stop.is_set()):
            try:
                link.poll(0.01)
            except Exception as exc:  # e.g. a reply that cannot be packed
                mc.fault(exc, "link")
                continue
            if lockstep:
                if link.step_request is not None:
                    if link.step_request != last_step or link.inbox:
                        last_step = link.step_request
                        mc.tick()
                    link.answer_step()
            elif link.state.t_s != last_t:  # one tick per autopilot time step
                last_t = link.state.t_s
                mc.tick()
            elif link.inbox:
                mc.tick()
            if stop_after_missions is not None and mc.missions_completed >= stop_after_missions:
                # stay FINAL_LINGER_S longer: the ground station learns the end from our READY
                # HEARTBEAT or STATUSTEXT, and on a lossy link one of each may be lost
                done_wall = min(done_wall, time.monotonic())
                if time.monotonic() - done_wall >= FINAL_LINGER_S:
                    break
    finally:
        link.close()
    return mc.status()
