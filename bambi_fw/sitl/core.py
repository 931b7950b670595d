"""The simulator behind a MAVLink 2 endpoint that behaves like PX4 towards its clients.

One :class:`Sitl` owns an :class:`~bambi_fw.sitl.vehicle.Airframe` (the simulator while
airborne) and a :class:`~bambi_fw.sitl.transport.UdpEndpoint`. Each tick (``tick_s`` of
simulated time) it reads the link, runs the commander (arming, modes, failsafe), flies the
active mode's setpoint, steps the simulator, sends the telemetry that is due and logs.
Where each concern lives: ``commander`` (arming, modes, take-off/land/RTL), ``commands``
(COMMAND_LONG/INT, SET_MODE), ``mission`` (protocol and execution), ``offboard``
(SET_POSITION_TARGET_LOCAL_NED), ``params``, ``telemetry`` (streams, STATUSTEXT), ``lidar``
(OBSTACLE_DISTANCE, avoidance status), ``logs`` (ULog/CSV), ``transport`` (UDP peers),
``pacing`` (wall clock).

Frames: the local frame is NED about GPS_GLOBAL_ORIGIN, which is the home position at boot
on the ground (down = 0 at the ground). Yaw is NED, clockwise from north. Time on the wire
(``time_boot_ms``, ``time_usec``) is simulated time since boot, as PX4 SITL in lockstep.
Wall-clock pacing is ``speed`` simulated seconds per wall second.

What PX4 does that this does not: no EKF2 (the estimate is the simulator's), no RC, a
constant-current battery, fence and rally plans stored but not enforced, no attitude
setpoints, one vehicle per endpoint (see the conformance table in the README).
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

from bambi_fw.mavlink import px4_modes as pm
from bambi_fw.mavlink.dialect import dialect
from bambi_fw.mavlink.signing import SigningPolicy
from bambi_fw.geo import LocalTangentPlane
from bambi_fw.sim import LidarParams, SimParams, Simulator, avoidance_params_for
from bambi_fw.sitl.battery import Battery
from bambi_fw.sitl.commander import Commander
from bambi_fw.sitl.commands import Commands
from bambi_fw.sitl.config import Landed, SitlConfig, SitlStats
from bambi_fw.sitl.ftp import FtpServer
from bambi_fw.sitl.lidar import LidarRelay
from bambi_fw.sitl.logs import SitlLogs
from bambi_fw.sitl.mission import Mission
from bambi_fw.sitl.offboard import Offboard
from bambi_fw.sitl.pacing import LockstepPacer, Pacer, RealTimePacer
from bambi_fw.sitl.params import ParamServer
from bambi_fw.sitl.telemetry import Telemetry
from bambi_fw.sitl.transport import UdpEndpoint, addressed_to
from bambi_fw.sitl.vehicle import Airframe
from bambi_fw.sitl.worlds import make_world


class Sitl:
    """The PX4-like MAVLink endpoint around the simulator. Use run() or start()/stop()."""

    #: largest backlog (simulated s) the loop runs at full speed to catch up; beyond it the
    #: pace slips (see :mod:`bambi_fw.sitl.pacing`)
    max_catchup_sim_s: float = 0.1

    def __init__(self, cfg: SitlConfig, sim_params: SimParams | None = None) -> None:
        from bambi_fw.sim.scenarios.avoidance import TUNED_SPEC

        self.M = dialect()
        self.cfg = cfg
        self.p = cfg.params
        self.world = make_world(cfg.world)
        self.sim_params = sim_params or SimParams(lidar=LidarParams.rplidar_thesis("spec"))
        self.av_params = avoidance_params_for(self.sim_params.fcu, self.sim_params.vehicle,
                                              profile="spec", **TUNED_SPEC)
        self.ltp = LocalTangentPlane(*cfg.home)
        self.signing = SigningPolicy(cfg.signing_key)
        out = Path(cfg.out_dir) if cfg.out_dir else None
        self.link = UdpEndpoint(cfg.connect, cfg.system_id, cfg.component_id, self.signing,
                                tlog=(out / "sitl.tlog") if out else None, max_peers=cfg.max_clients,
                                peer_idle_timeout_s=cfg.client_idle_timeout_s)
        self.stats = SitlStats()
        self.t_s = 0.0
        self.airframe = Airframe(self.sim_params, self.world, self.av_params)
        self.lidar = LidarRelay(self, self.av_params)
        self.commander = Commander(self)
        self.offboard = Offboard(self)
        self.mission = Mission(self)
        self.params = ParamServer(self)
        self.commands = Commands(self)
        self.telemetry = Telemetry(self)
        self.ftp = FtpServer(self)
        self.battery = Battery()
        self.logs = SitlLogs(self, out)
        self._stop = False
        self._thread: Any = None
        self.pacer: Pacer | None = None

    # == public API ===============================================================================
    @property
    def port(self) -> int:
        """The UDP port the endpoint is bound to."""
        return self.link.port

    @property
    def url(self) -> str:
        """What a client passes to reach this SITL (pymavlink ``udpout:``)."""
        return f"udpout:{self.link.address[0]}:{self.link.port}"

    @property
    def mode(self) -> pm.Px4Mode:
        return self.commander.mode

    @property
    def armed(self) -> bool:
        return self.commander.armed

    @property
    def landed(self) -> Landed:
        return self.commander.landed

    @property
    def sim(self) -> Simulator | None:
        """The simulator of the vehicle while it is off the ground (truth state), else None."""
        return self.airframe.sim

    @property
    def time_boot_ms(self) -> int:
        return int(round(self.t_s * 1000.0))

    @property
    def _statustexts(self) -> list[tuple[float, int, str]]:
        return self.telemetry.statustexts

    def start(self) -> None:
        """Run in a background thread (stop() ends it)."""
        import threading

        self._thread = threading.Thread(target=self.run, name="bambi-sitl", daemon=True)
        self._thread.start()

    def stop(self, timeout_s: float = 5.0) -> None:
        self._stop = True
        if self._thread is not None:
            self._thread.join(timeout_s)
            self._thread = None

    def run(self, pacer: Pacer | None = None) -> SitlStats:
        """Loop until stop(), max_sim_s or max_wall_s; returns the counters. ``pacer`` decides
        when each tick may run (default: real time at ``cfg.speed``, see :mod:`bambi_fw.sitl.pacing`)."""
        cfg = self.cfg
        t0 = self.t_s
        if pacer is None and cfg.lockstep:
            wall0 = time.perf_counter()
            pacer = LockstepPacer(self._send_step_request, cfg.speed, cfg.lockstep_min_clients,
                                  cfg.lockstep_timeout_s,
                                  stopping=lambda: self._stop or (cfg.max_wall_s is not None and
                                                                  time.perf_counter() - wall0 > cfg.max_wall_s))
        pacer = pacer or RealTimePacer(cfg.speed, self.t_s, self.max_catchup_sim_s)
        self.pacer = pacer
        try:
            while not self._stop:
                wall = pacer.wall_s()
                if cfg.max_wall_s is not None and wall > cfg.max_wall_s:
                    self.stats.exit = "MAX_WALL"
                    break
                if cfg.max_sim_s is not None and self.t_s - t0 >= cfg.max_sim_s:
                    self.stats.exit = "MAX_SIM"
                    break
                pacer.wait_for_tick(self.t_s, cfg.tick_s, self.serve)
                self.stats.pacing_slips = getattr(pacer, "slips", 0)
                self.stats.slipped_wall_s = getattr(pacer, "slipped_wall_s", 0.0)
                self.stats.lockstep_steps = getattr(pacer, "steps", 0)
                self.stats.lockstep_dropped = getattr(pacer, "dropped", 0)
                self.tick()
                self.stats.wall_s = pacer.wall_s()
                self.stats.sim_s = self.t_s - t0
        finally:
            self.close()
        return self.stats

    def close(self) -> None:
        self.logs.close()
        self.link.close()

    def inject_lidar_outage(self, duration_s: float) -> None:
        """Fault injection: the lidar driver publishes nothing for ``duration_s`` of simulated time
        from now, so no OBSTACLE_DISTANCE goes out and the module whose state
        COLLISION_AVOIDANCE_STATUS reports sees no scan (it goes STALE after its timeout_s).
        The simulator's in-loop copy of the module keeps its scans (a Simulator's lidar cannot
        be switched off mid-run), so this exercises detection and reporting, not the flight
        without avoidance."""
        self.lidar.inject_outage(duration_s)

    def statustext(self, severity: int, text: str) -> None:
        """STATUSTEXT to every peer (and into the ULog)."""
        self.telemetry.statustext(severity, text)

    def send(self, msg: Any) -> None:
        self.link.send(msg)

    # == one tick =================================================================================
    def tick(self) -> None:
        dt = self.cfg.tick_s
        self.commander.update(dt)
        row: dict[str, float] | None = None
        if self.airframe.airborne:
            sp = self.commander.setpoint(dt)
            row, ex, err = self.airframe.step(sp, dt)
            if err is not None:
                self.statustext(self.M.MAV_SEVERITY_ERROR, err)
            if row is not None:
                c = row.get("clearance", math.nan)
                if math.isfinite(c):
                    self.stats.min_clearance_m = min(self.stats.min_clearance_m, c)
            self.lidar.publish()
            self.commander.after_step(ex)
        self.t_s = round(self.t_s + dt, 9)
        self.stats.ticks += 1
        self.battery.update(dt, self.airframe.airborne)
        self.mission.update()
        self.telemetry.update()
        self.logs.update(row)

    # == incoming messages ========================================================================
    def serve(self, max_wait_s: float) -> None:
        """Wait up to ``max_wait_s`` for a datagram, then handle everything waiting."""
        if max_wait_s > 0:
            self.link.wait(max_wait_s)
        self.handle_all(self.link.poll())

    def _send_step_request(self, t_ns: int) -> None:
        """The lockstep handshake: TIMESYNC request stamped with the simulated time, ns."""
        self.send(self.M.MAVLink_timesync_message(0, t_ns))

    def handle_all(self, msgs: list[tuple[Any, tuple[str, int]]]) -> None:
        for msg, _peer in msgs:
            if msg.get_type() == "TIMESYNC":
                if isinstance(self.pacer, LockstepPacer):
                    self.pacer.on_answer(_peer, int(msg.tc1), int(msg.ts1))
                continue
            try:
                self.handle(msg)
            except Exception as exc:  # a malformed request must not stop the vehicle
                self.statustext(self.M.MAV_SEVERITY_ERROR, f"{msg.get_type()}: {type(exc).__name__}: {exc}")

    def _for_me(self, msg: Any) -> bool:
        return addressed_to(msg, self.cfg.system_id, self.cfg.component_id)

    def handle(self, msg: Any) -> None:
        """Route one accepted message to the module that owns it."""
        t = msg.get_type()
        if t == "SET_POSITION_TARGET_LOCAL_NED":
            if self._for_me(msg):
                self.offboard.handle(msg)
        elif t in ("COMMAND_LONG", "COMMAND_INT"):
            if self.commands.addressed(msg):
                self.commands.handle(msg)
        elif t == "FILE_TRANSFER_PROTOCOL":
            self.ftp.handle(msg)
        elif t == "SET_MODE":
            self.commands.handle_set_mode(msg)
        elif t == "OBSTACLE_DISTANCE":
            self.stats.obstacle_in_accepted += 1
        elif t.startswith("MISSION_") and self._for_me(msg):
            self.mission.handle(msg)
        elif t.startswith("PARAM_") and self._for_me(msg):
            self.params.handle(msg)
