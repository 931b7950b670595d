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

from bambi_fw.companion.supervisor import last_json
from bambi_fw.gcs.station import GcsResult, TriggerParams, run_ground_station


@dataclass(frozen=True)
class MissionConfig:
    """One mission run. speed: SITL time factor (with lockstep: its cap); timeout_s: wall-clock
    bound of the whole run; lockstep: the SITL's time advances only when the companion has
    answered each step (bambi-fw sitl/companion --lockstep), so the run is the same on a
    loaded machine."""

    out: Path
    speed: float = 4.0
    world: str = "field-house"
    field_path: Path | None = None
    trigger: TriggerParams = TriggerParams()
    timeout_s: float = 600.0
    abort_at_state: str | None = None
    #: "sitl" (bambi-fw sitl) or "px4" (patched PX4 SITL, see bambi_fw.px4.mission)
    backend: str = "sitl"
    lockstep: bool = False


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "bambi_fw", *args]


def fly_mission(cfg: MissionConfig, progress: bool = False) -> dict[str, Any]:
    if cfg.backend == "px4":
        from bambi_fw.px4.mission import fly_mission_px4

        return fly_mission_px4(cfg, progress)
    if cfg.backend != "sitl":
        raise ValueError(f"backend: {cfg.backend!r} is not 'sitl' or 'px4'")
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    port_file = out / "sitl.port"
    port_file.unlink(missing_ok=True)
    deadline = time.monotonic() + cfg.timeout_s
    sitl = subprocess.Popen(_cli("sitl", "--connect", "udpin:127.0.0.1:0", "--speed", str(cfg.speed),
                                 "--world", cfg.world, "--out", str(out), "--port-file", str(port_file),
                                 "--max-wall-s", str(cfg.timeout_s + 5), "--json",
                                 *(["--lockstep"] if cfg.lockstep else [])),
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
        if cfg.lockstep:
            cargs += ["--lockstep"]
        companion = subprocess.Popen(_cli(*cargs), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        res = run_ground_station(url, cfg.trigger, timeout_s=max(1.0, deadline - time.monotonic()),
                                 abort_at_state=cfg.abort_at_state, progress=progress)
    finally:
        comp_status = _stop(companion, 10.0)
        sitl_out = _stop(sitl, 10.0)
    summary = summarise(cfg, res, last_json(comp_status), last_json(sitl_out))
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=str))
    try:
        summary["plots"] = plots(out, res, summary["tracking_window"]["t0_s"], summary["tracking_window"]["t1_s"])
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


def tracking_window(comp: dict[str, Any], res: GcsResult) -> tuple[float, float, str]:
    """The coverage flight, COVERAGE_FLIGHT -> LANDING (or the abort), in autopilot time (s).

    From the most robust source that has it: the companion's own state log (its exit status,
    exact, nothing lost on UDP), else the BB_<STATE> STATUSTEXTs, else the companion's
    HEARTBEAT states (1 Hz wall, so coarse)."""
    ends = ("LANDING", "MISSION_CANCELLING_RTL")
    for source, seq in (("companion state log", [(float(t), str(st)) for t, st in comp.get("history") or []]),
                        ("ground station STATUSTEXT", list(res.states)),
                        ("companion HEARTBEAT", [(t, st) for t, st, _ in res.companion_heartbeats])):
        t0 = next((t for t, st in seq if st == "COVERAGE_FLIGHT"), math.nan)
        t1 = next((t for t, st in seq if st in ends and t >= t0), math.nan)
        if math.isfinite(t0) and math.isfinite(t1):
            return t0, t1, source
    return math.nan, math.nan, "none"


def offboard_share(path: Path, t0: float, t1: float) -> float | None:
    """Share of the SITL's log rows in [t0, t1] s flown in OFFBOARD (the SITL's own mode)."""
    if not path.exists() or not (math.isfinite(t0) and math.isfinite(t1)):
        return None
    with open(path) as f:
        modes = [r["mode"] for r in csv.DictReader(f) if t0 <= float(r["t_s"]) <= t1]
    return sum(m == "OFFBOARD" for m in modes) / len(modes) if modes else None


