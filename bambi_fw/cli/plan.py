"""``bambi-fw plan``: field (GeoJSON/KML) + camera -> coverage path (GeoJSON), missions, plot."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

from bambi_fw.cli._args import check_out_file, number

if TYPE_CHECKING:  # imported in run(): --help stays light
    from bambi_fw.coverage import CoveragePath

NAME = "plan"
HELP = "plan coverage of a field (GeoJSON/KML, holes, parcels) for a camera; GeoJSON, .plan and MAVLink mission out"


def _floats(text: str, n: tuple[int, ...], what: str, flag: str) -> list[float]:
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"{flag} {text!r}: use {what}") from exc
    if len(vals) not in n:
        raise argparse.ArgumentTypeError(f"{flag} {text!r}: use {what}")
    if not all(abs(v) < 1e4 for v in vals) or not (-90 <= vals[0] <= 90 and -180 <= vals[1] <= 180):
        raise argparse.ArgumentTypeError(f"{flag} {text!r}: LAT in [-90, 90], LON in [-180, 180], "
                                         "finite values below 1e4")
    return vals


def _origin(text: str) -> list[float]:
    return _floats(text, (2, 3), "LAT,LON[,ALT] in degrees/metres", "--origin")


def _obstacle(text: str) -> list[float]:
    return _floats(text, (3,), "LAT,LON,RADIUS_M", "--obstacle")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("field", metavar="FIELD", help="field boundary (.geojson/.json/.kml) or 'sample'")
    parser.add_argument("--camera", default=None, metavar="PRESET",
                        help="camera preset (wiris-640-13, flir-640-13, flir-640-19, h20t-thermal, h20t-wide); "
                             "overrides --hfov/--vfov")
    parser.add_argument("--altitude", type=number(0.0, 10000.0, lo_open=True), default=40.0, help="height above ground [m] (40)")
    parser.add_argument("--hfov", type=number(0.0, 180.0, lo_open=True, hi_open=True), default=45.0, help="across-track field of view [deg] (45)")
    parser.add_argument("--vfov", type=number(0.0, 180.0, lo_open=True, hi_open=True), default=37.0, help="along-track field of view [deg] (37)")
    parser.add_argument("--overlap", type=number(0.0, 1.0, hi_open=True), default=0.2, help="side overlap fraction [0,1) (0.2)")
    parser.add_argument("--front-overlap", type=number(0.0, 1.0, hi_open=True), default=0.2, help="front overlap fraction [0,1) (0.2)")
    parser.add_argument("--trigger", choices=("distance", "hover"), default="distance",
                        help="camera trigger: every trigger distance on the lanes, or stop and capture (distance)")
    parser.add_argument("--heading", type=number(-360.0, 360.0), default=None, help="lane heading [deg from north] (auto)")
    parser.add_argument("--heading-mode", choices=("global", "per-cell"), default="global",
                        help="one lane heading for all cells, or one per cell (global)")
    parser.add_argument("--turn", choices=("arc", "corner"), default="arc", help="turn shape (arc)")
    parser.add_argument("--turnaround", type=number(0.0, 1000.0), default=10.0,
                        help="run-out beyond each lane end, so corner blends stay off the lanes [m] (10)")
    parser.add_argument("--exclude", type=Path, action="append", default=[], metavar="FILE",
                        help="no-fly polygons (GeoJSON/KML), repeatable")
    parser.add_argument("--obstacle", type=_obstacle, action="append", default=[], metavar="LAT,LON,R",
                        help="pole/tree to keep clear of, radius R m, repeatable")
    parser.add_argument("--margin", type=number(0.0, 1000.0), default=5.0, help="clearance around no-fly areas and obstacles [m] (5)")
    parser.add_argument("--dem", type=Path, default=None, help="terrain GeoTIFF for terrain-following altitudes")
    parser.add_argument("--agl-tol", type=number(0.0, 1000.0, lo_open=True), default=3.0, help="terrain: allowed AGL deviation [m] (3)")
    parser.add_argument("--max-climb", type=number(0.0, 100.0, lo_open=True), default=2.0, help="terrain: max climb/descent rate [m/s] (2)")
    parser.add_argument("--speed", type=number(0.0, 30.0, lo_open=True), default=5.0, help="mission ground speed [m/s] (5)")
    parser.add_argument("--max-flight-min", type=number(0.0, 1440.0, lo_open=True), default=None,
                        help="split into sorties of at most this flight time [min], each home to home")
    parser.add_argument("--mission-out", type=Path, default=None, metavar="STEM",
                        help="write STEM.plan (QGroundControl) and STEM.mission.json (MISSION_ITEM_INT), "
                             "or STEM_<k>.* per sortie")
    parser.add_argument("--min-coverage", type=number(0.0, 1.0), default=0.995, help="warn below this coverage share (0.995)")
    parser.add_argument(
        "--origin", type=_origin, default=None,
        help="local-frame origin / home LAT,LON[,ALT] (sample: its SITL home; else field centroid)",
    )
    parser.add_argument("--no-transit", action="store_true", help="do not start and end at the origin")
    parser.add_argument("--out", type=Path, default=Path("path.geojson"), help="output GeoJSON (path.geojson)")
    parser.add_argument("--png", type=Path, default=None, help="plot file (default: OUT with .png)")
    parser.add_argument("--no-plot", action="store_true", help="skip the PNG plot")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")


def summary(path: CoveragePath) -> dict[str, Any]:
    """Numbers worth printing about a plan."""
    return {
        "n_lanes": path.n_lanes,
        "n_cells": len(path.cells_en),
        "lane_heading_deg": path.lane_heading_deg,
        "lane_spacing_m": path.lane_spacing_m,
        "swath_width_m": path.swath_width_m,
        "footprint_length_m": path.footprint_length_m,
        "trigger": path.trigger,
        "trigger_distance_m": path.trigger_distance_m,
        "captures": int(len(path.captures_en)),
        "coverage_share": path.coverage_share,
        "coverage_per_parcel": dict(zip(path.parcel_names, path.coverage_per_parcel)),
        "field_area_m2": path.field_en.area,
        "length_m": path.length_m,
        "lane_length_m": path.lane_length_m,
        "waypoints": int(len(path.waypoints_ned)),
        "turn": path.turn,
        "origin": list(path.origin.origin),
        "stats": path.stats,
        "warnings": list(path.warnings),
        "notes": list(path.notes),
    }


def run(args: argparse.Namespace) -> int:
    from bambi_fw.coverage import Camera, Field, PointObstacle, load_sample_field, plan_coverage, sample_home_lat_lon_deg

    check_out_file("--out", args.out)
    if not args.no_plot:
        check_out_file("--png", args.png or args.out.with_suffix(".png"))
    try:
        if args.field == "sample":
            field = load_sample_field()
            origin = args.origin if args.origin is not None else list(sample_home_lat_lon_deg())
        else:
            field = Field.load(args.field)
            origin = args.origin
        if args.camera:
            camera = Camera.from_preset(args.camera, args.altitude, args.overlap, args.front_overlap)
        else:
            camera = Camera(args.altitude, args.hfov, args.vfov, args.overlap, args.front_overlap)
        exclusions = [Field.load(p) for p in args.exclude]
        obstacles = [PointObstacle(lat, lon, r) for lat, lon, r in args.obstacle]
        path = plan_coverage(
            field, camera, origin=origin, lane_heading_deg=args.heading, turn=args.turn,
            transit=not args.no_transit, heading_mode=args.heading_mode, exclusions=exclusions,
            obstacles=obstacles, obstacle_margin_m=args.margin, turnaround_m=args.turnaround,
            trigger=args.trigger, min_coverage=args.min_coverage,
        )
        if args.dem is not None:
            from bambi_fw.coverage.terrain import Dem, follow_terrain

            path = follow_terrain(path, Dem.open(args.dem), agl_tol_m=args.agl_tol,
                                  max_climb_m_s=args.max_climb, speed_m_s=args.speed)
        sorties = []
        if args.mission_out is not None or args.max_flight_min is not None:
            from bambi_fw.coverage.mission import MissionSettings, build_sorties

            settings = MissionSettings(speed_m_s=args.speed, max_flight_min=args.max_flight_min,
                                       rtl_alt_m=max(30.0, args.altitude))
            sorties = build_sorties(path, settings)
    except ValueError as exc:
        print(f"bambi-fw plan: error: {exc}", file=sys.stderr)
        return 2
    try:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(path.to_geojson(), indent=1), encoding="utf-8")
    except OSError as exc:
        print(f"bambi-fw plan: error: cannot write --out {args.out}: {exc}", file=sys.stderr)
        return 2
    info = summary(path)
    info["out"] = str(args.out)
    if sorties:
        info["sorties"] = [{"lanes": list(s.lanes), "items": len(s.items), "est_duration_min": s.est_duration_s / 60.0,
                            "length_m": s.length_m, "captures": s.captures} for s in sorties]
    if args.mission_out is not None:
        from bambi_fw.coverage.mission import write_mission_json, write_plan

        files = []
        try:
            args.mission_out.parent.mkdir(parents=True, exist_ok=True)
            for k, s in enumerate(sorties):
                stem = str(args.mission_out) + (f"_{k + 1}" if len(sorties) > 1 else "")
                files.append(str(write_plan(s, path, stem + ".plan", settings)))
                files.append(str(write_mission_json(s, path, stem + ".mission.json")))
        except OSError as exc:
            print(f"bambi-fw plan: error: cannot write --mission-out {args.mission_out}: {exc}", file=sys.stderr)
            return 2
        info["mission_files"] = files
    if not args.no_plot:
        from bambi_fw.coverage.plot import plot_coverage

        png = args.png or args.out.with_suffix(".png")
        info["png"] = str(plot_coverage(path, png))
    for w in path.warnings:
        print(f"bambi-fw plan: warning: {w}", file=sys.stderr)
    if args.json:
        print(json.dumps(info, indent=2))
    else:
        for n in path.notes:
            print(f"note: {n}")
        print(
            f"{info['n_lanes']} lanes in {info['n_cells']} cells, spacing {info['lane_spacing_m']:.2f} m, "
            f"{info['captures']} captures every {info['trigger_distance_m']:.1f} m, coverage "
            f"{100 * info['coverage_share']:.2f} %, path {info['length_m']:.0f} m "
            f"({100 * path.stats['transit_share']:.0f} % transit/turns, "
            f"{path.stats['survey_to_bound_ratio']:.2f}x the area/spacing bound) -> {args.out}"
        )
        for s in info.get("sorties", []):
            print(f"  sortie lanes {s['lanes'][0] + 1}-{s['lanes'][1] + 1}: ~{s['est_duration_min']:.1f} min, {s['items']} items")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run this command alone: ``python -m bambi_fw.cli.plan FIELD ...``."""
    from bambi_fw.cli import main as cli_main

    return cli_main([NAME, *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    raise SystemExit(main())
