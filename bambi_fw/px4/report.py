"""`make px4-demo` / `bambi-fw px4 demo`: every PX4-in-the-loop result in one report.

1. the Bambi mission on the sample field against patched PX4 SITL and, for comparison, the same
   mission on ``bambi-fw sitl`` (tracking table, nearest reading, true clearance, real-time factor);
2. the house approach at 5 m/s with the patch off / thesis2018 / spec (min distance, outcome);
3. the bit-exact replay of every logged cycle of each PX4 ULog through the host build;
4. MAVSDK 4.1 against PX4 SITL; and the build times from the last ``make px4-sitl``.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any

from bambi_fw.px4.house import THESIS_MIN_DISTANCE_M


def _f(v: Any, nd: int = 2) -> str:
    if isinstance(v, float):
        return "n/a" if not math.isfinite(v) else f"{v:.{nd}f}"
    return "n/a" if v is None else str(v)


def house_table(s: dict[str, Any]) -> str:
    rows = ["| case | min measured distance [m] | min true clearance [m] | outcome | replayed cycles | mismatches |",
            "|---|---:|---:|---|---:|---:|"]
    bad = [r["case"] for r in s["results"] if not r.get("bridge_covered_flight", True)]
    for r in s["results"]:
        rp = r.get("replay") or {}
        rows.append(f"| {r['case']} | {_f(r.get('min_measured_distance_m'))} | {_f(r.get('min_clearance_m'))} | "
                    f"{r.get('outcome')} | {rp.get('replayed')} | {rp.get('mismatches')} |")
    if bad:
        rows.append(f"\nNOT VALID (the lidar bridge ended before the flight did): {', '.join(bad)}")
    return "\n".join(rows)


def thesis_verdict(s: dict[str, Any]) -> str:
    t = next((r for r in s["results"] if r["profile"] == "thesis2018"), None)
    if t is None or t.get("min_measured_distance_m") is None:
        return "thesis2018 not flown"
    d = float(t["min_measured_distance_m"])
    same = abs(d - THESIS_MIN_DISTANCE_M) <= 0.15
    return (f"thesis2018 on PX4's real position controller: nearest reading {d:.2f} m vs the thesis's "
            f"{THESIS_MIN_DISTANCE_M} m (filter off): {'reproduced (within 0.15 m)' if same else 'not reproduced'}")


def _mission_rows(px4: dict[str, Any], sitl: dict[str, Any]) -> str:
    def g(s: dict[str, Any], *path: str) -> Any:
        for p in path:
            s = s.get(p, {}) if isinstance(s, dict) else {}
        return s if s != {} else None

    rows = [("mission completed, landed and disarmed",
             f"{px4.get('completed')} / {px4.get('landed_disarmed')}", f"{sitl.get('completed')} / {sitl.get('landed_disarmed')}")]
    for k in ("n", "mean_m", "std_m", "max_m"):
        rows.append((f"tracking (wire) {k}", _f(g(px4, "tracking_wire", k), 3), _f(g(sitl, "tracking_wire", k), 3)))
    for k in ("mean_m", "max_m"):
        rows.append((f"tracking (autopilot log) {k}", _f(g(px4, "tracking_sitl_log", k), 3),
                     _f(g(sitl, "tracking_sitl_log", k), 3)))
    rows += [("nearest OBSTACLE_DISTANCE reading at the ground station [m]", _f(px4.get("min_obstacle_distance_wire_m")),
              _f(sitl.get("min_obstacle_distance_wire_m"))),
             ("nearest true clearance, whole flight [m]", _f(g(px4, "tracking_sitl_log", "min_clearance_whole_flight_m")),
              _f(g(sitl, "tracking_sitl_log", "min_clearance_whole_flight_m"))),
             ("real-time factor (wire)", _f(px4.get("realtime_factor_wire")), _f(sitl.get("realtime_factor_wire"))),
             ("OFFBOARD share of the coverage flight", _f(g(px4, "tracking_window", "offboard_share"), 3),
              _f(g(sitl, "tracking_window", "offboard_share"), 3)),
             ("wall time of the ground station [s]", _f(px4.get("gcs_wall_s"), 0), _f(sitl.get("gcs_wall_s"), 0))]
    return "\n".join(["| | patched PX4 SITL | bambi-fw sitl |", "|---|---:|---:|"] +
                     [f"| {a} | {b} | {c} |" for a, b, c in rows])


def run_demo(out: Path, speed: float = 4.0, smoke: bool = False) -> dict[str, Any]:
    from bambi_fw.cli.mission import demo_trigger
    from bambi_fw.gcs.mission import MissionConfig, fly_mission
    from bambi_fw.px4.build import default_config
    from bambi_fw.px4.house import HouseConfig, run_all
    from bambi_fw.px4.mavsdk_flight import fly

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.monotonic()
    s: dict[str, Any] = {"speed": speed, "smoke": smoke}
    bj = default_config().build_dir / "bambi_build.json"
    s["build"] = json.loads(bj.read_text()) if bj.exists() else None
    from bambi_fw.gcs import TriggerParams

    trig = TriggerParams(*demo_trigger())
    m_px4 = fly_mission(MissionConfig(out=out / "mission-px4", speed=speed, world="field-house", trigger=trig,
                                      timeout_s=1500.0, backend="px4"))
    m_sitl = fly_mission(MissionConfig(out=out / "mission-sitl", speed=speed, world="field-house", trigger=trig,
                                       timeout_s=1500.0))
    s["mission_px4"] = {k: v for k, v in m_px4.items() if k not in ("statustexts", "states_wire")}
    s["mission_sitl"] = {k: v for k, v in m_sitl.items() if k not in ("statustexts", "states_wire")}
    house = run_all(HouseConfig(out=out / "house", speed=speed))
    s["house"] = house
    s["mavsdk"] = fly(out / "mavsdk", speed=speed)
    be = [("mission", (m_px4.get("bit_exact") or {}))] + [
        (f"house: {r['case']}", r.get("replay") or {}) for r in house["results"]]
    s["bit_exact"] = [{"run": n, **{k: b.get(k) for k in ("cycles", "replayed", "ingests", "mismatches",
                                                          "cycle_gaps", "nonzero_thrust_cycles", "modified_cycles",
                                                          "first_mismatch")}}
                      for n, b in be]
    s["wall_s"] = round(time.monotonic() - t0, 1)
    s["ok"] = overall_ok(s)
    (out / "summary.json").write_text(json.dumps(s, indent=2, default=str))
    (out / "report.md").write_text(report(s))
    return s


def overall_ok(s: dict[str, Any]) -> bool:
    """Mission flown and landed on PX4, MAVSDK ok, and every run with the module on replayed
    (cycles > 0) without a mismatch (the patch-off run has no module cycles to replay)."""
    m = s["mission_px4"]
    on = [r for r in s["bit_exact"] if r["run"] != "house: patch off"]
    return bool(m.get("completed") and m.get("landed_disarmed") and (s.get("mavsdk") or {}).get("ok")
                and all(r.get("mismatches") == 0 and (r.get("replayed") or 0) > 0 for r in on)
                and all(r.get("mismatches") == 0 for r in s["bit_exact"]))


def report(s: dict[str, Any]) -> str:
    b = s.get("build") or {}
    px4, sitl = s["mission_px4"], s["mission_sitl"]
    bridge = (px4.get("sitl") or {}).get("bridge") or {}
    lat = bridge.get("latency_wall_ms") or {}
    be_rows = "\n".join(f"| {r['run']} | {r['cycles']} | {r['replayed']} | {r['ingests']} | {r.get('modified_cycles')} | "
                        f"{r['cycle_gaps']} | **{r['mismatches']}** | {json.dumps(r['first_mismatch']) if r['first_mismatch'] else '-'} |"
                        for r in s["bit_exact"])
    mv = s.get("mavsdk") or {}
    steps = " -> ".join(st["step"] for st in mv.get("steps", []))
    return f"""# PX4 in the loop: the avoidance patch in real PX4 SITL (SIH)

