"""``bambi-fw companion``: the mission and flight controllers, talking MAVLink to the autopilot.

By default the controllers run in a child process under a supervisor that restarts it when
it dies (see bambi_fw.companion.supervisor); ``--no-supervise`` runs them in this process.
"""

from __future__ import annotations

import argparse
import json
import sys

from bambi_fw.cli._args import existing_file, integer, mavlink_url, number

NAME = "companion"
HELP = "Run the companion (mission + flight controller FSMs); triggered by MAV_CMD 2720 from a ground station."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--connect", required=True, type=mavlink_url,
                        help="pymavlink URL of the autopilot, e.g. udpout:127.0.0.1:14540")
    parser.add_argument("--field", default=None, type=existing_file,
                        help="field boundary (GeoJSON/KML); default the sample field")
    parser.add_argument("--speed-m-s", type=number(0.1, 30.0), default=4.0, help="coverage speed, m/s (default 4)")
    parser.add_argument("--ceiling-agl", type=number(2.0, 500.0), default=120.0,
                        help="highest altitude a 2720 trigger may ask for, m above home (default 120)")
    parser.add_argument("--failsafe-hold-s", type=number(0.0, 600.0), default=5.0,
                        help="after a fault in the air: hold this long (autopilot s), then RTL (default 5)")
    parser.add_argument("--missions", type=integer(1), default=None, help="exit after this many completed missions")
    parser.add_argument("--max-wall-s", type=number(0.0, 1e7, lo_open=True), default=None,
                        help="exit after this wall time, s")
    parser.add_argument("--signing-passphrase", default=None, help="MAVLink 2 signing passphrase")
    parser.add_argument("--lockstep", action="store_true",
                        help="answer the autopilot's step requests (TIMESYNC) after each controller step, so "
                             "a lockstep SITL (bambi-fw sitl --lockstep) waits for this companion")
    parser.add_argument("--no-supervise", action="store_true",
                        help="run in this process, without the supervisor that restarts a dead companion")
    parser.add_argument("--inject-fault", default=None, metavar="raise|kill:STATE",
                        help="tests only: raise an exception / SIGKILL the companion at its first tick in "
                             "STATE (a mission state, or FC_<flight-controller state>); first process only")
    parser.add_argument("--restarted", default=None, help=argparse.SUPPRESS)  # set by the supervisor
    parser.add_argument("--json", action="store_true", help="print the final status as JSON")


def _config(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    from bambi_fw.companion import McConfig
    from bambi_fw.companion.trigger import TriggerLimits

    return McConfig(field_path=args.field, speed_m_s=args.speed_m_s,
                    limits=TriggerLimits(ceiling_agl_m=args.ceiling_agl),
                    failsafe_hold_s=args.failsafe_hold_s, inject_fault=args.inject_fault)


def _supervised(args: argparse.Namespace) -> int:
    from bambi_fw.companion.supervisor import describe_exit, last_json, supervise

    child = ["--connect", args.connect, "--speed-m-s", repr(args.speed_m_s), "--ceiling-agl", repr(args.ceiling_agl),
             "--failsafe-hold-s", repr(args.failsafe_hold_s), "--json"]
    if args.field:
        child += ["--field", str(args.field)]
    if args.missions is not None:
        child += ["--missions", str(args.missions)]
    if args.signing_passphrase:
        child += ["--signing-passphrase", args.signing_passphrase]
    if args.lockstep:
        child += ["--lockstep"]
    first = ["--inject-fault", args.inject_fault] if args.inject_fault else []
    res = supervise(child, first_only=first, max_wall_s=args.max_wall_s)
    status = last_json(res.last_stdout)
    status["supervisor"] = {"restarts": res.restarts, "gave_up": res.gave_up,
                            "exits": [(round(t, 3), describe_exit(c)) for t, c in res.exits]}
    _print(args, status)
    return 1 if res.gave_up else 0


def _print(args: argparse.Namespace, status: dict) -> None:  # type: ignore[type-arg]
    if args.json:
        print(json.dumps(status, default=str), flush=True)
    else:
        print(f"companion stopped in {status.get('state')}: {status.get('missions_completed')} mission(s) completed, "
              f"{status.get('aborts')} abort(s), {status.get('faults')} fault(s)", flush=True)


def run(args: argparse.Namespace) -> int:
    try:
        cfg = _config(args)  # checked before a process is started
    except ValueError as exc:
        print(f"bambi-fw companion: {exc}", file=sys.stderr)
        return 2
    if not args.no_supervise:
        return _supervised(args)
    from bambi_fw.companion import run_companion
    from bambi_fw.mavlink.signing import key_from_passphrase

    key = key_from_passphrase(args.signing_passphrase) if args.signing_passphrase else None
    import signal
    import threading

    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())  # end cleanly and still report
    status = run_companion(args.connect, cfg, max_wall_s=args.max_wall_s, signing_key=key,
                           stop_after_missions=args.missions, stop=stop, restarted=args.restarted,
                           lockstep=args.lockstep)
    _print(args, status)
    return 0
