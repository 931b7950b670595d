"""House approach on real PX4: OFFBOARD at 5 m/s towards house_1 with the patch off / thesis2018 / spec.

The same manoeuvre as ``bambi-fw sim --scenario avoidance`` (thesis figs. 3.3-3.5): start
32 m before the house centre on the line from the origin through the house, 2 m AGL, position
setpoint 20 m behind the house, the horizontal speed limited to 5 m/s by MPC_XY_VEL_MAX (PX4's
position controller saturates the velocity setpoint there), so the controller keeps pulling
towards the wall and only the patch in mc_pos_control can keep the vehicle off it. The lidar
bridge ray-casts the house from PX4's pose; SIH has no collisions, so an outcome of "collision"
means the vehicle's centre came closer than its radius to a wall.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bambi_fw.px4.launcher import Px4Sitl
from bambi_fw.px4.lidar_bridge import BRIDGE_LOCAL_PORT, BRIDGE_REMOTE_PORT
from bambi_fw.px4.pilot import OffboardPilot

#: thesis ch. III §6, minimum measured distance of the house manoeuvre (filter off)
THESIS_MIN_DISTANCE_M = 1.42
#: the simulator's Iris collision radius (arm 0.255 m + prop 0.128 m): SIH's quad is Iris-sized
VEHICLE_RADIUS_M = 0.38


@dataclass(frozen=True)
class HouseCase:
    """One approach: profile None = patch off (BF_EN 0); params are extra PX4 parameters."""

    name: str
    profile: str | None
    convention: str = "spec"
    params: dict[str, float | int] = field(default_factory=dict)


def cases() -> list[HouseCase]:
    return [
        HouseCase("patch off", None, "spec"),
        HouseCase("thesis2018", "thesis2018", "original"),
        HouseCase("spec defaults", "spec", "spec"),
        # the simulator's tuned spec settings (bambi_fw/sim/scenarios/avoidance.py TUNED_SPEC)
        HouseCase("spec tuned", "spec", "spec", {"BF_GAIN": 1.5, "BF_FILT_CUT": 3.0, "BF_APPR_GAIN": 1.0}),
    ]


@dataclass(frozen=True)
class HouseConfig:
    out: Path
    speed: float = 4.0
    approach_m_s: float = 5.0
    altitude_m: float = 2.0
    start_before_center_m: float = 32.0
    goal_behind_center_m: float = 20.0
    approach_s: float = 25.0  # PX4 time from the start of the approach


def geometry(cfg: HouseConfig) -> dict[str, Any]:
    from bambi_fw.mavlink.sitl import make_world

    w = make_world("house")
    c = np.array(w.notes["house_center_ned_m"], float)
    u = c / np.linalg.norm(c)
    return {"world": w, "center": c, "u": u, "heading": math.atan2(u[1], u[0]),
            "start": c - cfg.start_before_center_m * u, "goal": c + cfg.goal_behind_center_m * u}


def px4_params(case: HouseCase, cfg: HouseConfig) -> dict[str, float | int]:
    p: dict[str, float | int] = {"BF_EN": 0 if case.profile is None else 1,
                                 "BF_PROFILE": 1 if case.profile == "thesis2018" else 0,
                                 "BF_FILT_RATE": 20.0, "MPC_XY_VEL_MAX": cfg.approach_m_s,
                                 "MPC_XY_CRUISE": cfg.approach_m_s}
    p.update(case.params)
    return p


def start_bridge(world: str, convention: str, speed: float, lidar: str = "rplidar",
                 log: Path | None = None, timeout_s: float = 60.0) -> subprocess.Popen[str]:
    """Start `bambi-fw lidar-bridge` and return once it has sent its first scan (so no flight
    starts blind on a loaded machine, where the bridge's start-up can take seconds)."""
    import tempfile

    ready = Path(tempfile.mkdtemp(prefix="bambi_bridge_")) / "ready"
    err = open(log, "w") if log is not None else subprocess.DEVNULL
    p = subprocess.Popen([sys.executable, "-m", "bambi_fw", "lidar-bridge", "--world", world, "--lidar", lidar,
                          "--convention", convention, "--speed", f"{speed:g}", "--json", "--ready-file", str(ready)],
                         stdout=subprocess.PIPE, stderr=err, text=True)
    deadline = time.monotonic() + timeout_s
    while not ready.exists():
        if p.poll() is not None or time.monotonic() > deadline:
            stop_bridge(p)
            raise RuntimeError(f"lidar bridge did not send a scan within {timeout_s:g} s"
                               + (f" (log {log})" if log else ""))
        time.sleep(0.05)
    return p


def stop_bridge(p: subprocess.Popen[str]) -> dict[str, Any]:
    if p.poll() is None:
        p.terminate()
    try:
        out, err = p.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
    for line in reversed((out or "").strip().splitlines()):
        try:
            return dict(json.loads(line))
        except json.JSONDecodeError:
            continue
    return {"error": (err or "")[-500:], "exit": p.returncode}


def start_bridge_link(px4: Px4Sitl) -> None:
    px4.command("mavlink", "start", "-u", str(BRIDGE_LOCAL_PORT), "-o", str(BRIDGE_REMOTE_PORT), "-m", "custom",
                "-r", "400000", "-f")


def fly_case(case: HouseCase, cfg: HouseConfig) -> dict[str, Any]:
    from bambi_fw.px4.replay import replay

    g = geometry(cfg)
    out = Path(cfg.out) / case.name.replace(" ", "_")
    px4 = Px4Sitl(workdir=out / "px4", speed=cfg.speed, params=px4_params(case, cfg))
    px4.start()
    bridge = None
    pilot = None
    t_wall0 = time.monotonic()
    res: dict[str, Any] = {"case": case.name, "profile": case.profile, "params": px4_params(case, cfg)}
    try:
        start_bridge_link(px4)
        bridge = start_bridge("house", case.convention, cfg.speed, log=out / "bridge.stderr.log")
        pilot = OffboardPilot(px4.ports.offboard_url)
        alt = -cfg.altitude_m
        pilot.offboard_takeoff(cfg.altitude_m, g["heading"])
        s = g["start"]
        pilot.fly_to(float(s[0]), float(s[1]), alt, g["heading"], tol_m=0.5, timeout_s=60 / cfg.speed + 30)
        t0 = pilot.tel.t_boot_s
        gl = g["goal"]
        pilot.set_target(float(gl[0]), float(gl[1]), alt, g["heading"])
        pilot.wait(lambda t: t.t_boot_s - t0 > cfg.approach_s, cfg.approach_s / cfg.speed * 3 + 30, "approach time")
        track = np.array([r for r in pilot.track if r[0] >= t0])
        res["track_points"] = len(track)
    finally:
        if pilot is not None:
            pilot.close()
        bstats = stop_bridge(bridge) if bridge is not None else {}
        px4.stop()
    res["wall_s"] = round(time.monotonic() - t_wall0, 1)
    res["bridge"] = bstats
    t_flight = float(track[-1, 0] - track[0, 0]) if len(track) else 0.0
    # the bridge must have covered the flight, or the approach flew blind (not a result)
    res["bridge_covered_flight"] = bool((bstats.get("px4_s") or 0.0) > t_flight)
    clr = _clearance(g["world"], track[:, 1:4]) if len(track) else np.array([math.nan])
    k = int(np.nanargmin(clr))
    d_goal = np.hypot(track[:, 1] - g["goal"][0], track[:, 2] - g["goal"][1])
    along = (track[:, 1:3] - g["start"]) @ g["u"]
    ulogs = px4.ulog_files()
    res.update({
        # what the sensor reported during the approach (PX4's own log of obstacle_distance), as the thesis measured
        "min_measured_distance_m": _min_reading(ulogs[-1] if ulogs else None, track[0, 0] if len(track) else 0.0),
        "min_reading_whole_flight_m": bstats.get("min_reading_m"),
        "min_clearance_m": float(clr[k]), "t_closest_s": float(track[k, 0] - track[0, 0]),
        "max_along_track_m": float(along.max()), "house_near_wall_along_m": _near_wall_along(g),
        "reached_goal": bool((d_goal < 1.5).any()),
    })
    res["outcome"] = ("collision (centre within the 0.38 m radius of a wall)" if clr[k] < VEHICLE_RADIUS_M else
                      "passed the house, goal reached" if res["reached_goal"] else "held off the house")
    res["ulog"] = str(ulogs[-1]) if ulogs else None
    if ulogs:
        res["replay"] = replay(ulogs[-1]).as_dict()
    (out / "result.json").write_text(json.dumps(res, indent=2, default=str))
    return res


def _min_reading(ulog: Path | None, t0_s: float) -> float | None:
    """Nearest valid reading (m) in PX4's logged obstacle_distance from PX4 time t0_s on."""
    if ulog is None:
        return None
    from pyulog import ULog

    ds = [d for d in ULog(str(ulog), ["obstacle_distance"]).data_list if d.name == "obstacle_distance"]
    if not ds:
        return None
    d = ds[0].data
    sel = d["timestamp"] * 1e-6 >= t0_s
    dist = np.stack([d[f"distances[{k}]"] for k in range(72)], axis=1)[sel].astype(float)
    lo, hi = d["min_distance"][sel][:, None], d["max_distance"][sel][:, None]
    v = dist[(dist >= lo) & (dist <= hi)]
    return float(v.min()) / 100.0 if v.size else None


def _clearance(world: Any, pts_ned: np.ndarray) -> np.ndarray:
    """True clearance (centre to nearest obstacle surface, m) of each NED point."""
    from bambi_fw.sim._simcore import ffi, lib  # type: ignore[import-not-found]

    w, keep = world.to_c(ffi)
    p = ffi.new("double[3]")
    out = np.empty(len(pts_ned))
    for i, q in enumerate(pts_ned):
        p[0], p[1], p[2] = (float(v) for v in q)
        out[i] = lib.bf_sim_world_clearance(w, p)
    return out


def _near_wall_along(g: dict[str, Any]) -> float:
    """Distance along the approach line from the start to the first wall, m."""
    fp = np.asarray(g["world"].boxes[0].footprint_ne(), float)
    return float(((fp - g["start"]) @ g["u"]).min())


def run_all(cfg: HouseConfig, selected: list[str] | None = None) -> dict[str, Any]:
    Path(cfg.out).mkdir(parents=True, exist_ok=True)
    results = [fly_case(c, cfg) for c in cases() if selected is None or c.name in selected]
    summary = {"config": {k: str(v) if isinstance(v, Path) else v for k, v in asdict(cfg).items()},
               "thesis_min_distance_m": THESIS_MIN_DISTANCE_M, "results": results}
    (Path(cfg.out) / "summary.json").write_text(json.dumps(summary, indent=2, default=str))
    return summary
