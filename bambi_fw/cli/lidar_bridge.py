"""``bambi-fw lidar-bridge``: PX4's pose in, ray-cast world, OBSTACLE_DISTANCE out (PX4 SIH has no obstacles)."""

from __future__ import annotations

import argparse
import json
import signal
import sys
from typing import Any

NAME = "lidar-bridge"
HELP = "Ray-cast a project world from PX4's pose (MAVLink ODOMETRY) and send OBSTACLE_DISTANCE at the sensor rate."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from bambi_fw.cli._args import number

    BRIDGE_REMOTE_PORT = 14591  # = bambi_fw.px4.lidar_bridge.BRIDGE_REMOTE_PORT (not imported: --help stays light)

    parser.add_argument("--connect", default=f"udpin:127.0.0.1:{BRIDGE_REMOTE_PORT}",
                        help=f"PX4 link (default udpin:127.0.0.1:{BRIDGE_REMOTE_PORT}, the link `bambi-fw px4 run` "
                             "starts for the bridge)")
    parser.add_argument("--world", default="house", help="world of `bambi-fw sitl` (default house)")
    parser.add_argument("--lidar", default="rplidar", choices=["rplidar", "benewake"], help="sensor preset")
    parser.add_argument("--convention", default="spec", choices=["spec", "original"],
                        help="OBSTACLE_DISTANCE encoding: spec (MAVLink spec) or original (mavros 2018)")
    parser.add_argument("--pose-rate", type=number(1.0, 1000.0), default=100.0, help="ODOMETRY rate asked of PX4, Hz (PX4 time)")
    parser.add_argument("--speed", type=number(0.1, 20.0), default=4.0, help="PX4's speed factor (latency in PX4 time)")
    parser.add_argument("--max-wall-s", type=number(0.0, 1e7, lo_open=True), default=None, help="stop after this much wall time")
    parser.add_argument("--ready-file", default=None, help="write this file once the first scan is sent")
    parser.add_argument("--json", action="store_true", help="print the statistics as one JSON line at the end")


def run(args: argparse.Namespace) -> int:
    from bambi_fw.px4.lidar_bridge import LidarBridge, LidarBridgeConfig

    try:
        bridge = LidarBridge(LidarBridgeConfig(connect=args.connect, world=args.world, lidar=args.lidar,
                                               convention=args.convention, pose_rate_hz=args.pose_rate,
                                               speed=args.speed, max_wall_s=args.max_wall_s,
                                               ready_file=args.ready_file))
    except (ValueError, KeyError) as exc:
        print(f"bambi-fw lidar-bridge: {exc}", file=sys.stderr)
        return 2

    def _term(signum: int, *_: Any) -> None:
        print(f"bambi-fw lidar-bridge: signal {signum}, stopping", file=sys.stderr, flush=True)
        bridge.stop()

    signal.signal(signal.SIGTERM, _term)
    if not args.json:
        print(f"lidar bridge on {args.connect}: world {args.world}, {args.lidar} ({args.convention})", flush=True)
    stats = bridge.run().summary(args.speed)
    print(json.dumps(stats) if args.json else json.dumps(stats, indent=2), flush=True)
    return 0
