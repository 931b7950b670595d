"""Lidar in the loop for PX4 SIH: pose from PX4 over MAVLink in, OBSTACLE_DISTANCE out.

PX4's SIH simulator has no obstacles. As the thesis's Gazebo lidar plugin did (through mavros),
the bridge takes the vehicle's pose (MAVLink ODOMETRY #331 from PX4: position NED about the
EKF origin and attitude quaternion, one message so both belong to one instant), ray-casts one
of the project's worlds with one of the simulator's lidar presets (the same C ray caster and
encoder as ``bambi-fw sim``/``sitl``), and sends OBSTACLE_DISTANCE (#330) back at the sensor
rate in PX4 time. PX4's mavlink_receiver publishes it as the ``obstacle_distance`` uORB topic
the patched mc_pos_control reads.

PX4's receiver keeps ``increment_f`` only when it is > 0 (else it falls back to the integer
``increment``), so a counter-clockwise scan (the RPLidar preset: rays run from body rear
counter-clockwise) is sent with its rays in reverse order and a positive increment: the same
rays, in a form PX4 reads without losing the direction or the fractional degrees.

Latency (pose age at send) = wall time from receiving the ODOMETRY message to sending the
scan built from it; it is also reported in PX4 time (times the speed factor).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bambi_fw.sim import LidarParams
from bambi_fw.sim.params import LidarConvention

#: the bridge's own PX4 MAVLink link (started by Px4Sitl): PX4 binds 14590 and sends to 14591
BRIDGE_LOCAL_PORT = 14590
BRIDGE_REMOTE_PORT = 14591
MAV_COMP_ID_PERIPHERAL = 158
ODOMETRY_ID = 331


def lidar_preset(name: str, convention: str) -> LidarParams:
    """The simulator's presets: ``rplidar`` (thesis Gazebo RPLidar) or ``benewake`` (TFmini on a stepper)."""
    if name == "rplidar":
        lp = LidarParams.rplidar_thesis(convention)
    elif name == "benewake":
        lp = LidarParams.benewake_stepper(convention)
    else:
        raise ValueError(f"lidar: {name!r} is not 'rplidar' or 'benewake'")
    if LidarConvention(convention) is LidarConvention.SPEC and lp.step_frd_rad < 0:
        # same rays, clockwise order: PX4 drops a negative increment_f
        last = lp.first_bearing_frd_rad + (lp.n_rays - 1) * lp.step_frd_rad
        lp = dataclasses.replace(lp, first_bearing_frd_rad=last, step_frd_rad=-lp.step_frd_rad)
    # the bridge samples all rays at the scan instant (a stepper's sweep is not emulated)
    return dataclasses.replace(lp, sequential=False, noise_std_m=0.0)


