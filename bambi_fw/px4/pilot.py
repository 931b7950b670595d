"""A small pymavlink offboard pilot for PX4 SITL: arm, OFFBOARD position setpoints, telemetry.

Setpoints are streamed from a thread at ``rate_hz`` wall (PX4's COM_OF_LOSS_T failsafe fires if
the stream stops); telemetry (LOCAL_POSITION_NED, HEARTBEAT) is read in the same thread, so
the caller just sets targets and waits on conditions.
"""

from __future__ import annotations

import math
import os
import threading
import time
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from bambi_fw.mavlink.px4_modes import MainMode

os.environ.setdefault("MAVLINK20", "1")

#: SET_POSITION_TARGET_LOCAL_NED type_mask: position + yaw only
POS_YAW_MASK = 0b0000_1001_1111_1000


class PilotError(RuntimeError):
    """PX4 refused or did not do what the pilot asked (the message says what and PX4's last text)."""


@dataclass
class Telemetry:
    t_boot_s: float = math.nan
    pos_ned: np.ndarray = field(default_factory=lambda: np.full(3, math.nan))
    vel_ned: np.ndarray = field(default_factory=lambda: np.full(3, math.nan))
    armed: bool = False
    main_mode: int = -1
    sub_mode: int = -1


class OffboardPilot:
    def __init__(self, url: str, rate_hz: float = 20.0) -> None:
        from pymavlink import mavutil

        self.m = mavutil.mavlink_connection(url, source_system=246, source_component=191, dialect="common")
        self.mavutil = mavutil
        self.rate_hz = rate_hz
        self.tel = Telemetry()
        self.texts: list[str] = []
        self.track: list[tuple[float, float, float, float]] = []  # t_boot_s, n, e, d
        self._target: tuple[float, float, float, float] | None = None
        self._lock = threading.Lock()
        self._stop = False
        self._acks: dict[int, int] = {}
        hb = self.m.wait_heartbeat(timeout=30)
        if hb is None:
            raise PilotError(f"no HEARTBEAT from PX4 on {url}")
        self.m.mav.command_long_send(1, 1, mavutil.mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, 0, 32, 20000, 0, 0, 0, 0, 0)
        self._thread = threading.Thread(target=self._loop, daemon=True)
        self._thread.start()

    def _loop(self) -> None:
        period = 1.0 / self.rate_hz
        next_send = time.monotonic()
        while not self._stop:
            msg = self.m.recv_match(blocking=True, timeout=0.01)
            while msg is not None:
                self._on(msg)
                msg = self.m.recv_match(blocking=False)
            now = time.monotonic()
            if now >= next_send:
                next_send = now + period
                with self._lock:
                    tgt = self._target
                if tgt is not None:
                    n, e, d, yaw = tgt
                    self.m.mav.set_position_target_local_ned_send(
                        0, 1, 1, self.mavutil.mavlink.MAV_FRAME_LOCAL_NED, POS_YAW_MASK,
                        n, e, d, 0, 0, 0, 0, 0, 0, yaw, 0)
                self.m.mav.heartbeat_send(self.mavutil.mavlink.MAV_TYPE_ONBOARD_CONTROLLER,
                                          self.mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)

    def _on(self, msg: Any) -> None:
        t = msg.get_type()
        if t == "LOCAL_POSITION_NED":
            self.tel.t_boot_s = msg.time_boot_ms * 1e-3
            self.tel.pos_ned = np.array([msg.x, msg.y, msg.z])
            self.tel.vel_ned = np.array([msg.vx, msg.vy, msg.vz])
            self.track.append((self.tel.t_boot_s, msg.x, msg.y, msg.z))
        elif t == "HEARTBEAT" and msg.get_srcComponent() == 1 and msg.autopilot == 12:
            self.tel.armed = bool(msg.base_mode & 128)
            self.tel.main_mode = (msg.custom_mode >> 16) & 0xFF
            self.tel.sub_mode = (msg.custom_mode >> 24) & 0xFF
        elif t == "STATUSTEXT":
            self.texts.append(msg.text)
        elif t == "COMMAND_ACK":
            self._acks[int(msg.command)] = int(msg.result)

    def close(self) -> None:
        self._stop = True
        self._thread.join(timeout=2)
        self.m.close()

    # -- commands ---------------------------------------------------------------------------
    def set_target(self, n: float, e: float, d: float, yaw: float) -> None:
        with self._lock:
            self._target = (n, e, d, yaw)

    def command(self, cmd: int, *params: float, timeout_s: float = 3.0, tries: int = 5) -> int:
        p = list(params) + [0.0] * (7 - len(params))
        for _ in range(tries):
            self._acks.pop(cmd, None)
            self.m.mav.command_long_send(1, 1, cmd, 0, *p)
            t_end = time.monotonic() + timeout_s
            while time.monotonic() < t_end:
                if cmd in self._acks:
                    r = self._acks[cmd]
                    if r == 0:
                        return r
                    break
                time.sleep(0.02)
            time.sleep(0.5)
        return self._acks.get(cmd, -1)

    def wait(self, cond: Callable[[Telemetry], bool], timeout_s: float, what: str) -> None:
        t_end = time.monotonic() + timeout_s
        while time.monotonic() < t_end:
            if cond(self.tel):
                return
            time.sleep(0.02)
        raise PilotError(f"timed out waiting for {what}; PX4 said: {self.texts[-5:]}")

    def offboard_takeoff(self, alt_m: float, yaw_rad: float = 0.0, timeout_s: float = 60.0) -> None:
        """Stream a hold-here setpoint, switch to OFFBOARD, arm, climb to alt_m (AGL about the origin)."""
        M = self.mavutil.mavlink
        self.wait(lambda t: np.isfinite(t.pos_ned).all(), 30, "LOCAL_POSITION_NED")
        p = self.tel.pos_ned
        self.set_target(float(p[0]), float(p[1]), -alt_m, yaw_rad)
        time.sleep(0.5)
        t_end = time.monotonic() + timeout_s
        while time.monotonic() < t_end:  # PX4 refuses until its estimator has converged
            if self.command(M.MAV_CMD_DO_SET_MODE, 1, MainMode.OFFBOARD, tries=1) == 0 and \
                    self.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1, tries=1) == 0:
                break
            time.sleep(1.0)
        self.wait(lambda t: t.armed and t.main_mode == MainMode.OFFBOARD, 10, "armed in OFFBOARD")
        self.wait(lambda t: abs(t.pos_ned[2] + alt_m) < 0.3, timeout_s, f"climb to {alt_m} m")

    def fly_to(self, n: float, e: float, d: float, yaw: float, tol_m: float, timeout_s: float,
               slow_m_s: float = 0.3) -> None:
        self.set_target(n, e, d, yaw)
        self.wait(lambda t: float(np.linalg.norm(t.pos_ned - [n, e, d])) < tol_m
                  and float(np.linalg.norm(t.vel_ned)) < slow_m_s, timeout_s, f"reach ({n:.1f}, {e:.1f}, {d:.1f})")
