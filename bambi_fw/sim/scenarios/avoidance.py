"""Scenario ``avoidance``: fly at 5 m/s towards house_1 with the module in the loop (figs. 3.3-3.5).

The vehicle starts 32 m before the house centre on the line from the world origin (where the
thesis's Iris took off) through the house, at 2 m AGL (below the 3.5 m eaves, so the 2D scan
sees the walls), and is sent to a goal 20 m behind the house as PX4's AUTO modes do: position
setpoint at the goal with the horizontal speed limited to the 5 m/s cruise speed
(MPC_XY_CRUISE), so the position controller keeps pulling towards the wall.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bambi_fw.sim.params import FcuParams, LidarConvention, LidarParams, SimParams
from bambi_fw.sim.scenarios._report import (
    exit_label, md_table, out_dir, pyplot, write_report, write_summary,
)
from bambi_fw.sim.setpoints import Setpoint
from bambi_fw.sim.simulator import SimResult, Simulator, avoidance_params_for
from bambi_fw.sim.world import World, house_world

#: thesis ch. III §6: minimum measured distance in the house manoeuvre
THESIS_MIN_DISTANCE_M = {"filter_off": 1.42, "filter_on": 0.96}
GOAL_MIN_DISTANCE_M = 2.0

#: spec-profile settings chosen with this scenario (see report): gain, filter, approach term
TUNED_SPEC = {"gain": 1.5, "filter_cutoff_hz": 3.0, "approach_gain": 1.0}


@dataclass(frozen=True)
class AvoidanceConfig:
    """Avoidance scenario settings (speeds m/s, distances m, time s)."""

    speed_m_s: float = 5.0
    altitude_agl_m: float = 2.0
    start_before_center_m: float = 32.0
    goal_behind_center_m: float = 20.0
    duration_s: float = 30.0
    approach_offset_deg: float = 0.0
    robustness_offsets_deg: tuple[float, ...] = (-45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0)
    params: SimParams = field(default_factory=SimParams)


@dataclass(frozen=True)
class Case:
    name: str
    profile: str | None  # None = no module
    convention: str = "spec"
    gain: float | None = None
    filter_cutoff_hz: float = 0.0
    approach_gain: float = 0.0
    lidar: str = "rplidar"


def cases() -> list[Case]:
    t = TUNED_SPEC
    return [
        Case("no module", None, "original"),
        Case("thesis2018, filter off", "thesis2018", "original"),
        Case("spec defaults, filter off", "spec"),
        Case("spec defaults, filter 3 Hz", "spec", filter_cutoff_hz=3.0),
        Case("spec tuned, filter off", "spec", gain=t["gain"], approach_gain=t["approach_gain"]),
        Case("spec tuned, filter 3 Hz", "spec", gain=t["gain"], filter_cutoff_hz=t["filter_cutoff_hz"],
             approach_gain=t["approach_gain"]),
        # one revolution per 0.36 s: a 3 Hz cutoff is above Nyquist, so the filter stays off
        Case("spec tuned, filter off, Benewake stepper", "spec", gain=t["gain"],
             approach_gain=t["approach_gain"], lidar="benewake"),
    ]


def geometry(cfg: AvoidanceConfig, world: World) -> dict[str, Any]:
    c = np.array(world.notes["house_center_ned_m"], dtype=float)
    base = math.atan2(c[1], c[0]) + math.radians(cfg.approach_offset_deg)
    u = np.array([math.cos(base), math.sin(base)])
    return {"center": c, "u": u, "heading": base, "start": c - cfg.start_before_center_m * u,
            "goal": c + cfg.goal_behind_center_m * u}


def fly(cfg: AvoidanceConfig, case: Case, world: World | None = None) -> tuple[SimResult, dict[str, Any]]:
    world = world or house_world()
    g = geometry(cfg, world)
    lidar = (LidarParams.rplidar_thesis(case.convention) if case.lidar == "rplidar"
             else LidarParams.benewake_stepper(LidarConvention.SPEC))
    fcu = FcuParams(**{**cfg.params.fcu.__dict__, "xy_vel_max_m_s": cfg.speed_m_s})
    p = SimParams(vehicle=cfg.params.vehicle, fcu=fcu, lidar=lidar, env=cfg.params.env)
    av = None
    if case.profile is not None:
        kw: dict[str, Any] = {"profile": case.profile, "filter_cutoff_hz": case.filter_cutoff_hz,
                              "approach_gain": case.approach_gain,
                              "filter_sample_rate_hz": lidar.scan_rate_hz}
        if case.gain is not None:
            kw["gain"] = case.gain
        av = avoidance_params_for(p.fcu, p.vehicle, **kw)
    alt = -cfg.altitude_agl_m
    sim = Simulator(p, world, av, (g["start"][0], g["start"][1], alt), start_yaw_rad=g["heading"])
    sim.set_setpoint(Setpoint(pos_ned_m=(g["goal"][0], g["goal"][1], alt), yaw_rad=g["heading"]))
    r = sim.run(None, cfg.duration_s)
    return r, evaluate(r, g, p.vehicle.radius_m)


def evaluate(r: SimResult, g: dict[str, Any], radius_m: float) -> dict[str, Any]:
    L = r.log
    clr = L["clearance"]
    i = int(np.nanargmin(clr))
    d_goal = np.hypot(L["pos_n"] - g["goal"][0], L["pos_e"] - g["goal"][1])
    reached = np.nonzero(d_goal < 1.0)[0]
    mag = np.hypot(L["avoid_n"], L["avoid_e"])
    lid = L["lidar_min"]
    return {
        "exit_status": r.exit_status.name,
        "min_measured_distance_m": float(np.nanmin(lid)) if np.isfinite(lid).any() else None,
        "min_clearance_m": float(clr[i]),
        "min_gap_m": float(clr[i] - radius_m),
        "t_closest_s": float(L["t_s"][i]),
        "reached_goal": bool(reached.size > 0),
        "time_to_goal_s": float(L["t_s"][reached[0]]) if reached.size else None,
        "max_abs_roll_deg": float(np.degrees(np.nanmax(np.abs(L["roll"])))),
        "max_abs_pitch_deg": float(np.degrees(np.nanmax(np.abs(L["pitch"])))),
        "peak_avoidance_thrust": float(np.nanmax(mag)),
        "lidar_scans": r.lidar_scans,
    }


def run(cfg: AvoidanceConfig | None = None) -> tuple[dict[str, Any], dict[str, SimResult]]:
    cfg = cfg or AvoidanceConfig()
    world = house_world()
    results: dict[str, SimResult] = {}
    metrics: dict[str, Any] = {}
    for case in cases():
        r, m = fly(cfg, case, world)
        results[case.name] = r
        metrics[case.name] = {**m, "profile": case.profile, "convention": case.convention,
                              "lidar": case.lidar, "gain": case.gain,
                              "filter_cutoff_hz": case.filter_cutoff_hz,
                              "approach_gain": case.approach_gain}
    tuned = cases()[5]
    robust = []
    for off in cfg.robustness_offsets_deg:
        c2 = AvoidanceConfig(**{**cfg.__dict__, "approach_offset_deg": off})
        _, m = fly(c2, tuned, world)
        robust.append({"approach_offset_deg": off, **m})
    best = metrics["spec tuned, filter 3 Hz"]["min_measured_distance_m"] or 0.0
    summary = {
        "scenario": "avoidance",
        "config": {k: v for k, v in cfg.__dict__.items() if k != "params"},
        "house": {k: world.notes[k] for k in ("house_center_ned_m", "house_heading_ned_rad",
                                               "house_half_extent_m", "wall_height_m")},
        "cases": metrics,
        "robustness_tuned_filter_on": robust,
        "thesis_min_distance_m": THESIS_MIN_DISTANCE_M,
        "goal_min_distance_m": GOAL_MIN_DISTANCE_M,
        "tuned_spec": TUNED_SPEC,
        "goal_met": bool(best >= GOAL_MIN_DISTANCE_M),
        "notes": [
            "min_measured_distance_m is the thesis's metric: the nearest valid lidar reading "
            "(from the sensor, 0.1 m above the centre); min_clearance_m is the true distance "
            "from the vehicle centre to the house surface.",
            "The thesis2018 profile replays the final 2018 commit, in which the LP filter was "
            "compiled out; its filter-on run (thesis 0.96 m) cannot be replayed by the module.",
            "A tilted vehicle's scan plane meets the ground (2.1 m below the sensor) at "
            "2.1 / sin(tilt): within the 6 m range above 20.5 deg of tilt; such returns are real "
            "readings the module reacts to, as the thesis observed.",
            "The Benewake stepper reaches 8 m, so at 2 m AGL the ground enters its scan above "
            "15 deg of tilt; with one revolution per 0.36 s these returns push the vehicle back, "
            "it pitches again and flees: the run never reaches the house.",
            "Without a path correction the vehicle may stall in front of the wall (a local "
            "minimum, thesis §6.1.1); 'passed house' says whether it reached the goal within "
            "the run time.",
        ],
    }
    return summary, results


def report(s: dict[str, Any]) -> str:
    rows = [[k, exit_label(v["exit_status"]), v["min_measured_distance_m"], v["min_clearance_m"],
             v["reached_goal"], v["max_abs_roll_deg"], v["max_abs_pitch_deg"], v["peak_avoidance_thrust"]]
            for k, v in s["cases"].items()]
    t1 = md_table(["case", "exit", "min measured distance [m]", "min clearance [m]", "passed house",
                   "max |roll| [deg]", "max |pitch| [deg]", "peak avoidance thrust"], rows)
    th = s["thesis_min_distance_m"]
    rob = md_table(["approach offset [deg]", "exit", "min measured [m]", "min clearance [m]", "passed"],
                   [[r["approach_offset_deg"], exit_label(r["exit_status"]), r["min_measured_distance_m"],
                     r["min_clearance_m"], r["reached_goal"]] for r in s["robustness_tuned_filter_on"]])
    t = s["tuned_spec"]
    c = s["config"]
    return f"""# Avoidance: {c['speed_m_s']} m/s towards house_1

