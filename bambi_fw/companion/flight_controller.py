"""Flight controller FSM (thesis table 2.2, seed-code.md §4.1) with the original's bugs fixed.

States: READY, PUBLISHING_FIRST_POINTS, WAITING_FOR_MODE_CHANGE, FLYING, HOVERING,
REACHED_HOME, FAILED. Fixes against the original:

* setpoint 0 is sent (FLYING starts at index 0);
* OFFBOARD requests are bounded (``max_offboard_tries``);
* progress check: the trajectory clock pauses while the vehicle is more than
  ``max_lag_m`` behind the setpoint (along the track; see lag_m()), and resumes once it is
  within ``resume_lag_m``;
* HOVERING is implemented: hover() holds the current position, resume() continues;
* OFFBOARD loss (the autopilot left OFFBOARD, e.g. its failsafe) -> HOVERING with bounded
  re-requests of OFFBOARD, then FAILED;
* stop() resets from every state (READY), so an aborted mission never blocks the next one;
* one thread: the owner calls tick() and the commands, so there is no state race.

All times are autopilot time (s); setpoints are NED about GPS_GLOBAL_ORIGIN, yaw NED.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from bambi_fw.companion.vehicle import VehicleLink
from bambi_fw.mavlink import px4_modes as pm
from bambi_fw.trajectory import Trajectory

#: position + velocity + acceleration feed-forward + yaw (yaw rate ignored)
TYPE_MASK_PVA_YAW = 2048
#: position + yaw
TYPE_MASK_POS_YAW = 2552


class FcState(enum.Enum):
    READY = "READY"
    PUBLISHING_FIRST_POINTS = "PUBLISHING_FIRST_POINTS"
    WAITING_FOR_MODE_CHANGE = "WAITING_FOR_MODE_CHANGE"
    FLYING = "FLYING"
    HOVERING = "HOVERING"
    REACHED_HOME = "REACHED_HOME"
    FAILED = "FAILED"


@dataclass(frozen=True)
class FcConfig:
    """Timings and limits (autopilot time, s; distances m)."""

    first_points_s: float = 2.0       #: stream the start setpoint this long before OFFBOARD
    mode_change_timeout_s: float = 2.0
    max_offboard_tries: int = 5
    max_lag_m: float = 3.0
    resume_lag_m: float = 1.0
    max_pause_s: float = 15.0         #: paused longer than this in one go -> FAILED (no progress)
    max_offset_m: float = 10.0        #: beyond this distance from the setpoint, any offset is lag


class FlightController:
    """Streams a trajectory in OFFBOARD. tick() once per received autopilot time step."""

    def __init__(self, link: VehicleLink, cfg: FcConfig | None = None) -> None:
        self.link = link
        self.cfg = cfg or FcConfig()
        self.state = FcState.READY
        self.traj: Trajectory | None = None
        self.index = 0
        self.tau_s = 0.0
        self._t_state = 0.0
        self._t_last = math.nan
        self._tries = 0
        self._hover_ned: np.ndarray | None = None
        self._hover_yaw = 0.0
        self._resume_after_hover = False
        self.sent = 0
        self.offboard_losses = 0
        self.offboard_requests = 0  #: OFFBOARD mode requests, all flights
        self.paused_s = 0.0
        self.events: list[tuple[float, str]] = []
        #: called with the new state after every transition (the owner's fault injection)
        self.on_enter: Any = None

    # -- commands ------------------------------------------------------------------------------
    def start(self, traj: Trajectory) -> bool:
        if self.state is not FcState.READY:
            return False
        self.traj = traj
        self.index = 0
        self.tau_s = 0.0
        self._tries = 0
        self.sent = 0
        # a flight stopped during a pause must not hand its pause clock to the next one
        self._paused_now = False
        self._pause_start = 0.0
        self._go(FcState.PUBLISHING_FIRST_POINTS)
        return True

    def stop(self) -> None:
        """Back to READY from any state (clean reset)."""
        self.traj = None
        self._go(FcState.READY)

    def hover(self) -> None:
        if self.state in (FcState.FLYING, FcState.REACHED_HOME):
            self._hover_here(resume=False)

    def resume(self) -> None:
        if self.state is FcState.HOVERING and self.link.state.mode == pm.OFFBOARD:
            self._go(FcState.FLYING)

    # -- internals --------------------------------------------------------------------------------
    def _go(self, s: FcState) -> None:
        self.state = s
        self._t_state = self.link.state.t_s
        self.events.append((self._t_state, s.value))
        if self.on_enter is not None:
            self.on_enter(s)

    def _hover_here(self, resume: bool) -> None:
        st = self.link.state
        self._hover_ned = st.pos_ned.copy()
        self._hover_yaw = st.yaw_rad
        self._resume_after_hover = resume
        self._tries = 0
        self._go(FcState.HOVERING)

    def _send_k(self, k: int) -> None:
        tr = self.traj
        assert tr is not None
        self.link.send_setpoint(TYPE_MASK_PVA_YAW, tr.pos_ned[k], tr.vel_ned[k], tr.acc_ff_ned[k],
                                float(tr.yaw_rad[k]))
        self.sent += 1

    def _send_start(self) -> None:
        """The start setpoint: the trajectory's first sample at rest (v = a = 0)."""
        tr = self.traj
        assert tr is not None
        self.link.send_setpoint(TYPE_MASK_POS_YAW, tr.pos_ned[0], (0, 0, 0), (0, 0, 0), float(tr.yaw_rad[0]))

    def tick(self) -> None:
        st = self.link.state
        t = st.t_s
        dt = 0.0 if math.isnan(self._t_last) else max(0.0, t - self._t_last)
        self._t_last = t
        s = self.state
        if s in (FcState.READY, FcState.FAILED) or self.traj is None:
            return
        in_offboard = st.mode == pm.OFFBOARD
        if s is FcState.PUBLISHING_FIRST_POINTS:
            self._send_start()
            if t - self._t_state >= self.cfg.first_points_s:
                self._request_offboard()
        elif s is FcState.WAITING_FOR_MODE_CHANGE:
            self._send_start()
            if in_offboard:
                self._go(FcState.FLYING)
                self._send_k(0)
            elif t - self._t_state >= self.cfg.mode_change_timeout_s:
                self._request_offboard()
        elif s is FcState.FLYING:
            if not in_offboard:
                self.offboard_losses += 1
                self._hover_here(resume=True)
                self._hover_tick(t)
                return
            self._fly(dt)
        elif s is FcState.HOVERING:
            self._hover_tick(t)
        elif s is FcState.REACHED_HOME:
            self._send_k(len(self.traj) - 1)

    def _request_offboard(self) -> None:
        if self._tries >= self.cfg.max_offboard_tries:
            self._go(FcState.FAILED)
            return
        self._tries += 1
        self.offboard_requests += 1
        self.link.set_mode(pm.OFFBOARD)
        self._go(FcState.WAITING_FOR_MODE_CHANGE)

    def _hover_tick(self, t: float) -> None:
        assert self._hover_ned is not None
        self.link.send_setpoint(TYPE_MASK_POS_YAW, self._hover_ned, (0, 0, 0), (0, 0, 0), self._hover_yaw)
        if not self._resume_after_hover:
            return
        if self.link.state.mode == pm.OFFBOARD:
            self._go(FcState.FLYING)
        elif t - self._t_state >= self.cfg.mode_change_timeout_s:
            if self._tries >= self.cfg.max_offboard_tries:
                self._go(FcState.FAILED)
                return
            self._tries += 1
            self.offboard_requests += 1
            self._t_state = t
            self.link.set_mode(pm.OFFBOARD)

    def _fly(self, dt: float) -> None:
        tr = self.traj
        assert tr is not None
        lag = self.lag_m()
        if lag > self.cfg.max_lag_m or (self._paused_now and lag > self.cfg.resume_lag_m):
            if not self._paused_now:
                self._pause_start = self.link.state.t_s
            self._paused_now = True
            self.paused_s += dt
            if self.link.state.t_s - self._pause_start > self.cfg.max_pause_s:
                self._go(FcState.FAILED)
                return
        else:
            self._paused_now = False
            self.tau_s += dt
        k = min(len(tr) - 1, int(math.floor(self.tau_s * tr.rate_hz + 1e-9)))
        self.index = max(self.index, k)
        self._send_k(self.index)
        if self.index >= len(tr) - 1:
            self._go(FcState.REACHED_HOME)

    _paused_now = False
    _pause_start = 0.0

    def lag_m(self) -> float:
        """How far the vehicle is behind the current setpoint, m: the along-track part of
        (setpoint - position) where the trajectory moves (> 0.3 m/s), else the 3-D distance.
        A sideways offset, e.g. the avoidance pushing the vehicle away from a wall, is not
        lag: pausing the clock there would hold the setpoint at the wall, and the vehicle in
        the balance of the position controller against the module. An offset beyond
        max_offset_m counts as lag whatever its direction."""
        tr = self.traj
        assert tr is not None
        d = tr.pos_ned[self.index] - self.link.state.pos_ned
        dist = float(np.linalg.norm(d))
        v = np.asarray(tr.vel_ned[self.index], float)
        speed = float(np.linalg.norm(v))
        if speed < 0.3 or dist > self.cfg.max_offset_m:
            return dist
        return float(np.dot(d, v / speed))

    def status(self) -> dict[str, Any]:
        n = len(self.traj) if self.traj is not None else 0
        return {"state": self.state.value, "index": self.index, "n": n, "sent": self.sent,
                "offboard_losses": self.offboard_losses, "offboard_requests": self.offboard_requests,
                "paused_s": self.paused_s}
