"""``bambi-fw sitl``: the simulator behind a PX4-like MAVLink 2 endpoint (UDP)."""

from __future__ import annotations

import argparse
import json
import signal
import sys
from pathlib import Path
from typing import Any

from bambi_fw.cli._args import CliError, check_out_dir, check_out_file, integer, mavlink_url, number, triple

#: = bambi_fw.mavlink.sitl.DEFAULT_HOME (not imported here: --help must stay light)
DEFAULT_HOME = (46.452895, 11.490920, 1445.0)
HOME = triple(("lat", "lon", "alt"), ((-90.0, 90.0), (-180.0, 180.0), (-500.0, 9000.0)))

NAME = "sitl"
HELP = "Run the simulated vehicle behind a PX4-like MAVLink 2 endpoint (UDP, loopback by default)."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--connect", default="udpin:127.0.0.1:14540", type=mavlink_url,
                        help="udpin:HOST:PORT (bind; PORT 0 = OS-assigned) or udpout:HOST:PORT "
                             "(default udpin:127.0.0.1:14540, PX4 SITL's offboard-API port)")
    parser.add_argument("--speed", type=number(0.01, 1000.0), default=1.0, help="simulated seconds per wall second (default 1)")
    parser.add_argument("--lockstep", action="store_true",
                        help="simulated time advances only when every lockstep client answered the step "
                             "(TIMESYNC; bambi-fw companion --lockstep); --speed is then a cap")
    parser.add_argument("--lockstep-clients", type=integer(0, 16), default=1,
                        help="lockstep clients the clock waits for at boot (default 1)")
    parser.add_argument("--world", default="house", help="obstacle world: empty, house, tower, trees, field-house (default house)")
    parser.add_argument("--home", default=DEFAULT_HOME, type=HOME,
                        help="home = GPS_GLOBAL_ORIGIN as LAT,LON,ALT (deg, deg, m AMSL)")
    parser.add_argument("--out", default=None, help="write sitl.ulg, sitl.csv and sitl.tlog here")
    parser.add_argument("--signing-passphrase", default=None,
                        help="MAVLink 2 signing: key = SHA-256 of this passphrase (unsigned frames rejected)")
    parser.add_argument("--max-sim-s", type=number(0.0, 1e9, lo_open=True), default=None, help="stop after this much simulated time")
    parser.add_argument("--max-wall-s", type=number(0.0, 1e9, lo_open=True), default=None, help="stop after this much wall time")
    parser.add_argument("--port-file", default=None, help="write the bound UDP port to this file")
    parser.add_argument("--json", action="store_true", help="print the bound address and, at the end, "
                                                              "the counters as JSON lines")


def parse_home(text: str) -> tuple[float, float, float]:
    try:
        lat, lon, alt = HOME(text)
    except argparse.ArgumentTypeError as exc:
        raise ValueError(f"--home {exc}") from None
    return lat, lon, alt


def check_world(option: str, name: str) -> None:
    from bambi_fw.mavlink.sitl import world_names

    if name not in world_names():
        raise CliError(f"{option} {name!r}: unknown world; one of {', '.join(world_names())}")


def run(args: argparse.Namespace) -> int:
    from bambi_fw.mavlink.signing import key_from_passphrase
    from bambi_fw.mavlink.sitl import Sitl, SitlConfig

    check_world("--world", args.world)
    check_out_dir("--out", args.out)
    check_out_file("--port-file", args.port_file)
    home = parse_home(args.home) if isinstance(args.home, str) else tuple(args.home)
    try:
        cfg = SitlConfig(connect=args.connect, speed=args.speed, world=args.world, home=home,  # type: ignore[arg-type]
                         out_dir=Path(args.out) if args.out else None,
                         signing_key=key_from_passphrase(args.signing_passphrase) if args.signing_passphrase else None,
                         max_sim_s=args.max_sim_s, max_wall_s=args.max_wall_s,
                         lockstep=args.lockstep, lockstep_min_clients=args.lockstep_clients)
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
           "offboard_refused": stats.offboard_refused,
           "min_clearance_m": stats.min_clearance_m, "min_lidar_m": stats.min_lidar_m,
           "pacing_slips": stats.pacing_slips, "slipped_wall_s": stats.slipped_wall_s,
           "lockstep_steps": stats.lockstep_steps, "lockstep_dropped": stats.lockstep_dropped,
           "signing": sitl.signing.stats.as_dict(), "commands": stats.commands}
    if args.json:
        print(json.dumps(out, default=str), flush=True)
    else:
        print(f"SITL stopped ({stats.exit}): {stats.sim_s:.1f} s simulated in {stats.wall_s:.1f} s "
              f"({stats.realtime_factor:.1f}x real time)", flush=True)
    return 0
