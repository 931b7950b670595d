"""``bambi-fw px4``: the avoidance module as a PX4 firmware patch, in real PX4 SITL (SIH).

Actions:
  build    prepare the PX4 sources, apply native/px4/patches, build px4_sitl_bambi (`make px4-sitl`)
  run      start the patched PX4 headless (plus the lidar bridge's link) and print its ports
  house    house approach at 5 m/s in OFFBOARD with the patch off / thesis2018 / spec
  replay   bit-exact check of a PX4 ULog's avoidance cycles against the host build
  mavsdk   MAVSDK in process: arm, takeoff, offboard square, mission, RTL, land
  demo     all of it, with the mission on PX4 beside `bambi-fw sitl`, and a report (`make px4-demo`)
  fmu      flight-controller firmware (px4_fmu-v6x, px4_fmu-v4) patched and unpatched: sizes, stack,
           the firmware's module objects bit for bit in qemu, CPU budget (`make px4-fmu`)
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import time
from pathlib import Path
from typing import Any

NAME = "px4"
HELP = "Real PX4 SITL with the avoidance patch: build, run, house approach, ULog bit-exact replay, MAVSDK, demo."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from bambi_fw.cli._args import integer, number

    speed = number(0.1, 20.0)
    sub = parser.add_subparsers(dest="action", metavar="ACTION")
    sub.required = True
    b = sub.add_parser("build", help="build the patched PX4 SITL (prints the build time)")
    b.add_argument("--jobs", type=integer(1, 64), default=None, help="compile jobs (default PX4_JOBS or 2)")
    b.add_argument("--board", choices=("sitl", "fmu-v6x", "fmu-v4"), default="sitl",
                   help="sitl (default) or a flight-controller firmware (NuttX; needs px4-nuttx-src.tar.gz)")
    b.add_argument("--unpatched", action="store_true", help="flight controller: build the pinned tree without the patch")
    b.add_argument("--json", action="store_true")
    f = sub.add_parser("fmu", help="build px4_fmu-v6x / px4_fmu-v4 patched and unpatched; sizes, stack, "
                       "firmware objects in qemu, CPU budget")
    f.add_argument("--board", action="append", choices=("fmu-v6x", "fmu-v4"), default=None,
                   help="board (repeat; default both)")
    f.add_argument("--vectors", type=integer(100, 10_000_000), default=100_000, help="cross-check vectors per board")
    f.add_argument("--no-unpatched", action="store_true", help="skip the unpatched firmware (no size deltas)")
    f.add_argument("--no-build", action="store_true", help="measure the firmware already built")
    f.add_argument("--jobs", type=integer(1, 64), default=None, help="compile jobs (default PX4_JOBS or 2)")
    f.add_argument("--out", default="build/px4/fmu", help="summary.json / summary.md go here")
    f.add_argument("--json", action="store_true")
    r = sub.add_parser("run", help="start the patched PX4 SITL headless and print its ports")
    r.add_argument("--speed", type=speed, default=1.0, help="PX4_SIM_SPEED_FACTOR (default 1)")
    r.add_argument("--workdir", default="build/px4/runs/run", help="PX4 working directory (emptied first)")
    r.add_argument("--param", action="append", default=[], metavar="NAME=VALUE", help="PX4 parameter at boot")
    r.add_argument("--duration", type=number(0.0, 1e7, lo_open=True), default=None, help="stop after this many wall seconds")
    r.add_argument("--json", action="store_true")
    h = sub.add_parser("house", help="house approach per profile (min distance, outcome, bit-exact replay)")
    h.add_argument("--out", default="out/px4/house")
    h.add_argument("--speed", type=speed, default=4.0)
    h.add_argument("--case", action="append", default=None, help="only these cases (repeat); default all")
    h.add_argument("--json", action="store_true")
    p = sub.add_parser("replay", help="replay a PX4 ULog's vehicle_collision_avoidance_thrust through the host build")
    p.add_argument("ulog", help="PX4 .ulg file")
    p.add_argument("--json", action="store_true")
    m = sub.add_parser("mavsdk", help="MAVSDK 4.1 flight against PX4 SITL")
    m.add_argument("--out", default="out/px4/mavsdk")
    m.add_argument("--speed", type=speed, default=4.0)
    m.add_argument("--json", action="store_true")
    d = sub.add_parser("demo", help="mission on PX4 and on bambi-fw sitl, house approach, bit-exact check, MAVSDK")
    d.add_argument("--out", default="out/px4")
    d.add_argument("--speed", type=speed, default=4.0)
    d.add_argument("--smoke", action="store_true", help="short versions (what `make test` runs)")


def _params(items: list[str]) -> dict[str, float | int]:
    out: dict[str, float | int] = {}
    for it in items:
        name, sep, val = it.partition("=")
        if not sep:
            raise ValueError(f"--param {it!r}: expected NAME=VALUE")
        out[name.strip()] = int(val) if val.strip().lstrip("-").isdigit() else float(val)
    return out


def run(args: argparse.Namespace) -> int:
    from bambi_fw.px4 import Px4BuildError, Px4SitlError, Px4SourcesUnavailable

    try:
        return int(_ACTIONS[args.action](args))
    except (Px4SourcesUnavailable, Px4BuildError, Px4SitlError, ValueError, FileNotFoundError) as exc:
        msg = str(exc).strip().splitlines()
        print(f"bambi-fw px4 {args.action}: {msg[0] if msg else exc!r}", file=sys.stderr)
        if len(msg) > 1:
            print("\n".join(msg[1:]), file=sys.stderr)
        return 2


def _build(args: argparse.Namespace) -> int:
    from dataclasses import asdict, replace

    from bambi_fw.px4.build import build, default_config, fmu_config

    if args.board == "sitl":
        if args.unpatched:
            raise ValueError("--unpatched: only for a flight-controller board (--board fmu-v6x or fmu-v4)")
        cfg = default_config()
    else:
        cfg = fmu_config(args.board, patched=not args.unpatched)
    if args.jobs:
        cfg = replace(cfg, jobs=args.jobs)
    res = build(cfg)
    if args.json:
        print(json.dumps(asdict(res), indent=2))
    else:
        print(f"built {res.target} ({res.origin}) in {res.build_s:.0f} s at -j{res.jobs} "
              f"(+{res.prepare_s:.0f} s preparing; ccache hits {res.ccache_hits}, misses {res.ccache_misses}): "
              f"{res.binary}")
    return 0


def _run(args: argparse.Namespace) -> int:
    from bambi_fw.px4 import Px4Sitl
    from bambi_fw.px4.house import start_bridge_link

    px4 = Px4Sitl(workdir=Path(args.workdir), speed=args.speed, params=_params(args.param))
    stop = {"flag": False}

    def _term(*_: Any) -> None:
        stop["flag"] = True

    signal.signal(signal.SIGTERM, _term)
    signal.signal(signal.SIGINT, _term)
    px4.start()
    try:
        start_bridge_link(px4)
        from bambi_fw.px4.lidar_bridge import BRIDGE_LOCAL_PORT, BRIDGE_REMOTE_PORT

        info = {"ports": px4.ports.as_dict(), "lidar_bridge_link": {"px4_local": BRIDGE_LOCAL_PORT,
                                                                    "remote": BRIDGE_REMOTE_PORT},
                "workdir": str(px4.workdir), "log_dir": str(px4.log_dir), "speed": px4.speed}
        if args.json:
            print(json.dumps(info), flush=True)
        else:
            p = px4.ports
            print(f"PX4 SITL (SIH quad, {px4.speed:g}x) running in {px4.workdir}\n"
                  f"  ground station: {p.gcs_url}   (PX4 binds {p.gcs_local})\n"
                  f"  offboard / API: {p.offboard_url}   (PX4 binds {p.offboard_local}; MAVSDK {p.mavsdk_url})\n"
                  f"  lidar bridge:   udpin:127.0.0.1:{BRIDGE_REMOTE_PORT}   (PX4 binds {BRIDGE_LOCAL_PORT}; "
                  f"`bambi-fw lidar-bridge`)\n  logs: {px4.log_dir}\nCtrl-C stops.", flush=True)
        t0 = time.monotonic()
        while not stop["flag"] and px4.running:
            if args.duration is not None and time.monotonic() - t0 > args.duration:
                break
            time.sleep(0.2)
    finally:
        code = px4.stop()
    logs = [str(p) for p in px4.ulog_files()]
    print(json.dumps({"exit": code, "ulogs": logs}) if args.json else f"stopped; ULog: {', '.join(logs) or 'none'}")
    return 0


def _house(args: argparse.Namespace) -> int:
    from bambi_fw.px4.house import HouseConfig, run_all
    from bambi_fw.px4.report import house_table

    s = run_all(HouseConfig(out=Path(args.out), speed=args.speed), args.case)
    print(json.dumps(s, indent=2, default=str) if args.json else house_table(s))
    return 0


def _replay(args: argparse.Namespace) -> int:
    from bambi_fw.px4.replay import replay

    r = replay(Path(args.ulog))
    if args.json:
        print(json.dumps(r.as_dict(), indent=2))
    else:
        print(f"{r.ulog}: {r.cycles} cycles logged, {r.replayed} replayed through the host build "
              f"({r.ingests} scans), mismatches: {r.mismatches}, cycle gaps: {r.cycle_gaps}"
              + (f"; first mismatch: {json.dumps(r.first_mismatch)}" if r.first_mismatch else ""))
    return 0 if r.mismatches == 0 and r.replayed > 0 else 1


def _mavsdk(args: argparse.Namespace) -> int:
    from bambi_fw.px4.mavsdk_flight import fly

    r = fly(Path(args.out), speed=args.speed)
    print(json.dumps(r, indent=2, default=str) if args.json else "\n".join(f"{k}: {v}" for k, v in r.items()))
    return 0 if r.get("ok") else 1


def _demo(args: argparse.Namespace) -> int:
    from bambi_fw.px4.report import run_demo

    s = run_demo(Path(args.out), speed=args.speed, smoke=args.smoke)
    print((Path(args.out) / "report.md").read_text())
    return 0 if s.get("ok") else 1


def _fmu(args: argparse.Namespace) -> int:
    from bambi_fw.px4.fmu import FmuError, run

    boards = tuple(dict.fromkeys(args.board or ("fmu-v6x", "fmu-v4")))
    try:
        doc = run(boards, n_vectors=args.vectors, build=not args.no_build, unpatched=not args.no_unpatched,
                  jobs=args.jobs, out_dir=Path(args.out),
                  say=lambda m: print(f"[fmu] {m}", file=sys.stderr, flush=True))
    except FmuError as exc:
        print(f"bambi-fw px4 fmu: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(doc, indent=1))
    else:
        print((Path(args.out) / "summary.md").read_text())
    return 0 if doc["ok"] else 1


_ACTIONS = {"fmu": _fmu, "build": _build, "run": _run, "house": _house, "replay": _replay, "mavsdk": _mavsdk, "demo": _demo}
