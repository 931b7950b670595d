"""``bambi-fw sitl``: the simulator behind a PX4-like MAVLink 2 endpoint (UDP)."""

from __future__ import annotations

import argparse
import json
import signal
import sys
from pathlib import Path
from typing import Any

NAME = "sitl"
HELP = "Run the simulated vehicle behind a PX4-like MAVLink 2 endpoint (UDP, loopback by default)."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from bambi_fw.mavlink.sitl import DEFAULT_HOME, world_names

    parser.add_argument("--connect", default="udpin:127.0.0.1:14540",
                        help="udpin:HOST:PORT (bind; PORT 0 = OS-assigned) or udpout:HOST:PORT "
                             "(default udpin:127.0.0.1:14540, PX4 SITL's offboard-API port)")
    parser.add_argument("--speed", type=float, default=1.0, help="simulated seconds per wall second (default 1)")
    parser.add_argument("--world", default="house", choices=world_names(), help="obstacle world (default house)")
    parser.add_argument("--home", default=",".join(str(x) for x in DEFAULT_HOME),
                        help="home = GPS_GLOBAL_ORIGIN as LAT,LON,ALT (deg, deg, m AMSL)")
    parser.add_argument("--out", default=None, help="write sitl.ulg, sitl.csv and sitl.tlog here")
    parser.add_argument("--signing-passphrase", default=None,
                        help="MAVLink 2 signing: key = SHA-256 of this passphrase (unsigned frames rejected)")
    parser.add_argument("--max-sim-s", type=float, default=None, help="stop after this much simulated time")
    parser.add_argument("--max-wall-s", type=float, default=None, help="stop after this much wall time")
    parser.add_argument("--port-file", default=None, help="write the bound UDP port to this file")
    parser.add_argument("--json", action="store_true", help="print the bound address and, at the end, "
                                                              "the counters as JSON lines")


def parse_home(text: str) -> tuple[float, float, float]:
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 3:
        raise ValueError(f"--home {text!r}: expected LAT,LON,ALT")
    lat, lon, alt = (float(p) for p in parts)
    return lat, lon, alt


def run(args: argparse.Namespace) -> int:
    from bambi_fw.mavlink.signing import key_from_passphrase
    from bambi_fw.mavlink.sitl import Sitl, SitlConfig

    try:
        cfg = SitlConfig(connect=args.connect, speed=args.speed, world=args.world, home=parse_home(args.home),
                         out_dir=Path(args.out) if args.out else None,
                         signing_key=key_from_passphrase(args.signing_passphrase) if args.signing_passphrase else None,
                         max_sim_s=args.max_sim_s, max_wall_s=args.max_wall_s)
        sitl = Sitl(cfg)
    except (ValueError, OSError) as exc:
        print(f"bambi-fw sitl: {exc}", file=sys.stderr)
        return 2

    def _term(*_: Any) -> None:
        sitl._stop = True

    signal.signal(signal.SIGTERM, _term)
    host, port = sitl.link.address
    if args.port_file:
        Path(args.port_file).write_text(str(port))
    if args.json:
        print(json.dumps({"host": host, "port": port, "url": sitl.url}), flush=True)
    else:
        print(f"SITL on {host}:{port} (speed {cfg.speed:g}x, world {cfg.world}); clients connect with "
              f"{sitl.url}", flush=True)
    stats = sitl.run()
    out = {"exit": stats.exit, "sim_s": stats.sim_s, "wall_s": stats.wall_s,
           "realtime_factor": stats.realtime_factor, "setpoints_accepted": stats.setpoints_accepted,
           "setpoints_rejected": stats.setpoints_rejected, "offboard_failsafes": stats.offboard_failsafes,
           "min_clearance_m": stats.min_clearance_m, "min_lidar_m": stats.min_lidar_m,
           "pacing_slips": stats.pacing_slips, "slipped_wall_s": stats.slipped_wall_s,
           "signing": sitl.signing.stats.as_dict(), "commands": stats.commands}
    if args.json:
        print(json.dumps(out, default=str), flush=True)
    else:
        print(f"SITL stopped ({stats.exit}): {stats.sim_s:.1f} s simulated in {stats.wall_s:.1f} s "
              f"({stats.realtime_factor:.1f}x real time)", flush=True)
    return 0