def summarise(cfg: MissionConfig, res: GcsResult, comp: dict[str, Any], sitl: dict[str, Any]) -> dict[str, Any]:
    t0, t1, source = tracking_window(comp, res)
    out = Path(cfg.out)
    history = [(float(t), str(st)) for t, st in comp.get("history") or []]
    completed = res.completed or int(comp.get("missions_completed", 0) or 0) >= 1
    return {
        "completed": completed, "landed_disarmed": res.landed_disarmed, "ack_result": res.ack_result,
        "states": history or res.states, "states_wire": res.states, "modes": res.modes,
        "tracking_window": {"t0_s": t0, "t1_s": t1, "source": source,
                            "offboard_share": offboard_share(out / "sitl.csv", t0, t1)},
        "tracking_wire": res.tracking_between(t0, t1),
        "tracking_sitl_log": sitl_csv_tracking(out / "sitl.csv", t0, t1),
        "min_obstacle_distance_wire_m": res.min_obstacle_m if math.isfinite(res.min_obstacle_m) else None,
        "obstacle_messages": res.obstacle_messages,
        "realtime_factor_wire": res.realtime_factor, "gcs_wall_s": res.wall_s,
        "sitl": sitl, "companion": {k: v for k, v in comp.items() if k != "history"},
        "config": {"speed": cfg.speed, "world": cfg.world, "field": str(cfg.field_path or "sample field"),
                   "trigger": cfg.trigger.__dict__},
        "files": {n: str(out / n) for n in ("sitl.ulg", "sitl.csv", "sitl.tlog") if (out / n).exists()},
        "statustexts": res.statustexts,
        "scenario": scenario(cfg),
    }


def scenario(cfg: MissionConfig) -> dict[str, Any]:
    """What was flown, for the report: world notes and the trigger's altitudes."""
    from bambi_fw.mavlink.sitl import make_world

    w = make_world(cfg.world)
    tr = cfg.trigger
    notes = {k: v for k, v in w.notes.items() if isinstance(v, (int, float, str, tuple, list))}
    return {"world": cfg.world, "world_notes": notes, "scan_alt_m": tr.scan_alt_m,
            "return_alt_m": tr.takeoff_alt_m, "ortho_alt_amsl_m": tr.ortho_alt_amsl_m}


