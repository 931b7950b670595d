"""Scenario ``tower``: a lattice transmission tower, the documented limit of a 2D scan.

The tuned spec module flies at 5 m/s through the position of a 30 m lattice tower (legs 12 cm,
braces 5 cm thick) at 10 m AGL: into the lattice with the braking layer's hold (the default),
into it without the hold, and into a solid box of the same footprint. The 40-ray scan is 9.2
deg between rays: at 5 m a 5 cm brace subtends 0.6 deg, so most scans contain no tower return
at all (thesis ch. III §6.1); the hold keeps each member the scan did return for up to 1 s or
0.5 m flown (bambi/bf_brake.h).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bambi_fw.sim.params import FcuParams, LidarParams, SimParams
from bambi_fw.sim.scenarios._report import (
    exit_label, md_table, out_dir, pyplot, write_report, write_summary,
)
from bambi_fw.sim.scenarios.avoidance import TUNED_SPEC
from bambi_fw.sim.setpoints import Setpoint
from bambi_fw.sim.simulator import SimResult, Simulator, avoidance_params_for
from bambi_fw.sim.world import Box, World, tower_world


@dataclass(frozen=True)
class TowerConfig:
    """Tower scenario settings (m, m/s, s)."""

    speed_m_s: float = 5.0
    altitude_agl_m: float = 10.0
    tower_north_m: float = 30.0
    goal_north_m: float = 55.0
    lateral_offset_m: float = 0.0
    duration_s: float = 20.0
    params: SimParams = field(default_factory=SimParams)


#: module settings of a case on top of TUNED_SPEC (cases not listed: none)
CASE_SETTINGS: dict[str, dict[str, Any]] = {"lattice tower, hold off": {"hold_s": 0.0}}


def worlds(cfg: TowerConfig) -> dict[str, World]:
    lattice = tower_world(cfg.tower_north_m, 0.0)
    # same footprint at flight altitude as the lattice (half width tapers with height)
    half = 3.0 + (0.8 - 3.0) * cfg.altitude_agl_m / 30.0
    solid = World(boxes=(Box.on_ground(cfg.tower_north_m, 0.0, 2 * half, 2 * half, 30.0, 0.0, "solid tower"),),
                  name="solid tower")
    return {"lattice tower": lattice, "lattice tower, hold off": lattice,
            "solid box, same footprint": solid}


def settings(name: str) -> dict[str, Any]:
    """The module settings of a case on top of TUNED_SPEC."""
    return dict(CASE_SETTINGS.get(name, {}))


def fly(cfg: TowerConfig, world: World, **overrides: Any) -> SimResult:
    fcu = FcuParams(**{**cfg.params.fcu.__dict__, "xy_vel_max_m_s": cfg.speed_m_s})
    p = SimParams(vehicle=cfg.params.vehicle, fcu=fcu, lidar=LidarParams.rplidar_thesis("spec"),
                  env=cfg.params.env)
    av = avoidance_params_for(p.fcu, p.vehicle, profile="spec", **{**TUNED_SPEC, **overrides})
    alt = -cfg.altitude_agl_m
    sim = Simulator(p, world, av, (0.0, cfg.lateral_offset_m, alt), start_yaw_rad=0.0)
    sim.set_setpoint(Setpoint(pos_ned_m=(cfg.goal_north_m, cfg.lateral_offset_m, alt), yaw_rad=0.0))
    return sim.run(None, cfg.duration_s, log_rate_hz=20.0)


def run(cfg: TowerConfig | None = None) -> tuple[dict[str, Any], dict[str, SimResult]]:
    cfg = cfg or TowerConfig()
    results, cases = {}, {}
    for name, w in worlds(cfg).items():
        r = fly(cfg, w, **settings(name))
        results[name] = r
        lid = r.log["lidar_min"]
        near = r.log["clearance"] < 6.0  # within sensor range of the structure
        cases[name] = {
            "exit_status": r.exit_status.name,
            "min_clearance_m": float(np.nanmin(r.log["clearance"])),
            "min_measured_distance_m": float(np.nanmin(lid)) if np.isfinite(lid).any() else None,
            "share_of_scans_in_range_with_a_return": float(np.isfinite(lid[near]).mean()) if near.any() else None,
            "peak_avoidance_thrust": float(np.nanmax(np.hypot(r.log["avoid_n"], r.log["avoid_e"]))),
            "n_members": len(worlds(cfg)[name].members),
        }
    summary = {"scenario": "tower", "config": {k: v for k, v in cfg.__dict__.items() if k != "params"},
               "cases": cases, "tuned_spec": TUNED_SPEC, "finding": finding(cases)}
    return summary, results


def finding(cases: dict[str, dict[str, Any]]) -> str:
    """What the runs show, in words (from their exit states)."""
    def hit(name: str) -> bool:
        return bool(cases[name]["exit_status"] == "COLLISION")

    box = ("The 2D scan sees the solid box and the module stops the vehicle. " if not hit("solid box, same footprint")
           else "Even the solid box was hit. ")
    if hit("lattice tower, hold off") and not hit("lattice tower"):
        return box + ("The lattice returns a member only now and then: without the hold the module forgets "
                      "each one by the next scan and the vehicle flies into the tower; with it, the members "
                      "seen are kept long enough to stop.")
    if hit("lattice tower"):
        return box + "The lattice returns too few readings, so the vehicle flies into it, hold or not."
    return box + "The vehicle stays off the lattice with the hold and without it."


def report(s: dict[str, Any]) -> str:
    rows = [[k, exit_label(v["exit_status"]), v["min_clearance_m"], v["min_measured_distance_m"],
             v["share_of_scans_in_range_with_a_return"], v["peak_avoidance_thrust"]] for k, v in s["cases"].items()]
    t = md_table(["obstacle", "exit", "min clearance [m]", "min measured [m]",
                  "share of in-range log samples with a return", "peak avoidance thrust"], rows)
    c = s["config"]
    return f"""# Tower: a lattice the 2D scan mostly misses

