"""Fly one encounter closed-loop in :mod:`bambi_fw.sim` with the avoidance module in the loop.

Set-up: the vehicle starts ``START_GAP_M`` (along the track) in front of the obstacle's face,
already moving at the approach speed along the track, and is sent (as PX4's AUTO modes do) to a position setpoint
``GOAL_BEHIND_M`` behind the obstacle with the horizontal speed limited to the approach speed,
so the position controller keeps pulling it towards the obstacle.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from bambi_fw.campaign.space import Encounter
from bambi_fw.sim import (
    Box,
    Cylinder,
    EnvironmentParams,
    ExitStatus,
    FcuParams,
    LidarConvention,
    LidarParams,
    Setpoint,
    SimParams,
    SimResult,
    Simulator,
    World,
    avoidance_params_for,
    lattice_tower,
)
from bambi_fw.avoidance import AvoidanceParams


def _build_id() -> str:
    """Fingerprint of the compiled cores this process loaded (module and simulator), so a
    record can tell which build produced it; read once, right after the import."""
    import hashlib

    import bambi_fw._native as native
    import bambi_fw.sim._simcore as simcore

    h = hashlib.sha256()
    for mod in (native, simcore):
        with open(str(mod.__file__), "rb") as f:
            h.update(f.read())
    return h.hexdigest()[:16]


BUILD_ID = _build_id()

START_GAP_M = 14.0  #: start distance in front of the obstacle face (beyond both lidar ranges), m
GOAL_BEHIND_M = 15.0  #: goal distance behind the obstacle reference point, m
SETTLE_S = 6.0  #: flight time after the nominal (straight-line) arrival at the goal, s
GOAL_REACHED_M = 1.5  #: horizontal distance to the goal that counts as reached, m
CONTROLLED_TILT_DEG = 35.0  #: tilt at the end below which the flight counts as controlled, deg
NEAR_M = 1.0  #: "inside 1 m": centre-to-surface clearance below this, m
LOG_RATE_HZ = 50.0

#: avoidance settings per profile. spec: the setting the sim's avoidance scenario tuned (gain
#: 1.5, approach term 1.0) with the distance filter off (the filter needs cutoff < rate / 2 and
#: the scan rates here go down to 2.8 Hz). thesis2018: the 2018 patch as shipped.
PROFILE_SETTINGS: dict[str, dict[str, Any]] = {
    "spec": {"profile": "spec", "gain": 1.5, "approach_gain": 1.0, "filter_cutoff_hz": 0.0},
    "thesis2018": {"profile": "thesis2018"},
}
PROFILES = tuple(PROFILE_SETTINGS)
PROFILE_CONVENTION = {"spec": LidarConvention.SPEC, "thesis2018": LidarConvention.ORIGINAL}


@dataclass(frozen=True)
class RunRecord:
    """Outcome of one encounter for one profile.

    Attributes:
        exit_status: ExitStatus name at the end (RUNNING = flew the whole duration).
        collision: the vehicle radius touched the obstacle (COLLISION exit).
        ground_strike: went below the ground plane.
        min_clearance_m: minimum centre-to-obstacle-surface distance (ground excluded), m.
        min_gap_m: min_clearance_m minus the vehicle radius (0.38 m), m.
        time_inside_1m_s: time with centre-to-surface clearance below 1 m, s (50 Hz log).
        peak_tilt_deg: maximum tilt of body z from vertical, deg.
        peak_avoid_thrust: maximum horizontal avoidance thrust, normalised thrust.
        mission_continues: the vehicle is still in controlled flight at the end: no collision,
            no ground strike, finite state, within 1 m of the commanded altitude and tilted less
            than 35 deg.
        reached_goal: came within 1.5 m (horizontal) of the goal behind the obstacle; False
            while flying means it is held in front of the obstacle (a local minimum: the module
            is a safety layer, not a planner).
        lidar_scans: scans the lidar produced.
        lidar_lost: of those, lost on the link to the module (the encounter's dropout_prob).
        sim_time_s: simulated time, s.
        wall_time_s: computing time of the run, s (not part of the deterministic result).
        build: fingerprint of the compiled module and simulator that flew it.
    """

    profile: str
    exit_status: str
    collision: bool
    ground_strike: bool
    min_clearance_m: float
    min_gap_m: float
    time_inside_1m_s: float
    peak_tilt_deg: float
    peak_avoid_thrust: float
    mission_continues: bool
    reached_goal: bool
    lidar_scans: int
    lidar_lost: int
    sim_time_s: float
    wall_time_s: float
    build: str


RESULT_FIELDS = tuple(RunRecord.__dataclass_fields__)
#: the fields that must be identical between a run and its replay
DETERMINISTIC_FIELDS = tuple(f for f in RESULT_FIELDS if f not in ("wall_time_s", "build"))


def _rot(n: float, e: float, a: float) -> tuple[float, float]:
    """Rotate (north, east) by heading a (clockwise from north), rad."""
    return n * math.cos(a) - e * math.sin(a), n * math.sin(a) + e * math.cos(a)


def build_world(enc: Encounter) -> tuple[World, float]:
    """The obstacle world and the distance from its reference point to its front, m (the face
    towards the vehicle; for the corner, the mouth of the V in front of its vertex).

    The obstacle sits at the origin with its face normal at -north; the approach angle turns
    the track, not the obstacle.
    """
    w = enc.width_m
    if enc.obstacle == "box":
        return World(boxes=(Box.on_ground(0.0, 0.0, enc.depth_m, w, 8.0, 0.0, "box"),),
                     name="box"), 0.5 * enc.depth_m
    if enc.obstacle == "cylinder":
        return World(cylinders=(Cylinder((0.0, 0.0, 0.0), 0.5 * w, 8.0, "cylinder"),),
                     name="cylinder"), 0.5 * w
    if enc.obstacle == "wall":
        return World(boxes=(Box.on_ground(0.0, 0.0, 0.2, 4.0 + 4.0 * w, 5.0, 0.0, "wall"),),
                     name="wall"), 0.1
    if enc.obstacle == "corner":
        # a V opening towards the vehicle (90 deg inside), vertex at the origin
        arm = 4.0 + 2.0 * w
        boxes = []
        for s in (1.0, -1.0):
            a = s * math.radians(45.0)
            cn, ce = _rot(-0.5 * arm, 0.0, a)
            boxes.append(Box((cn, ce, -2.5), (0.5 * arm, 0.1, 2.5), a, "corner arm"))
        # the mouth of the V lies arm * cos 45 deg in front of the vertex: start before it
        return World(boxes=tuple(boxes), name="corner"), arm * math.cos(math.radians(45.0))
    if enc.obstacle == "lattice":
        half = 0.5 * w
        mem = lattice_tower(0.0, 0.0, height_m=15.0, base_half_m=half, top_half_m=min(0.4, half),
                            panels=6, leg_radius_m=enc.leg_radius_m, brace_radius_m=0.02)
        return World(members=mem, name="lattice"), half
    raise ValueError(f"unknown obstacle type {enc.obstacle!r}")


def approach_heading_deg(enc: Encounter) -> float:
    """Flight heading, deg clockwise from north. Into a corner the sampled angle is halved
    (+-22.5 deg), so the track never runs along one of the V's arms (they are at +-45 deg)."""
    return 0.5 * enc.approach_angle_deg if enc.obstacle == "corner" else enc.approach_angle_deg


def setup(enc: Encounter, profile: str) -> tuple[Simulator, dict[str, Any]]:
    """The Simulator for (encounter, profile) with the goal setpoint set, and its geometry."""
    if profile not in PROFILE_SETTINGS:
        raise ValueError(f"profile: {profile!r} is not one of {', '.join(PROFILES)}")
    world, front = build_world(enc)
    a = math.radians(approach_heading_deg(enc))
    u = np.array([math.cos(a), math.sin(a)])
    # the track passes through the aim point, shifted east along the obstacle face; the start
    # lies START_GAP_M * cos(a) (>= 9.9 m) before the face plane, outside both lidar ranges
    aim = np.array([0.0, enc.lateral_offset_m])
    start = aim - (front / math.cos(a) + START_GAP_M) * u
    goal = aim + GOAL_BEHIND_M * u
    conv = PROFILE_CONVENTION[profile]
    if enc.lidar == "benewake":
        lidar = LidarParams.benewake_stepper(conv)
        lidar = LidarParams(**{**lidar.__dict__, "noise_std_m": enc.noise_std_m})
    else:
        base = LidarParams.rplidar_thesis(conv)
        lidar = LidarParams(**{**base.__dict__, "scan_rate_hz": enc.scan_rate_hz,
                               "noise_std_m": enc.noise_std_m})
    lidar = LidarParams(**{**lidar.__dict__, "dropout_prob": enc.dropout_prob,
                           "latency_s": enc.latency_s})
    fcu = FcuParams(xy_vel_max_m_s=enc.speed_m_s)
    env = EnvironmentParams(wind_ned_m_s=(enc.wind_n_m_s, enc.wind_e_m_s, 0.0),
                            gust_std_m_s=0.1 * enc.wind_m_s, seed=enc.sim_seed)
    p = SimParams(fcu=fcu, lidar=lidar, env=env)
    kw = dict(PROFILE_SETTINGS[profile])
    kw["filter_sample_rate_hz"] = lidar.scan_rate_hz
    av: AvoidanceParams = avoidance_params_for(p.fcu, p.vehicle, **kw)
    alt = -enc.altitude_agl_m
    v0 = enc.speed_m_s * u
    sim = Simulator(p, world, av, (start[0], start[1], alt), (v0[0], v0[1], 0.0), start_yaw_rad=a)
    sim.set_setpoint(Setpoint(pos_ned_m=(goal[0], goal[1], alt), yaw_rad=a))
    duration = (front / math.cos(a) + START_GAP_M + GOAL_BEHIND_M) / enc.speed_m_s + SETTLE_S
    return sim, {"start": start, "goal": goal, "heading": a, "world": world, "alt": alt,
                 "duration_s": duration, "radius_m": p.vehicle.radius_m}


def fly(enc: Encounter, profile: str) -> tuple[RunRecord, SimResult, dict[str, Any]]:
    """Run one encounter; returns the record, the log and the geometry."""
    t0 = time.perf_counter()
    sim, g = setup(enc, profile)
    r = sim.run(None, g["duration_s"], log_rate_hz=LOG_RATE_HZ)
    f = sim.fcu_state()
    rec = evaluate(r, g, profile, time.perf_counter() - t0, int(f["lidar_scans"]),
                   int(f["lidar_lost"]))
    return rec, r, g


def evaluate(r: SimResult, g: dict[str, Any], profile: str, wall_s: float, lidar_scans: int = 0,
             lidar_lost: int = 0) -> RunRecord:
    """The record of one finished run (scan counts from the simulator's FCU state)."""
    L = r.log
    clr = L["clearance"]
    dt = 1.0 / LOG_RATE_HZ
    min_clr = float(np.nanmin(clr)) if np.isfinite(clr).any() else math.inf
    if r.exit_status is ExitStatus.COLLISION:
        min_clr = min(min_clr, g["radius_m"])  # the contact itself may fall between log rows
    tilt = L["tilt"]
    avoid = np.hypot(L["avoid_n"], L["avoid_e"])
    ok_exit = r.exit_status is ExitStatus.RUNNING
    controlled = False
    if ok_exit and len(L["t_s"]):
        controlled = (abs(L["pos_d"][-1] - g["alt"]) < 1.0
                      and math.degrees(L["tilt"][-1]) < CONTROLLED_TILT_DEG)
    d_goal = np.hypot(L["pos_n"] - g["goal"][0], L["pos_e"] - g["goal"][1])
    reached = bool(len(d_goal) and np.nanmin(d_goal) < GOAL_REACHED_M)
    return RunRecord(
        profile=profile, exit_status=r.exit_status.name,
        collision=r.exit_status is ExitStatus.COLLISION,
        ground_strike=r.exit_status is ExitStatus.GROUND,
        min_clearance_m=min_clr, min_gap_m=min_clr - g["radius_m"],
        time_inside_1m_s=float(np.count_nonzero(clr < NEAR_M) * dt),
        peak_tilt_deg=float(np.degrees(np.nanmax(tilt))) if np.isfinite(tilt).any() else 0.0,
        peak_avoid_thrust=float(np.nanmax(avoid)) if np.isfinite(avoid).any() else 0.0,
        mission_continues=bool(ok_exit and controlled), reached_goal=reached,
        lidar_scans=lidar_scans, lidar_lost=lidar_lost,
        sim_time_s=float(r.sim_time_s), wall_time_s=float(wall_s), build=BUILD_ID)


def run_one(seed: int, index: int, profile: str, space: str = "full") -> dict[str, Any]:
    """Sample (seed, index) in the named space and fly it with ``profile``; a flat dict of the
    encounter and its record.

    This is the function the Dask workers run.
    """
    from bambi_fw.campaign.space import sample

    enc = sample(seed, index, space)
    rec, _, _ = fly(enc, profile)
    return {**enc.as_dict(), **asdict(rec)}