def quat_to_r(q: np.ndarray) -> np.ndarray:
    """Rotation body FRD -> NED from a unit quaternion (w, x, y, z), row-major 3x3."""
    w, x, y, z = (float(v) for v in q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


class Scanner:
    """Ray-casts a world with a lidar preset; one call per scan."""

    def __init__(self, world: Any, lidar: LidarParams) -> None:
        from bambi_fw.sim._simcore import ffi, lib  # type: ignore[import-not-found]

        self.ffi, self.lib = ffi, lib
        self.lidar = lidar
        self._c_lidar = lidar.to_c(ffi, 1000)
        self._c_world, self._keep = world.to_c(ffi)
        self._o = ffi.new("double[3]")
        self._d = ffi.new("double[3]")
        self._r = ffi.new("double[9]")
        self._rng = ffi.new("double *")
        self._ranges = ffi.new("double[]", lidar.n_rays)
        self._hits = ffi.new("int32_t[]", lidar.n_rays)
        self._msg = ffi.new("bf_obstacle_msg_t *")

    def scan(self, pos_ned: np.ndarray, r_body_to_ned: np.ndarray, time_usec: int) -> Any:
        """A ``bf_obstacle_msg_t`` (cdata, reused) for the sensor at pos + R mount."""
        o = np.asarray(pos_ned, float) + r_body_to_ned @ np.asarray(self.lidar.mount_frd_m, float)
        for k in range(3):
            self._o[k] = float(o[k])
        rf = r_body_to_ned.reshape(-1)
        for k in range(9):
            self._r[k] = float(rf[k])
        rmax = float(self.lidar.range_max_m)
        lp = self.lidar
        for i in range(lp.n_rays):
            # the scan plane is the body x-y plane (it tilts with the vehicle), as bf_sim_lidar_ray_ned
            b = float(np.float32(lp.first_bearing_frd_rad)) + i * float(np.float32(lp.step_frd_rad))
            d = r_body_to_ned @ np.array([math.cos(b), math.sin(b), 0.0])
            for k in range(3):
                self._d[k] = float(d[k])
            self._hits[i] = self.lib.bf_sim_world_raycast(self._c_world, self._o, self._d, rmax, self._rng)
            self._ranges[i] = self._rng[0]
        st = self.lib.bf_sim_lidar_encode(self._c_lidar, self._ranges, self._hits, int(time_usec), self._msg)
        if st != 0:
            raise RuntimeError(f"bf_sim_lidar_encode: status {st}")
        return self._msg

    def clearance(self, pos_ned: np.ndarray) -> float:
        p = self.ffi.new("double[3]", [float(v) for v in pos_ned])
        return float(self.lib.bf_sim_world_clearance(self._c_world, p))


@dataclass
class BridgeStats:
    """Counters and latency of one bridge run (latencies in ms)."""

    poses: int = 0
    scans_sent: int = 0
    min_reading_m: float = math.inf
    min_clearance_m: float = math.inf
    wall_s: float = 0.0
    px4_s: float = 0.0
    latency_ms: list[float] = field(default_factory=list)

    def summary(self, speed: float) -> dict[str, Any]:
        lat = np.array(self.latency_ms) if self.latency_ms else np.array([math.nan])
        fin = lambda v: None if not math.isfinite(v) else round(float(v), 4)  # noqa: E731
        return {"poses": self.poses, "scans_sent": self.scans_sent,
                "scan_rate_px4_hz": fin(self.scans_sent / self.px4_s) if self.px4_s > 0 else None,
                "min_reading_m": fin(self.min_reading_m), "min_clearance_m": fin(self.min_clearance_m),
                "wall_s": fin(self.wall_s), "px4_s": fin(self.px4_s),
                "latency_wall_ms": {"p50": fin(np.percentile(lat, 50)), "p95": fin(np.percentile(lat, 95)),
                                    "max": fin(np.max(lat)), "mean": fin(np.mean(lat))},
                "latency_px4_ms_p95": fin(np.percentile(lat, 95) * speed)}


@dataclass(frozen=True)
class LidarBridgeConfig:
    """connect: the bridge's PX4 link; world: a ``bambi-fw sitl`` world name; lidar/convention:
    simulator preset and OBSTACLE_DISTANCE encoding; pose_rate_hz: ODOMETRY rate asked of PX4
    (PX4 time); speed: PX4's speed factor (latency in PX4 time); max_wall_s: stop after;
    ready_file: written when the first scan has been sent."""

    connect: str = f"udpin:127.0.0.1:{BRIDGE_REMOTE_PORT}"
    world: str = "house"
    lidar: str = "rplidar"
    convention: str = "spec"
    pose_rate_hz: float = 100.0
    speed: float = 4.0
    max_wall_s: float | None = None
    ready_file: str | None = None  #: written once the first scan is sent (clients wait for it)


class LidarBridge:
    def __init__(self, cfg: LidarBridgeConfig) -> None:
        from bambi_fw.mavlink.sitl import make_world

        self.cfg = cfg
        self.world = make_world(cfg.world)
        self.scanner = Scanner(self.world, lidar_preset(cfg.lidar, cfg.convention))
        self.period_us = int(round(1e6 / self.scanner.lidar.scan_rate_hz))
        self.stats = BridgeStats()
        self._stop = False

    def stop(self) -> None:
        self._stop = True

    def run(self) -> BridgeStats:
        from pymavlink import mavutil

        conn = mavutil.mavlink_connection(self.cfg.connect, source_system=1,
                                          source_component=MAV_COMP_ID_PERIPHERAL, dialect="common")
        t_wall0 = time.monotonic()
        next_scan_us: int | None = None
        last_req = -math.inf
        px4_t0: float | None = None
        try:
            while not self._stop:
                if self.cfg.max_wall_s is not None and time.monotonic() - t_wall0 > self.cfg.max_wall_s:
                    break
                now = time.monotonic()
                if self.stats.poses == 0 and now - last_req > 1.0:
                    # until ODOMETRY flows: say hello (PX4 learns our address) and ask for it
                    conn.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_ONBOARD_CONTROLLER,
                                            mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
                    conn.mav.command_long_send(1, 1, mavutil.mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, 0,
                                               ODOMETRY_ID, 1e6 / self.cfg.pose_rate_hz, 0, 0, 0, 0, 0)
                    last_req = now
                msg = conn.recv_match(type="ODOMETRY", blocking=True, timeout=0.2)
                if msg is None:
                    continue
                t_recv = time.monotonic()
                self.stats.poses += 1
                t_us = int(msg.time_usec)
                px4_t0 = t_us if px4_t0 is None else px4_t0
                self.stats.px4_s = (t_us - px4_t0) * 1e-6
                if next_scan_us is None:
                    next_scan_us = t_us
                if t_us < next_scan_us:
                    continue
                next_scan_us += self.period_us * max(1, (t_us - next_scan_us) // self.period_us + 1)
                q = np.array(msg.q, float)
                if not np.all(np.isfinite(q)) or abs(np.linalg.norm(q) - 1) > 0.1:
                    continue
                pos = np.array([msg.x, msg.y, msg.z], float)
                m = self.scanner.scan(pos, quat_to_r(q / np.linalg.norm(q)), t_us)
                d = list(m.distances_cm)
                conn.mav.obstacle_distance_send(t_us, int(m.sensor_type), d, int(m.increment_deg),
                                                int(m.min_distance_cm), int(m.max_distance_cm),
                                                float(m.increment_f_deg), float(m.angle_offset_deg), int(m.frame))
                self.stats.latency_ms.append((time.monotonic() - t_recv) * 1e3)
                self.stats.scans_sent += 1
                if self.stats.scans_sent == 1 and self.cfg.ready_file:
                    from pathlib import Path

                    Path(self.cfg.ready_file).write_text(f"{t_us}\n")
                valid = [x for x in d if int(m.min_distance_cm) <= x <= int(m.max_distance_cm)]
                if valid:
                    self.stats.min_reading_m = min(self.stats.min_reading_m, min(valid) / 100.0)
                self.stats.min_clearance_m = min(self.stats.min_clearance_m, self.scanner.clearance(pos))
        except BaseException as exc:
            import sys
            print(f"lidar bridge stopped by {exc!r}", file=sys.stderr, flush=True)
            raise
        finally:
            self.stats.wall_s = time.monotonic() - t_wall0
            conn.close()
        return self.stats
