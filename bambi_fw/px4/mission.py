"""The whole Bambi mission against the patched PX4 SITL (``bambi-fw mission --backend px4``).

Processes on 127.0.0.1, as with ``bambi-fw sitl``: PX4 SITL (SIH, started by :class:`Px4Sitl`),
the lidar bridge (the mission's world ray-cast from PX4's pose), the unchanged companion on
PX4's offboard link (udpin 14540), and the scripted ground station on PX4's ground-station
link (udpin 14550), which triggers the mission with MAV_CMD 2720; PX4 forwards it to the
companion (both links forward). The report has the same tables as the ``sitl`` backend; the
"autopilot log" column comes from PX4's own ULog (estimate vs the position controller's
setpoint) and the true clearance from the bridge's world at every pose it received.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from bambi_fw.companion.supervisor import last_json
from bambi_fw.gcs.mission import MissionConfig, _stop, plots, report, summarise
from bambi_fw.gcs.station import GcsResult, run_ground_station
from bambi_fw.px4.house import start_bridge, start_bridge_link, stop_bridge
from bambi_fw.px4.launcher import Px4Sitl


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "bambi_fw", *args]


def ulog_tracking(ulog: Path | None, t0: float, t1: float) -> dict[str, Any]:
    """Eq. 2.8 error from PX4's ULog over [t0, t1] s of PX4 time: vehicle_local_position vs
    vehicle_local_position_setpoint (the setpoint mc_pos_control executed)."""
    if ulog is None or not (math.isfinite(t0) and math.isfinite(t1)):
        return {"n": 0}
    from pyulog import ULog

    u = ULog(str(ulog), ["vehicle_local_position", "vehicle_local_position_setpoint"])
    d = {x.name: x.data for x in u.data_list}
    if len(d) < 2:
        return {"n": 0}
    lp, sp = d["vehicle_local_position"], d["vehicle_local_position_setpoint"]
    ts = sp["timestamp"] * 1e-6
    sel = (ts >= t0) & (ts <= t1) & np.isfinite(sp["x"]) & np.isfinite(sp["y"])
    if not sel.any():
        return {"n": 0}
    tl = lp["timestamp"] * 1e-6
    n = np.interp(ts[sel], tl, lp["x"])
    e = np.interp(ts[sel], tl, lp["y"])
    err = np.hypot(n - sp["x"][sel], e - sp["y"][sel])
    return {"n": int(sel.sum()), "mean_m": float(err.mean()), "std_m": float(err.std()), "min_m": float(err.min()),
            "max_m": float(err.max())}


def ulog_min_reading_airborne(ulog: Path | None, min_agl_m: float = 1.0) -> float | None:
    """Nearest valid reading (m) of PX4's logged obstacle_distance while more than min_agl_m up
    (on the ground the 2D scan plane, 0.1 m above the ground, returns the ground itself)."""
    if ulog is None:
        return None
    from pyulog import ULog

    d = {x.name: x.data for x in ULog(str(ulog), ["obstacle_distance", "vehicle_local_position"]).data_list}
    if len(d) < 2:
        return None
    od, lp = d["obstacle_distance"], d["vehicle_local_position"]
    z = np.interp(od["timestamp"], lp["timestamp"], lp["z"])
    sel = z < -min_agl_m
    dist = np.stack([od[f"distances[{k}]"] for k in range(72)], axis=1)[sel].astype(float)
    v = dist[(dist >= od["min_distance"][sel][:, None]) & (dist <= od["max_distance"][sel][:, None])]
    return float(v.min()) / 100.0 if v.size else None


def fly_mission_px4(cfg: MissionConfig, progress: bool = False) -> dict[str, Any]:
    from bambi_fw.px4.replay import replay

    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    deadline = time.monotonic() + cfg.timeout_s
    px4 = Px4Sitl(workdir=out / "px4", speed=cfg.speed, params={"BF_EN": 1, "BF_PROFILE": 0})
    companion = bridge = None
    res = GcsResult()
    bstats: dict[str, Any] = {}
    # PX4 sends GPS_GLOBAL_ORIGIN only when the EKF origin changes, and the companion does not
    # ask for it: it must be listening on the offboard port before PX4 sets the origin.
    cargs = ["companion", "--connect", px4.ports.offboard_url, "--missions", "1", "--max-wall-s",
             str(cfg.timeout_s), "--json"]
    if cfg.field_path:
        cargs += ["--field", str(cfg.field_path)]
    px4.acquire()
    comp_err = open(out / "companion.stderr.log", "w")
    companion = subprocess.Popen(_cli(*cargs), stdout=subprocess.PIPE, stderr=comp_err, text=True)
    try:
        _wait_bound(px4.ports.offboard_remote, companion, 60.0)
        px4.start()
        start_bridge_link(px4)
        bridge = start_bridge(cfg.world, "spec", cfg.speed, log=out / "bridge.stderr.log")
        res = run_ground_station(px4.ports.gcs_url, cfg.trigger, timeout_s=max(1.0, deadline - time.monotonic()),
                                 abort_at_state=cfg.abort_at_state, progress=progress)
    finally:
        comp_out = _stop(companion, 10.0)
        if bridge is not None:
            bstats = stop_bridge(bridge)
        px4.stop()
    ulogs = px4.ulog_files()
    ulog = ulogs[-1] if ulogs else None
    px4_stats = {"min_lidar_m": bstats.get("min_reading_m"), "realtime_factor": cfg.speed,
                 "pacing_slips": "n/a (PX4 lockstep)", "offboard_failsafes": _offboard_failsafes(res),
                 "bridge": bstats, "console": str(px4.workdir / "console.log")}
    summary = summarise(cfg, res, last_json(comp_out), px4_stats)
    t0, t1 = summary["tracking_window"]["t0_s"], summary["tracking_window"]["t1_s"]
    summary["backend"] = "px4"
    summary["tracking_sitl_log"] = ulog_tracking(ulog, t0, t1)
    summary["tracking_sitl_log"]["min_clearance_whole_flight_m"] = bstats.get("min_clearance_m")
    summary["tracking_sitl_log"]["min_lidar_whole_flight_m"] = bstats.get("min_reading_m")
    summary["tracking_window"]["offboard_share"] = _offboard_share(res, t0, t1)
    summary["files"] = {"px4.ulg": str(ulog)} if ulog else {}
    summary["min_obstacle_distance_airborne_m"] = ulog_min_reading_airborne(ulog)
    if ulog is not None:
        summary["bit_exact"] = replay(ulog).as_dict()
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=str))
    try:
        summary["plots"] = plots(out, res, t0, t1)
    except Exception as exc:  # plots are a convenience; never lose the numbers
        summary["plots_error"] = str(exc)
    text = report(summary)
    text = text.replace("SITL (`bambi-fw sitl`, world", "Patched PX4 SITL (SIH quadrotor, lidar bridge on world", 1)
    text = text.replace("| SITL log (truth vs FCU setpoint) |", "| PX4 ULog (estimate vs mc_pos_control setpoint) |")
    be = summary.get("bit_exact") or {}
    text += (f"\n## PX4 in the loop\n\n- lidar bridge: {bstats.get('scans_sent')} scans at "
             f"{bstats.get('scan_rate_px4_hz')} Hz PX4 time, pose age at send p50/p95/max "
             f"{(bstats.get('latency_wall_ms') or {}).get('p50')}/{(bstats.get('latency_wall_ms') or {}).get('p95')}/"
             f"{(bstats.get('latency_wall_ms') or {}).get('max')} ms wall\n"
             f"- nearest valid reading in PX4's logged obstacle_distance above 1 m AGL: "
             f"{summary['min_obstacle_distance_airborne_m']} m (below, the scan plane sees the ground)\n"
             f"- bit-exact replay of PX4's ULog through the host build: {be.get('replayed')} cycles, "
             f"{be.get('mismatches')} mismatches, {be.get('cycle_gaps')} lost messages\n")
    (out / "report.md").write_text(text)
    return summary


def _wait_bound(port: int, proc: subprocess.Popen[str], timeout_s: float) -> None:
    """Until something has bound 127.0.0.1:port (UDP), i.e. the companion is listening."""
    import socket

    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"companion exited (code {proc.returncode}) before binding UDP {port}")
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return
        finally:
            s.close()
        time.sleep(0.1)
    raise RuntimeError(f"companion did not bind UDP {port} within {timeout_s:g} s")


def _offboard_failsafes(res: GcsResult) -> int:
    """OFFBOARD -> something the companion did not ask for, seen on the wire (failsafe hold/RTL)."""
    n = 0
    for (_, a), (_, b) in zip(res.modes, res.modes[1:]):
        if a == "OFFBOARD" and b in ("AUTO.LOITER", "AUTO.RTL", "AUTO.LAND") and any(
                "failsafe" in t.lower() for _, _, _, t in res.statustexts):
            n += 1
    return n


def _offboard_share(res: GcsResult, t0: float, t1: float) -> float | None:
    """Share of [t0, t1] spent in OFFBOARD according to PX4's HEARTBEAT modes on the wire."""
    if not (math.isfinite(t0) and math.isfinite(t1)) or t1 <= t0 or not res.modes:
        return None
    marks = list(res.modes) + [(t1, "")]
    inside = 0.0
    for (ta, name), (tb, _) in zip(marks, marks[1:]):
        a, b = max(ta, t0), min(tb, t1)
        if b > a and name == "OFFBOARD":
            inside += b - a
    return inside / (t1 - t0)
