"""``bambi-fw gcs``: a scripted ground station that starts the mission and watches it to the landing."""

from __future__ import annotations

import argparse
import json

from bambi_fw.cli._args import mavlink_url, number, triple

#: the orthophoto point LAT,LON,ALT_AMSL; the companion checks it against home and its ceiling
ORTHO = triple(("lat", "lon", "alt"), ((-90.0, 90.0), (-180.0, 180.0), (-500.0, 9000.0)))
#: = bambi_fw.gcs.TriggerParams() (not imported here: --help must stay light)
_DEFAULTS = (10.0, 46.452895, 11.490920, 1455.0, 10.0, 0.0)

NAME = "gcs"
HELP = "Send MAV_CMD_BAMBI_START_STOP_MISSION (2720) to the companion and watch the mission (pymavlink)."


def add_trigger_arguments(parser: argparse.ArgumentParser, defaults: object = None) -> None:
    d = tuple(defaults) if defaults is not None else _DEFAULTS  # type: ignore[arg-type]
    parser.add_argument("--takeoff-alt", type=number(0.0, 10000.0, lo_open=True), default=d[0],
                        help="take-off/return altitude, m above home")
    parser.add_argument("--ortho", default=(d[1], d[2], d[3]), type=ORTHO,
                        help="orthophoto point LAT,LON,ALT_AMSL")
    parser.add_argument("--scan-alt", type=number(0.0, 10000.0, lo_open=True), default=d[4],
                        help="scanning altitude, m AGL")
    parser.add_argument("--footprint", type=number(0.0, 10000.0), default=d[5],
                        help="smallest footprint dimension, m (0 = the camera's own)")


def trigger_from_args(args: argparse.Namespace) -> object:
    from bambi_fw.gcs import TriggerParams

    lat, lon, alt = args.ortho
    return TriggerParams(args.takeoff_alt, lat, lon, alt, args.scan_alt, args.footprint)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--connect", required=True, type=mavlink_url, help="pymavlink URL, e.g. udpout:127.0.0.1:14540")
    add_trigger_arguments(parser)
    parser.add_argument("--timeout", type=number(0.0, 1e7, lo_open=True), default=600.0, help="give up after this wall time, s")
    parser.add_argument("--abort-at", default=None, help="send the stop trigger when the companion enters this state")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    add_upload_arguments(parser)


def add_upload_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--upload", default=None, metavar="FILE",
                        help="upload a mission (.plan or .mission.json from 'bambi-fw plan') instead of the trigger")
    parser.add_argument("--fly", action="store_true", help="with --upload: arm, start it in mission mode and watch it")


def run_upload(args: argparse.Namespace) -> int:
    import sys

    from bambi_fw.coverage.mission import load_mission_items
    from bambi_fw.gcs.upload import MissionUploadError, connect, fly_mission, upload_mission, wait_vehicle

    try:
        items = load_mission_items(args.upload)
        conn = connect(args.connect)
        ts, tc = wait_vehicle(conn)
        if args.fly:
            res = fly_mission(conn, items, ts, tc, timeout_s=args.timeout, progress=not args.json)
            out = res.as_dict()
            ok = res.completed and res.landed_disarmed
        else:
            out = {"uploaded_items": upload_mission(conn, items, ts, tc), "items": len(items)}
            ok = True
    except (ValueError, MissionUploadError, OSError) as exc:
        print(f"bambi-fw gcs: error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(out, default=str) if args.json else f"mission {args.upload}: {out}")
    return 0 if ok else 1


def run(args: argparse.Namespace) -> int:
    if getattr(args, "upload", None):
        return run_upload(args)
    from bambi_fw.gcs import run_ground_station

    res = run_ground_station(args.connect, trigger_from_args(args), timeout_s=args.timeout,  # type: ignore[arg-type]
                             abort_at_state=args.abort_at, progress=not args.json)
    if args.json:
        print(json.dumps(res.as_dict(), default=str))
    else:
        print(f"mission {'completed' if res.completed else 'NOT completed'}; landed and disarmed: "
              f"{res.landed_disarmed}; tracking {res.tracking()}")
    return 0 if (res.completed or args.abort_at) and res.landed_disarmed else 1
