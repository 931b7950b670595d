"""The C mutation pass: each mutant written into a copy of native/src, rebuilt, tested."""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Callable

from tests.mutation.c_mutants import CMutant, sample
from tests.mutation.modules import C_FILES, C_TESTS, RUN_ENV
from tests.mutation.scratch import ScratchTree


def baseline_seconds(tree: ScratchTree, tests: list[str]) -> float:
    """Duration of the clean run (which must pass: a mutant is only killed by a test that
    passes on the original)."""
    run = tree.pytest(tests, timeout_s=3600.0, extra_env=RUN_ENV)
    if run.outcome != "survived":
        raise RuntimeError(f"the unmutated tree fails its own tests:\n{run.tail}")
    return run.seconds


def run_one(tree: ScratchTree, m: CMutant, tests: list[str], timeout_s: float,
            builds: tuple[str, ...] = ("native", "simcore")) -> dict[str, Any]:
    """Apply one mutant in ``tree``, rebuild, test, restore. Returns the report row."""
    original = tree.read(m.path)
    row: dict[str, Any] = {"module": m.path.rsplit("/", 1)[-1], "file": m.path, "id": m.ident,
                           "operator": m.operator, "line": m.line, "diff": m.diff(original)}
    t0 = time.perf_counter()
    try:
        tree.write(m.path, m.apply(original))
        ok, log = tree.build(builds)
        if not ok:
            row.update(outcome="build_error", detail=log[-400:])
        else:
            res = tree.pytest(tests, timeout_s=timeout_s, extra_env=RUN_ENV)
            row.update(outcome=res.outcome, detail=res.tail[-600:])
    finally:
        tree.write(m.path, original)
    row["seconds"] = round(time.perf_counter() - t0, 2)
    return row


def run(per_file: int | None, seed: int, jobs: int, progress: Callable[[dict[str, Any]], None],
        files: list[str] = C_FILES, tests: list[str] = C_TESTS) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Sample ``per_file`` mutants of every C file (None: all) and run them on ``jobs`` copies."""
    trees = [ScratchTree() for _ in range(max(1, jobs))]
    try:
        per = [sample(f, trees[0].read(f), per_file, seed) for f in files]
        # round robin over the files, so that a run cut short still covers each of them
        mutants = [m for k in range(max(map(len, per), default=0)) for ms in per if k < len(ms) for m in [ms[k]]]
        base = baseline_seconds(trees[0], tests)
        timeout = 3.0 * base + 60.0
        todo = list(mutants)
        rows: list[dict[str, Any]] = []

        def worker(tree: ScratchTree) -> None:
            while todo:
                try:
                    m = todo.pop(0)
                except IndexError:
                    return
                row = run_one(tree, m, tests, timeout)
                rows.append(row)
                progress(row)

        with ThreadPoolExecutor(len(trees)) as ex:
            list(ex.map(worker, trees))
        # the copies end as they started: rebuild once and check it still passes
        ok, _ = trees[0].build(("native", "simcore"))
        meta = {"mutants": len(mutants), "baseline_s": round(base, 1), "timeout_s": round(timeout, 1),
                "per_file": per_file, "seed": seed, "tests": tests, "restored_build_ok": ok}
        return sorted(rows, key=lambda r: (r["file"], r["line"], r["id"])), meta
    finally:
        for t in trees:
            t.close()
