"""The whole mission as separate processes: SITL, companion, and this ground station.

``fly_mission`` starts ``bambi-fw sitl`` (OS-assigned UDP port on 127.0.0.1) and
``bambi-fw companion`` as subprocesses, runs the ground-station script here, stops the
processes, and writes report.md, summary.json and plots next to the SITL's ULog/CSV/tlog.
"""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from bambi_fw.gcs.station import GcsResult, TriggerParams, run_ground_station


@dataclass(frozen=True)
class MissionConfig:
    """One mission run. speed: SITL time factor; timeout_s: wall-clock bound of the whole run."""

    out: Path
    speed: float = 10.0
    world: str = "field-house"
    field_path: Path | None = None
    trigger: TriggerParams = TriggerParams()
    timeout_s: float = 600.0
    abort_at_state: str | None = None


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "bambi_fw", *args]


def fly_mission(cfg: MissionConfig, progress: bool = False) -> dict[str, Any]:
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    port_file = out / "sitl.port"
    port_file.unlink(missing_ok=True)
    deadline = time.monotonic() + cfg.timeout_s
    sitl = subprocess.Popen(_cli("sitl", "--connect", "udpin:127.0.0.1:0", "--speed", str(cfg.speed),
                                 "--world", cfg.world, "--out", str(out), "--port-file", str(port_file),
                                 "--max-wall-s", str(cfg.timeout_s + 5), "--json"),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    companion = None
    res = GcsResult()
    try:
        while not port_file.exists() or not port_file.read_text().strip():
            if time.monotonic() > deadline - cfg.timeout_s + 60 or sitl.poll() is not None:
                raise RuntimeError(f"SITL did not start: {sitl.stderr.read() if sitl.stderr else ''}")
            time.sleep(0.05)
        url = f"udpout:127.0.0.1:{int(port_file.read_text())}"
        cargs = ["companion", "--connect", url, "--missions", "1", "--max-wall-s", str(cfg.timeout_s), "--json"]
        if cfg.field_path:
            cargs += ["--field", str(cfg.field_path)]
        companion = subprocess.Popen(_cli(*cargs), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        res = run_ground_station(url, cfg.trigger, timeout_s=max(1.0, deadline - time.monotonic()),
                                 abort_at_state=cfg.abort_at_state, progress=progress)
    finally:
        comp_status = _stop(companion, 10.0)
        sitl_out = _stop(sitl, 10.0)
    summary = summarise(cfg, res, _last_json(comp_status), _last_json(sitl_out))
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=str))
    try:
        summary["plots"] = plots(out, res)
    except Exception as exc:  # plots are a convenience; never lose the numbers
        summary["plots_error"] = str(exc)
    (out / "report.md").write_text(report(summary))
    return summary


def _stop(p: subprocess.Popen[str] | None, timeout_s: float) -> str:
    if p is None:
        return ""
    if p.poll() is None:
        p.terminate()
    try:
        so, _ = p.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        p.kill()
        so, _ = p.communicate(timeout=5)
    return so or ""


def _last_json(text: str) -> dict[str, Any]:
    for line in reversed(text.strip().splitlines()):
        try:
            v = json.loads(line)
            if isinstance(v, dict):
                return v
        except json.JSONDecodeError:
            continue
    return {}


def sitl_csv_tracking(path: Path, t0: float, t1: float) -> dict[str, Any]:
    """Eq. 2.8 error and the minimum true clearance from the SITL's CSV over [t0, t1]."""
    if not path.exists() or not (math.isfinite(t0) and math.isfinite(t1)):
        return {"n": 0}
    with open(path) as f:
        rows = list(csv.DictReader(f))
    a = np.array([[float(r["t_s"]), float(r["pos_n"]), float(r["pos_e"]), float(r["pos_sp_n"]),
                   float(r["pos_sp_e"]), float(r["clearance"]), float(r["lidar_min"])] for r in rows])
    sel = (a[:, 0] >= t0) & (a[:, 0] <= t1) & np.isfinite(a[:, 3])
    if not sel.any():
        return {"n": 0}
    e = np.hypot(a[sel, 1] - a[sel, 3], a[sel, 2] - a[sel, 4])
    fl = np.isfinite(a[:, 5])
    return {"n": int(sel.sum()), "mean_m": float(e.mean()), "std_m": float(e.std()), "min_m": float(e.min()),
            "max_m": float(e.max()), "min_clearance_whole_flight_m": float(np.nanmin(a[fl, 5])) if fl.any() else None,
            "min_lidar_whole_flight_m": float(np.nanmin(a[:, 6])) if np.isfinite(a[:, 6]).any() else None}


