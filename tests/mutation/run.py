"""``make mutate``: the C pass and the mutmut pass, each on a copy of the tree; the report.

    python -m tests.mutation.run [--c-per-file N|all] [--seed S] [--jobs J] [--no-c]
        [--no-python] [--modules avoidance,frames,...] [--tests PATH ...] [--out build/mutation]
        [--report-only]

Writes ``OUT/c.{json,md}`` and ``OUT/python.{json,md}`` (every mutant, each survivor's diff)
and ``OUT/summary.json`` (per module: killed / survived / timeout); prints the summary as JSON.
Exit status 0 whatever the score (the score is a figure to read, not a gate: the gate is the
smoke set in ``make test``), 2 for bad arguments.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from tests.mutation import c_pass, python_pass, report
from tests.mutation.explained import EXPLAINED
from tests.mutation.modules import PYTHON_MODULES, PYTHON_TESTS
from tests.mutation.scratch import ScratchTree


def _per_file(text: str) -> int | None:
    if text == "all":
        return None
    n = int(text)
    if n < 1:
        raise argparse.ArgumentTypeError("--c-per-file must be >= 1 or 'all'")
    return n


def _modules(text: str) -> list[str]:
    mods = [m for m in text.split(",") if m]
    bad = [m for m in mods if m not in PYTHON_MODULES]
    if bad:
        raise argparse.ArgumentTypeError(f"unknown module(s) {bad}; use {sorted(PYTHON_MODULES)}")
    return mods


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tests.mutation.run", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--c-per-file", type=_per_file, default=40,
                    help="C mutants drawn per source file (default 40; 'all': every site)")
    ap.add_argument("--seed", type=int, default=17, help="seed of the C sample")
    ap.add_argument("--jobs", type=int, default=2, help="parallel copies / mutmut children")
    ap.add_argument("--no-c", action="store_true", help="skip the C pass")
    ap.add_argument("--no-python", action="store_true", help="skip the mutmut pass")
    ap.add_argument("--modules", type=_modules, default=list(PYTHON_MODULES),
                    help="Python report modules for mutmut (comma-separated)")
    ap.add_argument("--tests", nargs="+", default=None, metavar="PATH",
                    help="test files/dirs mutmut selects from instead of the default selection "
                         "(tests/mutation/modules.py: PYTHON_TESTS); fewer tests run faster and "
                         "give a lower bound of the score")
    ap.add_argument("--out", type=Path, default=Path("build/mutation"))
    ap.add_argument("--collect-python", type=Path, default=None, metavar="TREE",
                    help="write the Python report from a mutmut run in TREE (e.g. one cut short)")
    ap.add_argument("--report-only", action="store_true",
                    help="re-write the reports from OUT/{c,python}.json (e.g. after explaining survivors)")
    args = ap.parse_args(argv)
    if args.jobs < 1:
        ap.error("--jobs must be >= 1")
    missing = [t for t in args.tests or [] if not (Path(t.split("::")[0])).exists()]
    if missing:
        ap.error(f"--tests: no such file or directory: {missing}")
    args.out.mkdir(parents=True, exist_ok=True)
    summary: dict[str, object] = {}
    if args.collect_python is not None:
        rows = python_pass.collect(args.collect_python, args.modules)
        meta = {"modules": {m: PYTHON_MODULES[m] for m in args.modules}, "mutants": len(rows),
                "collected_from": str(args.collect_python)}
        summary["python"] = report.write(args.out, "python", rows, meta, EXPLAINED)
        (args.out / "summary.json").write_text(json.dumps(summary, indent=1))
        print(json.dumps(summary, indent=1))
        return 0
    if args.report_only:
        for name in ("c", "python"):
            f = args.out / f"{name}.json"
            if f.exists():
                data = json.loads(f.read_text())
                summary[name] = report.write(args.out, name, data["mutants"], data["meta"], EXPLAINED)
        (args.out / "summary.json").write_text(json.dumps(summary, indent=1))
        print(json.dumps(summary, indent=1))
        return 0
    if not args.no_c:
        from tqdm import tqdm

        bar = tqdm(desc="C mutants", unit="mutant", file=sys.stderr)
        counts: dict[str, int] = {}

        partial = args.out / "c.partial.jsonl"  # every row as it comes (a run cut short keeps them)
        partial.write_text("")

        def progress(row: dict) -> None:  # type: ignore[type-arg]
            with partial.open("a") as fh:
                fh.write(json.dumps(row) + "\n")
            counts[row["outcome"]] = counts.get(row["outcome"], 0) + 1
            bar.update(1)
            bar.set_postfix(counts)

        t0 = time.perf_counter()
        rows, meta = c_pass.run(args.c_per_file, args.seed, args.jobs, progress)
        bar.close()
        meta["wall_s"] = round(time.perf_counter() - t0, 1)
        summary["c"] = report.write(args.out, "c", rows, meta, EXPLAINED)
    if not args.no_python:
        t0 = time.perf_counter()
        with ScratchTree() as tree:
            rows = python_pass.run(tree, args.modules, args.jobs, args.tests)
        meta = {"modules": {m: PYTHON_MODULES[m] for m in args.modules}, "mutants": len(rows),
                "tests": args.tests or PYTHON_TESTS, "wall_s": round(time.perf_counter() - t0, 1)}
        summary["python"] = report.write(args.out, "python", rows, meta, EXPLAINED)
    (args.out / "summary.json").write_text(json.dumps(summary, indent=1))
    print(json.dumps(summary, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