{c['speed_m_s']} m/s at {c['altitude_agl_m']} m AGL straight at a 30 m lattice tower {c['tower_north_m']} m ahead, spec
profile with the tuned settings, RPLidar (40 rays, 6 m, 20 Hz).

{t}
{s['finding']} The thesis reports this limitation for transmission towers (fig. 3.6): a
single horizontal scan of thin members gives little information, and the hold only keeps
what it did give. Denser scans, 3D sensing or a planned path clear of known towers do more.

Figure: `tower.png`.
"""


def plots(out: Path, results: dict[str, SimResult], cfg: TowerConfig) -> list[Path]:
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(13, 5))
    w = worlds(cfg)["lattice tower"]
    z = -cfg.altitude_agl_m  # NED: down is positive
    for m in w.members:
        a, b = np.array(m.a_ned_m), np.array(m.b_ned_m)
        if min(a[2], b[2]) - 1.0 <= z <= max(a[2], b[2]) + 1.0:
            axes[0].plot([a[1], b[1]], [a[0], b[0]], color="0.5", lw=1)
    for name, r in results.items():
        axes[0].plot(r.log["pos_e"], r.log["pos_n"], lw=1.2, label=f"{name} ({exit_label(r.exit_status.name)})")
        axes[1].plot(r.t_s, r.log["clearance"], lw=1.0, label=f"{name}: true clearance")
        axes[1].plot(r.t_s, r.log["lidar_min"], ".", ms=3, label=f"{name}: nearest reading")
    axes[0].set_xlim(-12, 12)
    axes[0].set_aspect("equal")
    axes[0].set_xlabel("east [m]")
    axes[0].set_ylabel("north [m]")
    axes[0].legend(fontsize=8)
    axes[0].set_title("top view (tower members within 1 m of flight altitude)")
    axes[1].set_ylim(0, 8)
    axes[1].set_xlabel("time [s]")
    axes[1].set_ylabel("distance [m]")
    axes[1].legend(fontsize=8)
    axes[1].grid(alpha=0.3)
    fig.tight_layout()
    f = out / "tower.png"
    fig.savefig(f, dpi=110)
    plt.close(fig)
    return [f]


def main(out: str | Path, cfg: TowerConfig | None = None, progress: bool = False) -> dict[str, Any]:
    cfg = cfg or TowerConfig()
    d = out_dir(out)
    summary, results = run(cfg)
    plots(d, results, cfg)
    write_summary(d, summary)
    write_report(d, report(summary))
    return summary
