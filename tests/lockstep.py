"""SITL, companion and a ground station in one thread, in lock step (test helper).

The SITL (bambi_fw.mavlink.sitl.Sitl, unchanged) runs one tick, then the companion reads
what arrived and runs one tick, then the ground station reads; all three talk real MAVLink
over UDP on 127.0.0.1 (loopback delivers a datagram before sendto returns). Nothing waits
for the wall clock, so a mission runs as fast as the CPU allows and a scheduling stall
cannot trip the offboard timeout: every fault a test sees is one it injected.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

os.environ.setdefault("MAVLINK20", "1")

from bambi_fw.companion.mission_controller import McConfig, McState, MissionController, decode_companion_mode  # noqa: E402
from bambi_fw.companion.vehicle import COMPANION_COMPONENT_ID, VehicleLink  # noqa: E402
from bambi_fw.gcs.station import TriggerParams, connect  # noqa: E402
from bambi_fw.mavlink import px4_modes as pm  # noqa: E402
from bambi_fw.mavlink.dialect import dialect  # noqa: E402
from bambi_fw.mavlink.sitl import DEFAULT_HOME, Px4Params, Sitl, SitlConfig  # noqa: E402

M = dialect()

#: faster landings and a lower RTL altitude than PX4's defaults keep the runs short; the
#: logic under test does not depend on them
FAST_PARAMS = Px4Params(RTL_RETURN_ALT=15.0, MPC_LAND_SPEED=2.0, MPC_TKO_SPEED=3.0, COM_DISARM_LAND=1.0)


@dataclass
class GroundView:
    """What the ground station saw (autopilot time s)."""

    acks: list[tuple[float, int, int, int]] = field(default_factory=list)  #: (t, command, result, result_param2)
    texts: list[tuple[float, int, int, str]] = field(default_factory=list)  #: (t, component, severity, text)
    companion_states: list[tuple[float, str]] = field(default_factory=list)
    modes: list[tuple[float, str]] = field(default_factory=list)


class Vanish(BaseException):
    """Raised by the companion's "kill:STATE" fault injection in this process: a BaseException,
    so that no handler of the companion can catch it, as none can catch SIGKILL."""


def _vanish() -> None:
    raise Vanish


class LockStep:
    """One vehicle, one companion (in this process, replaceable), one ground station."""

    def __init__(self, mc_cfg: McConfig | None = None, world: str = "empty",
                 params: Px4Params = FAST_PARAMS) -> None:
        self.sitl = Sitl(SitlConfig(connect="udpin:127.0.0.1:0", speed=1.0, world=world, params=params))
        self.mc_cfg = mc_cfg or McConfig()
        self.gcs = connect(self.sitl.url)
        self.gcs.mav.heartbeat_send(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        self._gcs_hb_t = 0.0
        self.link: VehicleLink | None = None
        self.mc: MissionController | None = None
        self.view = GroundView()
        self.max_alt_m = 0.0
        self._last_t = -1.0
        self.start_companion()

    # -- the parts --------------------------------------------------------------------------
    def start_companion(self, restarted: bool = False, cfg: McConfig | None = None) -> None:
        """A fresh companion (a new process would be the same: new socket, new state). A
        restarted one gets no fault injection (as from the supervisor)."""
        import dataclasses

        cfg = cfg or self.mc_cfg
        if restarted:
            cfg = dataclasses.replace(cfg, inject_fault=None)
        self.link = VehicleLink(self.sitl.url)
        self.mc = MissionController(self.link, cfg)
        self.companion_started_s = self.sitl.t_s
        self.mc.restart_reason = "killed by SIGKILL (test)" if restarted else None
        self.mc.kill_hook = _vanish
        self.killed_at: tuple[float, str, float] | None = None  #: (t, state, altitude)
        self._last_t = -1.0

    def kill_companion(self) -> None:
        """The companion vanishes at once: no last message, socket gone (as under SIGKILL)."""
        assert self.link is not None
        self.link.close()
        self.link = None
        self.mc = None

    def close(self) -> None:
        if self.link is not None:
            self.link.close()
        self.gcs.close()
        self.sitl.close()

    # -- time ---------------------------------------------------------------------------------
    @property
    def t_s(self) -> float:
        return self.sitl.t_s

    def alt_m(self) -> float:
        """Altitude above home, m (truth from the simulator)."""
        return -float(self.sitl.sim.state.pos_ned_m[2]) if self.sitl.sim is not None else 0.0

    def step(self) -> None:
        s = self.sitl
        s.handle_all(s.link.poll())
        s.tick()
        self.max_alt_m = max(self.max_alt_m, self.alt_m())
        if self.link is not None and self.mc is not None:
            self._poll_link(self.link)
            if self.link.state.t_s != self._last_t or self.link.inbox:
                self._last_t = self.link.state.t_s
                try:
                    self.mc.tick()
                except Vanish:
                    self.killed_at = (self.t_s, self.mc.state.value, self.alt_m())
                    self.kill_companion()
        if self.t_s - self._gcs_hb_t >= 1.0:
            # a ground station heartbeats at 1 Hz; without it the SITL drops it from its client
            # table after the idle timeout, which is wall time, and the test would depend on load
            self._gcs_hb_t = self.t_s
            self.gcs.mav.heartbeat_send(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        self._read_gcs()

    @staticmethod
    def _poll_link(link: VehicleLink) -> None:
        """VehicleLink.poll without its blocking wait (everything has arrived already)."""
        while True:
            m = link.conn.recv_match(blocking=False)
            if m is None:
                break
            link._on(m)
        link._service()

    def run(self, sim_s: float, until: Any = None) -> bool:
        """Step for up to sim_s simulated seconds or until until(self); True if until was met."""
        end = self.t_s + sim_s
        while self.t_s < end:
            self.step()
            if until is not None and until(self):
                return True
        return False

    # -- the ground station -----------------------------------------------------------------
    def send_trigger(self, params: list[float]) -> None:
        p = [float(x) for x in params] + [0.0] * (7 - len(params))
        self.gcs.mav.command_long_send(1, COMPANION_COMPONENT_ID, M.MAV_CMD_BAMBI_START_STOP_MISSION, 0, *p)

    def start(self, trig: TriggerParams) -> None:
        self.send_trigger(trig.params(True))

    def stop(self) -> None:
        self.send_trigger([0.0] * 7)

    def _read_gcs(self) -> None:
        t_fcu = self.t_s
        while True:
            m = self.gcs.recv_match(blocking=False)
            if m is None:
                return
            typ = m.get_type()
            comp = m.get_srcComponent()
            if typ == "COMMAND_ACK" and m.command == M.MAV_CMD_BAMBI_START_STOP_MISSION:
                self.view.acks.append((t_fcu, int(m.command), int(m.result), int(m.result_param2)))
            elif typ == "STATUSTEXT":
                self.view.texts.append((t_fcu, comp, int(m.severity), str(m.text)))
            elif typ == "HEARTBEAT" and comp == COMPANION_COMPONENT_ID:
                st, _ = decode_companion_mode(m.custom_mode)
                if st is not None and (not self.view.companion_states or self.view.companion_states[-1][1] != st.value):
                    self.view.companion_states.append((t_fcu, st.value))
            elif typ == "HEARTBEAT" and comp == 1:
                try:
                    name = pm.Px4Mode.from_custom_mode(m.custom_mode).name
                except ValueError:
                    continue
                if not self.view.modes or self.view.modes[-1][1] != name:
                    self.view.modes.append((t_fcu, name))

    # -- predicates -------------------------------------------------------------------------
    def landed_disarmed(self) -> bool:
        return self.sitl.sim is None and not self.sitl.armed

    def holding(self) -> bool:
        """In the air in AUTO.LOITER, nearly at rest."""
        sim = self.sitl.sim
        if sim is None or self.sitl.mode != pm.LOITER:
            return False
        v = sim.state.vel_ned_m_s
        return math.sqrt(sum(float(x) ** 2 for x in v)) < 0.5

    def companion_state(self) -> McState | None:
        return self.mc.state if self.mc is not None else None


def small_field(path: Path) -> Path:
    """The 40 m x 30 m test field 25-55 m east of home (as tests/integration/test_mission.py)."""
    import json

    import numpy as np

    from bambi_fw.coverage import Field
    from bambi_fw.geo import LocalTangentPlane

    ltp = LocalTangentPlane(*DEFAULT_HOME)
    en = np.array([[25, -20], [55, -20], [55, 20], [25, 20], [25, -20]], float)
    lat, lon, _ = ltp.from_enu(np.column_stack([en, np.zeros(len(en))]))
    path.write_text(json.dumps(Field.from_lonlat(np.column_stack([lon, lat])).to_geojson()))
    return path


#: a good trigger for the small field: take-off 10 m, orthophoto point above home at 10 m
GOOD = TriggerParams(takeoff_alt_m=10.0, ortho_lat_deg=DEFAULT_HOME[0], ortho_lon_deg=DEFAULT_HOME[1] + 0.0003,
                     ortho_alt_amsl_m=DEFAULT_HOME[2] + 10.0, scan_alt_m=10.0)
