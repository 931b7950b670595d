"""``bambi-fw companion``: the mission and flight controllers, talking MAVLink to the autopilot."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

NAME = "companion"
HELP = "Run the companion (mission + flight controller FSMs); triggered by MAV_CMD 2720 from a ground station."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--connect", required=True, help="pymavlink URL of the autopilot, e.g. udpout:127.0.0.1:14540")
    parser.add_argument("--field", default=None, help="field boundary (GeoJSON/KML); default the sample field")
    parser.add_argument("--speed-m-s", type=float, default=4.0, help="coverage speed, m/s (default 4)")
    parser.add_argument("--missions", type=int, default=None, help="exit after this many completed missions")
    parser.add_argument("--max-wall-s", type=float, default=None, help="exit after this wall time, s")
    parser.add_argument("--signing-passphrase", default=None, help="MAVLink 2 signing passphrase")
    parser.add_argument("--json", action="store_true", help="print the final status as JSON")


def run(args: argparse.Namespace) -> int:
    from bambi_fw.companion import McConfig, run_companion
    from bambi_fw.mavlink.signing import key_from_passphrase

    if args.field and not Path(args.field).exists():
        print(f"bambi-fw companion: --field {args.field}: no such file", file=sys.stderr)
        return 2
    cfg = McConfig(field_path=Path(args.field) if args.field else None, speed_m_s=args.speed_m_s)
    key = key_from_passphrase(args.signing_passphrase) if args.signing_passphrase else None
    import signal
    import threading

    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())  # end cleanly and still report
    status = run_companion(args.connect, cfg, max_wall_s=args.max_wall_s, signing_key=key,
                           stop_after_missions=args.missions, stop=stop)
    if args.json:
        print(json.dumps(status, default=str), flush=True)
    else:
        print(f"companion stopped in {status['state']}: {status['missions_completed']} mission(s) completed, "
              f"{status['aborts']} abort(s)", flush=True)
    return 0
