"""Settings, counters and the small enums of one SITL instance."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from pathlib import Path

from bambi_fw.sitl.params import Px4Params
from bambi_fw.sitl.worlds import DEFAULT_HOME


@dataclass(frozen=True)
class TelemetryRates:
    """Stream rates, Hz of simulated time (HEARTBEAT is also sent at least 1 Hz wall)."""

    heartbeat: float = 1.0
    attitude: float = 50.0
    local_position: float = 50.0
    global_position: float = 10.0
    extended_sys_state: float = 5.0
    sys_status: float = 1.0
    home_position: float = 0.5
    gps_origin: float = 0.5
    avoidance_status: float = 10.0
    gps_raw: float = 5.0
    system_time: float = 1.0
    battery_status: float = 0.5    #: PX4 "normal" link rates from here on
    vfr_hud: float = 4.0
    altitude: float = 1.0
    estimator_status: float = 0.5
    mission_current: float = 1.0


@dataclass(frozen=True)
class SitlConfig:
    """Settings of one SITL instance.

    Attributes:
        connect: udpin:HOST:PORT (bind; port 0 = OS-assigned) or udpout:HOST:PORT.
        speed: simulated seconds per wall second (1 = real time).
        world: world name (see world_names()).
        home: (lat_deg, lon_deg, alt_m AMSL) of home = GPS_GLOBAL_ORIGIN.
        tick_s: simulated time per loop iteration, s.
        log_rate_hz: ULog/CSV rate of the position topics, Hz.
        out_dir: where sitl.ulg, sitl.csv and sitl.tlog go (None = no logs).
        signing_key: 32-byte MAVLink 2 signing key, or None.
        max_sim_s / max_wall_s: hard stops (None = run until stop()).
        max_clients / client_idle_timeout_s: the client table (slots; wall s of silence after
            which a client loses its slot).
        lockstep: simulated time advances only when every lockstep client has answered the
            step (TIMESYNC, see :class:`~bambi_fw.sitl.pacing.LockstepPacer`); ``speed`` is
            then a cap. lockstep_min_clients: clients the clock waits for at boot;
            lockstep_timeout_s: wall s without an answer after which a client is dropped.
    """

    connect: str = "udpin:127.0.0.1:14540"
    speed: float = 1.0
    world: str = "house"
    home: tuple[float, float, float] = DEFAULT_HOME
    system_id: int = 1
    component_id: int = 1
    tick_s: float = 0.02
    log_rate_hz: float = 50.0
    out_dir: Path | None = None
    signing_key: bytes | None = None
    max_sim_s: float | None = None
    max_wall_s: float | None = None
    max_clients: int = 16
    client_idle_timeout_s: float = 10.0
    lockstep: bool = False
    lockstep_min_clients: int = 1
    lockstep_timeout_s: float = 2.0
    params: Px4Params = field(default_factory=Px4Params)
    rates: TelemetryRates = field(default_factory=TelemetryRates)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.speed) and 0.01 <= self.speed <= 1000):
            raise ValueError(f"speed: must be in [0.01, 1000], got {self.speed}")
        if not (0.002 <= self.tick_s <= 0.1):
            raise ValueError(f"tick_s: must be in [0.002, 0.1] s, got {self.tick_s}")
        if not (0 <= self.lockstep_min_clients <= self.max_clients):
            raise ValueError(f"lockstep_min_clients: must be in [0, max_clients], got {self.lockstep_min_clients}")
        if not (math.isfinite(self.lockstep_timeout_s) and self.lockstep_timeout_s > 0):
            raise ValueError(f"lockstep_timeout_s: must be > 0 wall s, got {self.lockstep_timeout_s}")
        lat, lon, _ = self.home
        if not (-90 <= lat <= 90 and -180 <= lon <= 180):
            raise ValueError(f"home: latitude/longitude out of range: {self.home}")


class Landed(enum.IntEnum):
    """MAV_LANDED_STATE."""

    ON_GROUND = 1
    IN_AIR = 2
    TAKEOFF = 3
    LANDING = 4


@dataclass
class SitlStats:
    """Counters and the pacing achieved."""

    ticks: int = 0
    sim_s: float = 0.0
    wall_s: float = 0.0
    setpoints_accepted: int = 0
    setpoints_rejected: int = 0
    setpoints_ignored_not_offboard: int = 0
    offboard_failsafes: int = 0
    offboard_refused: int = 0      #: OFFBOARD requests refused (no setpoint stream)
    obstacle_in_accepted: int = 0
    commands: dict[str, int] = field(default_factory=dict)
    exit: str = "RUNNING"
    min_clearance_m: float = math.inf
    min_lidar_m: float = math.inf
    pacing_slips: int = 0          #: times the loop fell behind its pace and re-anchored
    slipped_wall_s: float = 0.0    #: wall time given up by those re-anchorings, s
    lidar_outage_scans: int = 0    #: scans withheld by inject_lidar_outage()
    lockstep_steps: int = 0        #: ticks released by lockstep clients' answers
    lockstep_dropped: int = 0      #: lockstep clients dropped for not answering

    @property
    def realtime_factor(self) -> float:
        return self.sim_s / self.wall_s if self.wall_s > 0 else math.nan