def plots(out: Path, res: GcsResult, t0: float, t1: float) -> list[str]:
    """mission_xy.png (track over the world) and mission_error.png (2D error vs time); [t0, t1]
    is the coverage flight in autopilot time, s."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = []
    a = np.array(res.track) if res.track else np.zeros((0, 7))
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
    house = _house_plot(out, a, plt)
    if house:
        files.append(house)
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


def _house_plot(out: Path, a: np.ndarray, plt: Any) -> str | None:
    """mission_house.png: the flight near the world's boxes (wire setpoint and position, and the
    SITL's true path with the point of least clearance), NED about the origin, m."""
    from bambi_fw.mavlink.sitl import make_world

    try:
        w = make_world(str(json.loads((out / "summary.json").read_text())["config"]["world"]))
    except Exception:
        return None
    if not w.boxes:
        return None
    fps = [np.asarray(b.footprint_ne()) for b in w.boxes]
    c = np.vstack(fps).mean(axis=0)
    r = 25.0
    fig, ax = plt.subplots(figsize=(7, 7))
    for fp in fps:
        ax.fill(fp[:, 1], fp[:, 0], color="0.6", alpha=0.6)
    if a.size:
        near = np.hypot(a[:, 1] - c[0], a[:, 2] - c[1]) < r
        ax.plot(a[near, 5], a[near, 4], "k.", ms=1, label="setpoint (wire)")
        ax.plot(a[near, 2], a[near, 1], "r.", ms=1, alpha=0.6, label="vehicle (wire)")
    csvp = out / "sitl.csv"
    if csvp.exists():
        with open(csvp) as f:
            rows = [(float(q["pos_n"]), float(q["pos_e"]), float(q["pos_d"]), float(q["clearance"]))
                    for q in csv.DictReader(f)]
        t = np.array(rows) if rows else np.zeros((0, 4))
        if t.size:
            near = np.hypot(t[:, 0] - c[0], t[:, 1] - c[1]) < r
            ax.plot(np.where(near, t[:, 1], np.nan), np.where(near, t[:, 0], np.nan), "b-", lw=0.8, alpha=0.7,
                    label="vehicle (SITL truth)")
            fin = np.isfinite(t[:, 3]) & near
            if fin.any():
                k = int(np.argmin(np.where(fin, t[:, 3], np.inf)))
                ax.plot(t[k, 1], t[k, 0], "mo", label=f"least clearance {t[k, 3]:.2f} m at {-t[k, 2]:.1f} m AGL")
    ax.set_xlim(c[1] - r, c[1] + r)
    ax.set_ylim(c[0] - r, c[0] + r)
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.legend(loc="best", fontsize=8)
    ax.set_title("Near the house (grey: walls and roof footprints)")
    fig.tight_layout()
    path = str(out / "mission_house.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _fmt(v: Any) -> str:
    return f"{v:.3f}" if isinstance(v, float) else str(v)


def report(s: dict[str, Any]) -> str:
    """report.md from summarise()'s dict."""
    tw, tl = s["tracking_wire"], s["tracking_sitl_log"]
    win = s["tracking_window"]
    rows = "\n".join(f"| {k} | {_fmt(tw.get(k))} | {_fmt(tl.get(k))} |"
                     for k in ("n", "mean_m", "std_m", "min_m", "max_m"))
    sitl = s.get("sitl", {})
    comp = s.get("companion", {})
    fc = comp.get("fc", {}) if isinstance(comp.get("fc"), dict) else {}
    sc = s.get("scenario", {})
    wn = sc.get("world_notes", {})
    states = " -> ".join(st for _, st in s["states"])
    if sc.get("world") == "field-house":
        scen = (f"Sample field, coverage at {_fmt(sc.get('scan_alt_m'))} m AGL (wider lanes keep the flight short), "
                f"return leg flown low at the returning altitude {_fmt(sc.get('return_alt_m'))} m (reached 60 m "
                f"before home, below house_1's {_fmt(wn.get('wall_height_m'))} m walls); house_1 moved sideways "
                f"from its Gazebo pose by {tuple(round(x, 2) for x in wn.get('shift_ned_m', ()))} m (NED) so that "
                f"its nearest wall is {_fmt(wn.get('clearance_to_leg_m'))} m from the planned leg: in the lidar's "
                "range, so the module acts while the vehicle passes.")
    else:
        scen = f"World `{sc.get('world')}`, coverage at {_fmt(sc.get('scan_alt_m'))} m AGL."
    return f"""# Bambi mission over MAVLink

SITL (`bambi-fw sitl`, world `{s['config']['world']}`, {s['config']['speed']}x), companion
(`bambi-fw companion`) and this ground station as separate processes on 127.0.0.1 (UDP).
Mission completed: **{s['completed']}**, landed and disarmed: **{s['landed_disarmed']}**.

Scenario: {scen}

Companion states: {states}

## Tracking during COVERAGE_FLIGHT (eq. 2.8, 2D |p - p_sp|, metres)

Window: autopilot time {_fmt(win.get('t0_s'))} s to {_fmt(win.get('t1_s'))} s (from the {win.get('source')};
share of it in OFFBOARD according to the SITL: {_fmt(win.get('offboard_share'))}).

| stat | from the wire (LOCAL_POSITION_NED vs POSITION_TARGET_LOCAL_NED) | SITL log (truth vs FCU setpoint) |
|---|---:|---:|
{rows}

## Obstacles

- nearest valid OBSTACLE_DISTANCE reading received by the ground station: **{_fmt(s['min_obstacle_distance_wire_m'])} m**
  ({s['obstacle_messages']} messages)
- nearest true clearance (vehicle centre to obstacle surface) in the SITL log, whole flight:
  {_fmt(tl.get('min_clearance_whole_flight_m'))} m; SITL's own minimum lidar reading: {_fmt(sitl.get('min_lidar_m'))} m

## Link and pacing

- Real-time factor over UDP: {_fmt(s['realtime_factor_wire'])} (autopilot time seen by the ground station /
  wall time); SITL loop: {_fmt(sitl.get('realtime_factor'))}; pace slips (SITL behind by more than
  0.1 s simulated, re-anchored instead of bursting): {sitl.get('pacing_slips')}
- OFFBOARD failsafes (setpoints older than COM_OF_LOSS_T): {sitl.get('offboard_failsafes')}; seen and
  handled by the companion: {fc.get('offboard_losses')}; trajectory clock paused (vehicle behind): {_fmt(fc.get('paused_s'))} s
- stale-obstacle events flagged by the companion: {comp.get('stale_obstacle_events')}

## Files

{chr(10).join(f'- `{v}`' for v in s['files'].values())}
{chr(10).join(f'- `{p}`' for p in s.get('plots', []))}
"""
