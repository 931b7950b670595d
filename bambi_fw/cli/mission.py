"""``bambi-fw mission``: SITL + companion + scripted ground station, the whole mission, with a report."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from bambi_fw.cli.gcs import add_trigger_arguments, trigger_from_args

NAME = "mission"
HELP = "Fly the Bambi mission through MAVLink (SITL, companion, ground station) and write a report."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="out/mission", help="output directory (default out/mission)")
    parser.add_argument("--speed", type=float, default=10.0, help="SITL time factor (default 10)")
    parser.add_argument("--world", default="field-house", help="SITL world (default field-house)")
    parser.add_argument("--field", default=None, help="field boundary file (default the sample field)")
    add_trigger_arguments(parser)
    parser.add_argument("--timeout", type=float, default=900.0, help="wall-clock bound, s")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")


def run(args: argparse.Namespace) -> int:
    from bambi_fw.gcs.mission import MissionConfig, fly_mission

    cfg = MissionConfig(out=Path(args.out), speed=args.speed, world=args.world,
                        field_path=Path(args.field) if args.field else None,
                        trigger=trigger_from_args(args), timeout_s=args.timeout)  # type: ignore[arg-type]
    s = fly_mission(cfg, progress=not args.json)
    if args.json:
        print(json.dumps({k: v for k, v in s.items() if k != "statustexts"}, indent=2, default=str))
    else:
        print((Path(args.out) / "report.md").read_text())
    return 0 if s["completed"] and s["landed_disarmed"] else 1