All runs at PX4_SIM_SPEED_FACTOR {s['speed']:g} (lockstep), on 127.0.0.1, one PX4 instance at a time.
Overall: **{'ok' if s['ok'] else 'NOT ok'}** ({s['wall_s']:.0f} s wall).

## Build (`make px4-sitl`, last run)

{b.get('target')} from {b.get('origin')}: {b.get('build_s')} s at -j{b.get('jobs')} (ccache hits {b.get('ccache_hits')},
misses {b.get('ccache_misses')}).

## The Bambi mission on the sample field (world field-house), companion unchanged

{_mission_rows(px4, sitl)}

Lidar bridge on PX4: {bridge.get('scans_sent')} OBSTACLE_DISTANCE at {bridge.get('scan_rate_px4_hz')} Hz (PX4 time); pose age
at send (ODOMETRY received -> scan sent) p50 {lat.get('p50')} ms, p95 {lat.get('p95')} ms, max {lat.get('max')} ms wall
(p95 {bridge.get('latency_px4_ms_p95')} ms of PX4 time).

## House approach at 5 m/s in OFFBOARD (thesis figs. 3.3-3.5)

{house_table(s['house'])}

{thesis_verdict(s['house'])}

## In-flight bit-exact check (every logged cycle of PX4's ULog through the host build)

| run | cycles logged | replayed | scans ingested | cycles the module changed the setpoint | lost messages | mismatches | first mismatch |
|---|---:|---:|---:|---:|---:|---:|---|
{be_rows}

## MAVSDK {mv.get('mavsdk')} in process against PX4 SITL

{'ok' if mv.get('ok') else 'FAILED: ' + str(mv.get('error'))}: {steps} ({mv.get('wall_s')} s wall)
"""
