"""``bambi-fw mission``: SITL + companion + scripted ground station, the whole mission, with a report."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from bambi_fw.cli._args import check_out_dir, existing_file, number
from bambi_fw.cli.gcs import add_trigger_arguments, trigger_from_args
from bambi_fw.cli.sitl import DEFAULT_HOME, check_world

#: = bambi_fw.mavlink.sitl_worlds.DEMO_SCAN_ALT_M (m AGL; not imported here: --help stays light)
DEMO_SCAN_ALT_M = 30.0

NAME = "mission"
HELP = "Fly the Bambi mission through MAVLink (SITL, companion, ground station) and write a report."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="out/mission", help="output directory (default out/mission)")
    parser.add_argument("--speed", type=number(0.1, 20.0), default=4.0,
                        help="SITL time factor (default 4: COM_OF_LOSS_T = 1 s is 250 ms of wall time, "
                             "which a loaded 2-core machine keeps)")
    parser.add_argument("--world", default="field-house", help="SITL world (default field-house)")
    parser.add_argument("--field", default=None, type=existing_file, help="field boundary file (default the sample field)")
    add_trigger_arguments(parser, demo_trigger())
    parser.add_argument("--timeout", type=number(0.0, 1e7, lo_open=True), default=900.0, help="wall-clock bound, s")
    parser.add_argument("--backend", choices=["sitl", "px4"], default="sitl",
                        help="autopilot: bambi-fw sitl (default) or the patched PX4 SITL (`make px4-sitl`)")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")


def demo_trigger() -> tuple[float, ...]:
    """The demo's 2720 parameters: coverage at DEMO_SCAN_ALT_M (30 m AGL, 11 lanes over the
    sample field), orthophoto point above home at that altitude, take-off and return at 2.5 m
    (PX4's MIS_TAKEOFF_ALT), below house_1's walls, which stand beside the return leg in the
    field-house world."""
    # (takeoff_alt_m, ortho_lat_deg, ortho_lon_deg, ortho_alt_amsl_m, scan_alt_m, footprint_min_m)
    return (2.5, DEFAULT_HOME[0], DEFAULT_HOME[1], DEFAULT_HOME[2] + DEMO_SCAN_ALT_M, DEMO_SCAN_ALT_M, 0.0)


def run(args: argparse.Namespace) -> int:
    check_world("--world", args.world)
    check_out_dir("--out", args.out)
    from bambi_fw.gcs.mission import MissionConfig, fly_mission

    cfg = MissionConfig(out=Path(args.out), speed=args.speed, world=args.world,
                        field_path=Path(args.field) if args.field else None,
                        trigger=trigger_from_args(args), timeout_s=args.timeout,  # type: ignore[arg-type]
                        backend=args.backend)
    try:
        s = fly_mission(cfg, progress=not args.json)
    except RuntimeError as exc:  # PX4 not built / not startable: one line, exit 2
        print(f"bambi-fw mission: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps({k: v for k, v in s.items() if k != "statustexts"}, indent=2, default=str))
    else:
        print((Path(args.out) / "report.md").read_text())
    return 0 if s["completed"] and s["landed_disarmed"] else 1