def summarise(cfg: MissionConfig, res: GcsResult, comp: dict[str, Any], sitl: dict[str, Any]) -> dict[str, Any]:
    t0, t1 = res.window("COVERAGE_FLIGHT", "LANDING")
    out = Path(cfg.out)
    return {
        "completed": res.completed, "landed_disarmed": res.landed_disarmed, "ack_result": res.ack_result,
        "states": res.states, "modes": res.modes,
        "tracking_wire": res.tracking(), "tracking_sitl_log": sitl_csv_tracking(out / "sitl.csv", t0, t1),
        "min_obstacle_distance_wire_m": res.min_obstacle_m if math.isfinite(res.min_obstacle_m) else None,
        "obstacle_messages": res.obstacle_messages,
        "realtime_factor_wire": res.realtime_factor, "gcs_wall_s": res.wall_s,
        "sitl": sitl, "companion": {k: v for k, v in comp.items() if k != "history"},
        "config": {"speed": cfg.speed, "world": cfg.world, "field": str(cfg.field_path or "sample field"),
                   "trigger": cfg.trigger.__dict__},
        "files": {n: str(out / n) for n in ("sitl.ulg", "sitl.csv", "sitl.tlog") if (out / n).exists()},
        "statustexts": res.statustexts,
    }


def plots(out: Path, res: GcsResult) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = []
    a = np.array(res.track) if res.track else np.zeros((0, 7))
    t0, t1 = res.window("COVERAGE_FLIGHT", "LANDING")
    fig, ax = plt.subplots(figsize=(8, 7))
    if a.size:
        sel = (a[:, 0] >= t0) & (a[:, 0] <= t1)
        ax.plot(a[:, 5], a[:, 4], "k-", lw=0.7, label="setpoint (POSITION_TARGET_LOCAL_NED)")
        ax.plot(a[:, 2], a[:, 1], "r-", lw=0.7, alpha=0.8, label="vehicle (LOCAL_POSITION_NED)")
        ax.plot(a[sel, 2], a[sel, 1], "b-", lw=0.4, alpha=0.4, label="coverage flight")
    from bambi_fw.mavlink.sitl import make_world

    try:
        w = make_world(str(json.loads((out / "summary.json").read_text())["config"]["world"]))
        for b in w.boxes:
            fp = b.footprint_ne()
            ax.fill(fp[:, 1], fp[:, 0], color="0.6", alpha=0.6)
    except Exception:
        pass
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title("Mission over MAVLink (NED about GPS_GLOBAL_ORIGIN), house in grey")
    fig.tight_layout()
    files.append(str(out / "mission_xy.png"))
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)
    if a.size:
        fig, ax = plt.subplots(figsize=(10, 4))
        e = np.hypot(a[:, 1] - a[:, 4], a[:, 2] - a[:, 5])
        ax.plot(a[:, 0], e, lw=0.6)
        ax.axvspan(t0, t1, color="g", alpha=0.1, label="coverage flight")
        ax.set_xlabel("autopilot time [s]")
        ax.set_ylabel("2D error |p - p_sp| [m]")
        ax.grid(alpha=0.3)
        ax.legend()
        fig.tight_layout()
        files.append(str(out / "mission_error.png"))
        fig.savefig(files[-1], dpi=110)
        plt.close(fig)
    return files


def _fmt(v: Any) -> str:
    return f"{v:.3f}" if isinstance(v, float) else str(v)


def report(s: dict[str, Any]) -> str:
    tw, tl = s["tracking_wire"], s["tracking_sitl_log"]
    rows = "\n".join(f"| {k} | {_fmt(tw.get(k))} | {_fmt(tl.get(k))} |" for k in ("n", "mean_m", "std_m", "min_m", "max_m"))
    sitl = s.get("sitl", {})
    states = " -> ".join(st for _, st in s["states"])
    return f"""# Bambi mission over MAVLink

SITL (`bambi-fw sitl`, world `{s['config']['world']}`, {s['config']['speed']}x), companion
(`bambi-fw companion`) and this ground station as separate processes on 127.0.0.1 (UDP).
Mission completed: **{s['completed']}**, landed and disarmed: **{s['landed_disarmed']}**.

Companion states: {states}

## Tracking during COVERAGE_FLIGHT (eq. 2.8, 2D |p - p_sp|, metres)

| stat | from the wire (LOCAL_POSITION_NED vs POSITION_TARGET_LOCAL_NED) | SITL log (truth vs FCU setpoint) |
|---|---:|---:|
{rows}

## Obstacles

- nearest valid OBSTACLE_DISTANCE reading received by the ground station: **{_fmt(s['min_obstacle_distance_wire_m'])} m**
  ({s['obstacle_messages']} messages)
- nearest true clearance in the SITL log (whole flight): {_fmt(tl.get('min_clearance_whole_flight_m'))} m;
  SITL's own minimum lidar reading: {_fmt(sitl.get('min_lidar_m'))} m

## Speed

Real-time factor over UDP: {_fmt(s['realtime_factor_wire'])} (autopilot time seen by the ground station /
wall time); SITL loop: {_fmt(sitl.get('realtime_factor'))}.

## Files

{chr(10).join(f'- `{v}`' for v in s['files'].values())}
{chr(10).join(f'- `{p}`' for p in s.get('plots', []))}
"""
