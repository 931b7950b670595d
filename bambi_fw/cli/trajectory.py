"""``bambi-fw trajectory``: coverage path (GeoJSON) -> setpoint trajectory (CSV) and a PNG plot."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

from bambi_fw.cli._args import check_budget, check_out_file, existing_file, number

if TYPE_CHECKING:  # imported in run(): --help stays light
    from bambi_fw.trajectory import Trajectory

#: largest trajectory written (samples): 27 h at 50 Hz, about 0.8 GB of arrays in memory
MAX_SAMPLES = 5_000_000

NAME = "trajectory"
HELP = "turn a coverage path into 50 Hz setpoints (thesis or feasible generator), CSV + plot"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("path", metavar="PATH", type=existing_file, help="path GeoJSON written by 'bambi-fw plan'")
    parser.add_argument("--generator", choices=("thesis", "feasible"), default="feasible")
    parser.add_argument("--speed", type=number(0.0, 50.0, lo_open=True), default=4.0, help="speed (thesis) / v_max (feasible) [m/s] (4)")
    parser.add_argument("--acc", type=number(0.0, 50.0, lo_open=True), default=3.0, help="a_max, feasible only [m/s^2] (3)")
    parser.add_argument("--jerk", type=number(0.0, 1000.0, lo_open=True), default=4.0, help="j_max, feasible only [m/s^3] (4)")
    parser.add_argument("--drag", type=number(0.0, 100.0), default=0.0, help="linear drag for the acc feed-forward [1/s] (0)")
    parser.add_argument("--stop-angle", type=number(0.0, 180.0), default=120.0, help="corners >= this stop, feasible [deg]")
    parser.add_argument("--rate", type=number(0.0, 10000.0, lo_open=True), default=50.0, help="setpoint rate [Hz] (50)")
    parser.add_argument("--quirks", action="store_true", help="thesis only: replay the 2018 code's quirks")
    parser.add_argument("--yaw-rate-max", type=number(0.0, 3600.0, lo_open=True), default=60.0,
                        help="feasible: yaw-rate limit at blends and stops [deg/s] (60)")
    parser.add_argument("--csv-layout", choices=("acc", "original"), default="acc",
                        help="CSV: the original 9 columns plus acceleration (acc), or the original only")
    parser.add_argument("--min-coverage", type=number(0.0, 1.0), default=0.995,
                        help="warn when the trajectory's footprints cover less of a parcel than this (0.995)")
    parser.add_argument("--no-check", action="store_true", help="skip the coverage check of the trajectory")
    parser.add_argument("--out", type=Path, default=Path("traj.csv"), help="output CSV (traj.csv)")
    parser.add_argument("--png", type=Path, default=None, help="plot file (default: OUT with .png)")
    parser.add_argument("--no-plot", action="store_true", help="skip the PNG plot")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")


def run(args: argparse.Namespace) -> int:
    import math

    from bambi_fw.coverage import CoverageInputError, CoveragePath
    from bambi_fw.trajectory import generate_feasible, generate_thesis, write_csv

    check_out_file("--out", args.out)
    if not args.no_plot:
        check_out_file("--png", args.png or args.out.with_suffix(".png"))
    try:
        try:
            data = json.loads(args.path.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as exc:
            raise CoverageInputError(f"cannot read path file {args.path}: {exc}") from exc
        path = CoveragePath.from_geojson(data)
        if args.quirks and args.generator != "thesis":
            raise CoverageInputError("--quirks applies to --generator thesis only; drop --quirks")
        # the resource estimate before any sample is allocated: flight time at the commanded
        # speed (the feasible generator's ramps add little) times the rate
        est = (path.length_m / args.speed + 2 * args.speed / args.acc) * args.rate
        check_budget("trajectory samples (path length / --speed x --rate)", est, MAX_SAMPLES,
                     "lower --rate or raise --speed")
        traj: Trajectory
        limits = None
        if args.generator == "thesis":
            traj = generate_thesis(path.waypoints_ned, args.speed, args.rate, quirks=args.quirks)
        else:
            traj = generate_feasible(
                path.waypoints_ned, args.speed, args.acc, args.jerk, args.rate,
                drag_coeff_per_s=args.drag, stop_angle_deg=args.stop_angle,
                yaw_rate_max_rad_s=math.radians(args.yaw_rate_max),
            )
            limits = (args.speed, args.acc, args.jerk)
    except ValueError as exc:
        print(f"bambi-fw trajectory: error: {exc}", file=sys.stderr)
        return 2
    try:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        write_csv(traj, args.out, acceleration=args.csv_layout == "acc")
    except OSError as exc:
        print(f"bambi-fw trajectory: error: cannot write --out {args.out}: {exc}", file=sys.stderr)
        return 2
    info: dict[str, object] = dict(traj.summary())
    info["max_yaw_rate_deg_s"] = float(math.degrees(abs(traj.yaw_rate_rad_s).max())) if len(traj) else 0.0
    if not args.no_check and not path.field_en.is_empty and math.isfinite(path.trigger_distance_m):
        from bambi_fw.coverage.check import track_coverage

        ground = 0.0
        if path.terrain_m is not None:
            import numpy as np

            s_wp = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(path.waypoints_ned[:, :2], axis=0), axis=1))]
            s_tr = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(traj.pos_ned[:, :2], axis=0), axis=1))]
            ground = -np.interp(s_tr * s_wp[-1] / max(s_tr[-1], 1e-9), s_wp, path.terrain_m)
        rep = track_coverage(path, traj.pos_ned, traj.yaw_rad, ground, min_share=args.min_coverage)
        info["coverage"] = rep.as_dict()
        for w in rep.warnings:
            print(f"bambi-fw trajectory: warning: {w}; uncovered {rep.uncovered_m2:.0f} m2, largest gaps "
                  + ", ".join(f"{g['area_m2']:.0f} m2 at {g['lat_deg']:.6f}N {g['lon_deg']:.6f}E" for g in rep.gaps[:3]),
                  file=sys.stderr)
    info["out"] = str(args.out)
    info["origin"] = list(path.origin.origin)
    if not args.no_plot:
        from bambi_fw.trajectory.plot import plot_trajectory

        png = args.png or args.out.with_suffix(".png")
        info["png"] = str(plot_trajectory(traj, png, limits=limits))
    if args.json:
        print(json.dumps(info, indent=2))
    else:
        print(
            f"{traj.generator}: {len(traj)} setpoints, {traj.duration_s:.1f} s, max |v| "
            f"{traj.max_speed_m_s:.2f} m/s, |a| {traj.max_acc_m_s2:.2f} m/s^2, "
            f"|j| {traj.max_jerk_m_s3:.1f} m/s^3 -> {args.out}"
        )
        if "coverage" in info:
            cov = info["coverage"]
            assert isinstance(cov, dict)
            print(f"coverage along the trajectory {100 * cov['share']:.2f} %, uncovered {cov['uncovered_m2']:.0f} m2, "
                  f"max {cov['max_cross_track_m']:.1f} m off the lanes while recording")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run this command alone: ``python -m bambi_fw.cli.trajectory PATH ...``."""
    from bambi_fw.cli import main as cli_main

    return cli_main([NAME, *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    raise SystemExit(main())
