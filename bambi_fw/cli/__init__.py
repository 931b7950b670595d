"""The ``bambi-fw`` command line.

Every sub-command is one module in this package that defines::

    NAME: str                      # the sub-command, e.g. "demo"
    HELP: str                      # one line for ``bambi-fw --help``
    def add_arguments(parser: argparse.ArgumentParser) -> None: ...
    def run(args: argparse.Namespace) -> int: ...

Modules are discovered at start-up, so adding a command never touches this file.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from types import ModuleType
from typing import Sequence


def _commands() -> tuple[list[ModuleType], dict[str, BaseException]]:
    mods = []
    broken: dict[str, BaseException] = {}
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        try:
            mod = importlib.import_module(f"{__name__}.{info.name}")
        except Exception as exc:  # one broken command must not take the others down
            broken[info.name.replace("_", "-")] = exc
            continue
        if hasattr(mod, "NAME") and hasattr(mod, "run"):
            mods.append(mod)
    return mods, broken


def _unavailable(name: str, exc: BaseException):  # type: ignore[no-untyped-def]
    def run(args: argparse.Namespace) -> int:
        print(f"bambi-fw {name}: unavailable in this installation: {exc!r}; "
              "reinstall the package (make install)", file=sys.stderr)
        return 2

    return run


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="bambi-fw",
        description="Avoidance firmware module, its harness and the coverage flight around it.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    mods, broken = _commands()
    for mod in mods:
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        try:
            mod.add_arguments(p)
        except Exception as exc:
            broken[mod.NAME] = exc
            continue
        p.set_defaults(_run=mod.run)
    for name, err in broken.items():
        p = sub.choices.get(name) or sub.add_parser(name, help="(unavailable)")
        p.set_defaults(_run=_unavailable(name, err))
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args._run(args))
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