House walls as a box (centre NED {s['house']['house_center_ned_m'][0]:.2f}, {s['house']['house_center_ned_m'][1]:.2f} m,
heading {math.degrees(s['house']['house_heading_ned_rad']):.1f} deg, {2 * s['house']['house_half_extent_m'][0]:.1f} x
{2 * s['house']['house_half_extent_m'][1]:.1f} m, walls {s['house']['wall_height_m']} m). Start
{c['start_before_center_m']} m before the centre, goal {c['goal_behind_center_m']} m behind it, {c['altitude_agl_m']} m AGL,
AUTO-mode speed limit {c['speed_m_s']} m/s, {c['duration_s']} s. RPLidar as in the thesis's Gazebo (40 rays, 0.4-6 m,
20 Hz); original OBSTACLE_DISTANCE encoding for the thesis2018 profile, spec encoding for the spec profile.

## Minimum distance next to the thesis

Thesis (ch. III §6): {th['filter_off']} m without the LP filter, {th['filter_on']} m with it.
Goal here: >= {s['goal_min_distance_m']} m with the spec profile and the filter on ->
**{'met' if s['goal_met'] else 'NOT met'}**.

{t1}
Tuned spec settings (chosen by sweeping gain 0.5-3, cutoff 1-5 Hz and approach gain 0-2 on this
approach and keeping a middle value, not the best corner): gain {t['gain']}, filter cutoff
{t['filter_cutoff_hz']} Hz at the 20 Hz scan rate, approach gain {t['approach_gain']}.

