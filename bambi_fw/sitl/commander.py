"""The PX4-like commander and the AUTO modes: arming, mode switches, failsafe, auto-disarm,
and the setpoint each mode flies (take-off, hold, land, RTL; the mission's items are in
:mod:`bambi_fw.sitl.mission`, OFFBOARD's stream in :mod:`bambi_fw.sitl.offboard`).

PX4's rules kept here (Commander.cpp, mode_requirements.cpp, navigator's takeoff.cpp):
- a mode can be selected on the ground, armed or not; arming is refused (TEMPORARILY_REJECTED)
  in AUTO.LAND and AUTO.RTL, in AUTO.MISSION without a mission and in OFFBOARD without a
  stream, and that is what SYS_STATUS's PREARM_CHECK bit reports;
- armed on the ground, AUTO.TAKEOFF and AUTO.MISSION take off (the mission climbs to its first
  item, or MIS_TAKEOFF_ALT); MISSION_START also arms, as PX4's does;
- take-off altitude: NAV_TAKEOFF param7 is AMSL; NaN means current altitude + MIS_TAKEOFF_ALT;
  a target below the vehicle is raised to its altitude ("Already higher than takeoff altitude");
- disarming in the air needs the force code 21196 (the vehicle then drops).
Frames: NED about home (m); altitudes AMSL where named so.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from bambi_fw.mavlink import px4_modes as pm
from bambi_fw.sim import ExitStatus, Setpoint
from bambi_fw.sitl.config import Landed
from bambi_fw.sitl.motion import StraightMove

if TYPE_CHECKING:
    from bambi_fw.sitl.core import Sitl

#: highest altitude above home any command or mission item may ask for, m (PX4's geofence
#: GF_MAX_VER_DIST is off by default; this SITL always bounds the altitude)
MAX_ALT_AGL_M = 500.0
#: a take-off that would climb less than this is complete at once (PX4 stays landed), m
MIN_TAKEOFF_CLIMB_M = 0.5


class Commander:
    """Arming state, flight mode, landed state and the active mode's motion."""

    def __init__(self, sitl: "Sitl") -> None:
        self.s = sitl
        self.armed = False
        self.mode = pm.LOITER
        self.landed = Landed.ON_GROUND
        self.failsafe = False
        self.crashed = False
        self.hold_ned: np.ndarray | None = None
        self.hold_yaw = 0.0
        self.goto: StraightMove | None = None
        self.phase = ""
        self.t_land = math.nan
        self.t_armed = math.nan
        self.takeoff_amsl_m = math.nan  #: target of the pending/active take-off, m AMSL
        self.cruise_m_s = math.nan      #: DO_CHANGE_SPEED override of MPC_XY_CRUISE (NaN: none)

    # -- state queries ---------------------------------------------------------------------------
    def can_run(self, mode: pm.Px4Mode) -> bool:
        """PX4's mode requirements that this SITL can miss: a mission, an offboard stream."""
        s = self.s
        if mode == pm.MISSION:
            return bool(s.mission.items)
        if mode == pm.OFFBOARD:
            return s.offboard.alive() and s.offboard.setpoint is not None
        return mode in pm.MODES.values()

    def prearm_ok(self) -> bool:
        """Arming would be accepted now (SYS_STATUS PREARM_CHECK, HEARTBEAT STANDBY)."""
        return (not self.crashed and self.mode not in (pm.LAND, pm.RTL) and self.can_run(self.mode))

    def cruise_speed(self) -> float:
        p = self.s.p
        v = self.cruise_m_s if math.isfinite(self.cruise_m_s) else p.MPC_XY_CRUISE
        return float(min(v, p.MPC_XY_VEL_MAX)) if p.MPC_XY_VEL_MAX > 0 else float(v)

    def altitude_amsl(self) -> float:
        pos, _, _ = self.s.airframe.pose()
        return float(self.s.cfg.home[2] - pos[2])

    # -- every tick ------------------------------------------------------------------------------
    def update(self, dt: float) -> None:
        """Auto-disarm, OFFBOARD take-off from the ground, and the offboard-loss failsafe."""
        s, p = self.s, self.s.p
        M = s.M
        if self.armed and self.landed is Landed.ON_GROUND and not s.airframe.airborne:
            if math.isfinite(self.t_land) and p.COM_DISARM_LAND > 0 and s.t_s - self.t_land >= p.COM_DISARM_LAND:
                self.disarm("auto-disarm after landing")
            elif (not math.isfinite(self.t_land) and math.isfinite(self.t_armed) and p.COM_DISARM_PRFLT > 0
                  and s.t_s - self.t_armed >= p.COM_DISARM_PRFLT):
                self.disarm("auto-disarm: no take-off")
            elif self.mode == pm.OFFBOARD and s.offboard.alive() and s.offboard.wants_up():
                self.spawn()
        if self.mode == pm.OFFBOARD and not s.offboard.alive() and s.airframe.airborne:
            # COM_OBL_RC_ACT as PX4 without RC: the manual modes (0-2) fall back to Return, as
            # observed on PX4 SITL; state first, then counter and text (other threads read them)
            act = int(p.COM_OBL_RC_ACT)
            target, what = {4: (pm.LAND, "landing"), 5: (pm.LOITER, "holding")}.get(act, (pm.RTL, "returning"))
            self.enter(target)
            self.failsafe = True
            s.stats.offboard_failsafes += 1
            s.statustext(M.MAV_SEVERITY_CRITICAL,
                         f"Failsafe activated: offboard signal lost > COM_OF_LOSS_T "
                         f"{p.COM_OF_LOSS_T:g} s, {what}")

    def after_step(self, ex: ExitStatus) -> None:
        """React to the simulator's exit status and detect the landing."""
        s = self.s
        M = s.M
        sim = s.airframe.sim
        st = s.airframe.state() if sim is not None else None
        if ex is ExitStatus.COLLISION:
            self.crashed = True
            s.statustext(M.MAV_SEVERITY_CRITICAL, "collision: vehicle hit an obstacle")
            s.stats.exit = "COLLISION"
            self.touchdown()
            self.armed = False
            return
        if ex is not ExitStatus.RUNNING:
            if ex is ExitStatus.GROUND:
                s.statustext(M.MAV_SEVERITY_CRITICAL, "ground contact outside landing")
            else:
                s.statustext(M.MAV_SEVERITY_CRITICAL, f"simulation ended: {ex.name}")
            s.stats.exit = ex.name
            self.touchdown()
            self.armed = False
            return
        if st is not None and self.landing_active() and st.pos_ned_m[2] > -0.15 and st.vel_ned_m_s[2] > 0.1:
            self.touchdown()
            s.statustext(M.MAV_SEVERITY_INFO, "Landing detected")
            if self.mode == pm.MISSION:
                s.mission.landed()

    # -- ground / air transitions ----------------------------------------------------------------
    def touchdown(self) -> None:
        self.s.airframe.touchdown()
        self.landed = Landed.ON_GROUND
        self.t_land = self.s.t_s
        self.goto = None

    def spawn(self) -> None:
        self.s.airframe.spawn(self.s.t_s)
        self.s.lidar.reset()
        self.landed = Landed.TAKEOFF
        self.t_land = math.nan

    def landing_active(self) -> bool:
        return (self.mode == pm.LAND or (self.mode == pm.RTL and self.phase == "land")
                or (self.mode == pm.MISSION and self.phase == "land"))

    # -- arming ----------------------------------------------------------------------------------
    def disarm(self, why: str) -> None:
        self.armed = False
        self.t_armed = math.nan
        self.s.statustext(self.s.M.MAV_SEVERITY_INFO, f"Disarmed: {why}")

    def arm(self, arm: bool, force: bool) -> int:
        """MAV_CMD_COMPONENT_ARM_DISARM (param1 already checked to be 0 or 1); the MAV_RESULT."""
        s = self.s
        M = s.M
        if arm:
            if self.armed:
                return int(M.MAV_RESULT_ACCEPTED)
            if self.crashed:
                s.statustext(M.MAV_SEVERITY_CRITICAL, "Arming denied: vehicle crashed")
                return int(M.MAV_RESULT_TEMPORARILY_REJECTED)
            if not self.prearm_ok():
                s.statustext(M.MAV_SEVERITY_CRITICAL, f"Arming denied: not possible in {self.mode.name}")
                return int(M.MAV_RESULT_TEMPORARILY_REJECTED)
            self.armed = True
            self.t_armed = s.t_s
            self.t_land = math.nan
            s.statustext(M.MAV_SEVERITY_INFO, "Armed by external command")
            self._start_if_armed()
            return int(M.MAV_RESULT_ACCEPTED)
        if s.airframe.airborne and not force:
            s.statustext(M.MAV_SEVERITY_CRITICAL, "Disarming denied: not landed")
            return int(M.MAV_RESULT_TEMPORARILY_REJECTED)
        if s.airframe.airborne:
            s.statustext(M.MAV_SEVERITY_CRITICAL, "Forced disarm in the air: vehicle dropped")
            self.touchdown()
        if self.armed:
            self.disarm("external command")
        return int(M.MAV_RESULT_ACCEPTED)

    def _start_if_armed(self) -> None:
        """Armed on the ground in a mode that flies: start it (PX4 takes off in TAKEOFF/MISSION)."""
        if not self.armed or self.s.airframe.airborne:
            return
        if self.mode == pm.TAKEOFF:
            self.enter(pm.TAKEOFF, alt_amsl_m=self.takeoff_amsl_m)
        elif self.mode == pm.MISSION:
            self.enter(pm.MISSION)

    # -- modes -----------------------------------------------------------------------------------
    def set_mode(self, mode: pm.Px4Mode, **kw: float) -> int:
        """A mode request (DO_SET_MODE, SET_MODE, NAV_LAND, ...); returns the MAV_RESULT."""
        s = self.s
        A = s.M
        if mode == pm.OFFBOARD and not self.can_run(mode):
            s.stats.offboard_refused += 1
            s.statustext(A.MAV_SEVERITY_WARNING, "Switching to Offboard is currently not available: "
                                                 "no setpoint stream")
            return int(A.MAV_RESULT_TEMPORARILY_REJECTED)
        if mode == pm.MISSION and not self.can_run(mode):
            s.statustext(A.MAV_SEVERITY_WARNING, "Mission rejected: no mission uploaded")
            return int(A.MAV_RESULT_TEMPORARILY_REJECTED)
        if mode not in pm.MODES.values() or mode in (pm.POSCTL, pm.READY):
            s.statustext(A.MAV_SEVERITY_WARNING, f"Switching to {mode.name} is not supported")
            return int(A.MAV_RESULT_TEMPORARILY_REJECTED)
        if mode == self.mode and mode != pm.TAKEOFF and not kw:
            return int(A.MAV_RESULT_ACCEPTED)
        if mode == pm.MISSION and self.mode != pm.MISSION:
            s.mission.resume_index()
        self.failsafe = False
        self.enter(mode, **kw)
        return int(A.MAV_RESULT_ACCEPTED)

    def enter(self, mode: pm.Px4Mode, **kw: float) -> None:
        s = self.s
        M = s.M
        p = s.p
        airborne = s.airframe.airborne
        pos, _, yaw = s.airframe.pose()
        self.mode = mode
        self.goto = None
        self.phase = ""
        self.hold_ned, self.hold_yaw = pos.copy(), yaw
        if mode == pm.TAKEOFF:
            self.takeoff_amsl_m = kw.get("alt_amsl_m", math.nan)
            if self.armed:
                self._begin_takeoff(self.takeoff_amsl_m)
        elif mode == pm.RTL:
            if not airborne:
                return
            self.phase = "climb"
            alt = max(-pos[2], p.RTL_RETURN_ALT)
            self.goto = StraightMove(pos, np.array([pos[0], pos[1], -alt]), p.MPC_Z_V_AUTO_UP, 1.0)
            s.statustext(M.MAV_SEVERITY_INFO, "RTL: climbing to return altitude")
        elif mode == pm.LAND:
            if airborne:
                self.landed = Landed.LANDING
            s.statustext(M.MAV_SEVERITY_INFO, "Landing at current position")
        elif mode == pm.LOITER:
            tgt = kw.get("hold_ned")
            if tgt is not None and airborne:
                self.goto = StraightMove(pos, np.asarray(tgt, float), self.cruise_speed(), p.MPC_ACC_HOR)
                self.hold_ned = np.asarray(tgt, float)
            elif airborne:
                self._brake_to_stop_point(pos, s.airframe.pose()[1])
        elif mode == pm.MISSION:
            if airborne or self.armed:
                s.mission.start()

    def _brake_to_stop_point(self, pos_ned: np.ndarray, vel_ned: np.ndarray) -> None:
        """A hold entered at speed settles where PX4's navigator places it
        (Navigator::preproject_stop_point): ahead along the course by the braking distance
        v (v / (2 MPC_ACC_HOR) + 0.6 MPC_JERK_AUTO / MPC_JERK_AUTO), reached on a braking
        profile, so the vehicle stops instead of overshooting its entry point and flying back."""
        p = self.s.p
        v_ne = np.asarray(vel_ned[:2], dtype=float)
        speed = float(np.hypot(*v_ne))
        if speed < 0.1:
            return
        accel_delay_s = 0.6 * p.MPC_JERK_AUTO / p.MPC_JERK_AUTO
        dist_m = speed * (speed / (2.0 * p.MPC_ACC_HOR) + accel_delay_s)
        goal = pos_ned.copy()
        goal[:2] += v_ne / speed * dist_m
        self.goto = StraightMove(pos_ned, goal, speed, p.MPC_ACC_HOR)
        self.goto.sd = speed
        self.hold_ned = goal

    def _begin_takeoff(self, alt_amsl_m: float) -> None:
        """PX4's take-off target (navigator takeoff.cpp) and the climb to it."""
        s = self.s
        M = s.M
        cur = self.altitude_amsl()
        if math.isfinite(alt_amsl_m):
            target = alt_amsl_m
        else:
            target = cur + s.p.MIS_TAKEOFF_ALT
            s.statustext(M.MAV_SEVERITY_INFO, f"Using default takeoff altitude: {s.p.MIS_TAKEOFF_ALT:.1f} m")
        if target < cur:
            target = cur
            s.statustext(M.MAV_SEVERITY_CRITICAL, "Already higher than takeoff altitude")
        self.takeoff_amsl_m = target
        pos, _, _ = s.airframe.pose()
        goal = np.array([pos[0], pos[1], s.cfg.home[2] - target])
        if not s.airframe.airborne:
            if target - cur < MIN_TAKEOFF_CLIMB_M:
                s.statustext(M.MAV_SEVERITY_INFO, "Takeoff complete, holding (no climb needed)")
                self.mode = pm.LOITER
                return
            self.spawn()
            pos, _, _ = s.airframe.pose()
        self.goto = StraightMove(pos, goal, s.p.MPC_TKO_SPEED, 1.0)
        s.statustext(M.MAV_SEVERITY_INFO, f"Takeoff to {target - s.cfg.home[2]:.1f} m above home")

    # -- the setpoint of the active mode ---------------------------------------------------------
    def setpoint(self, dt: float) -> Setpoint:
        s = self.s
        M = s.M
        p = s.p
        pos, vel, yaw = s.airframe.pose()
        hold = self.hold_ned if self.hold_ned is not None else pos
        if self.mode == pm.OFFBOARD and s.offboard.setpoint is not None:
            if self.landed is Landed.TAKEOFF and -pos[2] > 0.5:
                self.landed = Landed.IN_AIR
            return s.offboard.setpoint
        if self.mode == pm.TAKEOFF and self.goto is not None:
            sp_p, sp_v = self.goto.update(dt)
            if self.goto.done and abs(pos[2] - self.goto.goal[2]) < 0.3:
                goal = self.goto.goal.copy()
                self.landed = Landed.IN_AIR
                s.statustext(M.MAV_SEVERITY_INFO, "Takeoff complete, holding")
                self.enter(pm.LOITER)
                self.hold_ned = goal
            return Setpoint(pos_ned_m=tuple(sp_p), vel_ned_m_s=tuple(sp_v), yaw_rad=self.hold_yaw)
        if self.landing_active():
            self.landed = Landed.LANDING
            return Setpoint(pos_ned_m=(hold[0], hold[1], math.nan),
                            vel_ned_m_s=(math.nan, math.nan, p.MPC_LAND_SPEED), yaw_rad=self.hold_yaw)
        if self.mode == pm.RTL and self.goto is not None:
            sp_p, sp_v = self.goto.update(dt)
            if self.goto.done:
                if self.phase == "climb":
                    self.phase = "return"
                    self.goto = StraightMove(sp_p, np.array([0.0, 0.0, sp_p[2]]), self.cruise_speed(), p.MPC_ACC_HOR)
                elif self.phase == "return":
                    self.phase = "land"
                    self.hold_ned = np.array([0.0, 0.0, sp_p[2]])
                    s.statustext(M.MAV_SEVERITY_INFO, "RTL: landing at home")
            return Setpoint(pos_ned_m=tuple(sp_p), vel_ned_m_s=tuple(sp_v), yaw_rad=self.hold_yaw)
        if self.mode == pm.MISSION:
            sp = s.mission.setpoint(dt, pos)
            if sp is not None:
                return sp
            hold = self.hold_ned if self.hold_ned is not None else pos
        if self.mode == pm.LOITER and self.goto is not None:
            sp_p, sp_v = self.goto.update(dt)
            return Setpoint(pos_ned_m=tuple(sp_p), vel_ned_m_s=tuple(sp_v), yaw_rad=self.hold_yaw)
        if self.landed is Landed.TAKEOFF and -pos[2] > 0.5:
            self.landed = Landed.IN_AIR
        return Setpoint(pos_ned_m=tuple(hold), yaw_rad=self.hold_yaw)