## Robustness of the tuned setting over the approach angle

{rob}
## Notes

""" + "\n".join(f"- {n}" for n in s["notes"]) + """

Figures: `avoidance_xy.png` (top view), `avoidance_thrust.png` (fig. 3.3),
`avoidance_distance.png` (figs. 3.4a/3.5a), `avoidance_roll_pitch.png` (figs. 3.4b/3.5b).
"""


def plots(out: Path, results: dict[str, SimResult]) -> list[Path]:
    plt = pyplot()
    world = house_world()
    files = []
    fig, ax = plt.subplots(figsize=(8, 8))
    fp = world.boxes[0].footprint_ne()
    ax.fill(fp[:, 1], fp[:, 0], color="0.75", label="house_1 walls")
    for name, r in results.items():
        ax.plot(r.log["pos_e"], r.log["pos_n"], lw=1.0, label=f"{name} ({exit_label(r.exit_status.name)})")
    cn, ce = world.notes["house_center_ned_m"]
    # a run that flees (ground returns) would otherwise shrink the house to a dot
    ax.set_xlim(ce - 35.0, ce + 30.0)
    ax.set_ylim(cn - 35.0, cn + 30.0)
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title("Flights towards the house (top view, NED)")
    fig.tight_layout()
    files.append(out / "avoidance_xy.png")
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)

    show = [k for k in results if k != "no module"]
    for fname, title, cols in (
        ("avoidance_thrust.png", "Normalised thrust, NED (cf. fig. 3.3)",
         (("thr_des_n", "desired N"), ("thr_des_e", "desired E"), ("avoid_n", "avoidance N"),
          ("avoid_e", "avoidance E"), ("thr_sp_n", "commanded N"), ("thr_sp_e", "commanded E"))),
        ("avoidance_roll_pitch.png", "Roll and pitch (cf. figs. 3.4b, 3.5b)",
         (("roll", "roll [deg]"), ("pitch", "pitch [deg]"))),
    ):
        fig, axes = plt.subplots(len(show), 1, figsize=(11, 2.3 * len(show)), sharex=True)
        for ax, name in zip(np.atleast_1d(axes), show):
            r = results[name]
            for col, lab in cols:
                y = np.degrees(r.log[col]) if col in ("roll", "pitch") else r.log[col]
                ax.plot(r.t_s, y, lw=0.9, label=lab)
            ax.set_title(name, fontsize=9)
            ax.grid(alpha=0.3)
        np.atleast_1d(axes)[0].legend(fontsize=7, ncol=3, loc="upper left")
        np.atleast_1d(axes)[-1].set_xlabel("time [s]")
        fig.suptitle(title)
        fig.tight_layout()
        files.append(out / fname)
        fig.savefig(files[-1], dpi=100)
        plt.close(fig)

    fig, axes = plt.subplots(len(show), 1, figsize=(11, 2.3 * len(show)), sharex=True)
    for ax, name in zip(np.atleast_1d(axes), show):
        r = results[name]
        ax.plot(r.t_s, r.log["lidar_min"], ".", ms=2, label="nearest reading [m]")
        ax.plot(r.t_s, r.log["lidar_min_filt"], lw=0.9, label="filtered [m]")
        ax.plot(r.t_s, r.log["clearance"], lw=0.9, label="true clearance [m]")
        ax2 = ax.twinx()
        ax2.plot(r.t_s, np.hypot(r.log["avoid_n"], r.log["avoid_e"]), "r-", lw=0.8, label="|thrust|")
        ax2.set_ylabel("|avoid thrust|", color="r", fontsize=8)
        ax.set_ylim(0, 7)
        ax.set_title(name, fontsize=9)
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].legend(fontsize=7, loc="upper right")
    np.atleast_1d(axes)[-1].set_xlabel("time [s]")
    fig.suptitle("Minimum distance and thrust magnitude (cf. figs. 3.4a, 3.5a)")
    fig.tight_layout()
    files.append(out / "avoidance_distance.png")
    fig.savefig(files[-1], dpi=100)
    plt.close(fig)
    return files


def main(out: str | Path, cfg: AvoidanceConfig | None = None, progress: bool = False) -> dict[str, Any]:
    d = out_dir(out)
    summary, results = run(cfg)
    plots(d, results)
    write_summary(d, summary)
    write_report(d, report(summary))
    return summary
