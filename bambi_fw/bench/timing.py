"""Repeat-and-summarise timing: median and spread, never a pass/fail threshold.

A measurement is ``repeats`` timed runs of ``number`` calls each; ``number`` is
calibrated so one run lasts about ``min_run_s``. The garbage collector is off
while a run is timed, as in :mod:`timeit`.
"""

from __future__ import annotations

import gc
import math
import time
from dataclasses import asdict, dataclass
from typing import Any, Callable, Sequence

import numpy as np


@dataclass(frozen=True)
class Timing:
    """Summary of one measurement, per item (one item = one message, one call, ...).

    Attributes:
        median_ns: median over the repeats, ns per item.
        p25_ns: 25th percentile, ns per item.
        p75_ns: 75th percentile, ns per item.
        min_ns: fastest repeat, ns per item.
        max_ns: slowest repeat, ns per item.
        repeats: timed runs.
        items: items per timed run (calls x items per call).
    """

    median_ns: float
    p25_ns: float
    p75_ns: float
    min_ns: float
    max_ns: float
    repeats: int
    items: int

    @property
    def iqr_rel(self) -> float:
        """Interquartile range relative to the median (0.05 = 5 %)."""
        return (self.p75_ns - self.p25_ns) / self.median_ns if self.median_ns > 0 else math.nan

    def to_json(self) -> dict[str, Any]:
        """Plain dict for the JSON report."""
        return asdict(self)

    @classmethod
    def from_samples(cls, per_item_ns: Sequence[float], items: int) -> "Timing":
        """Summarise per-item times (ns) of several runs."""
        a = np.asarray(per_item_ns, dtype=np.float64)
        return cls(
            median_ns=float(np.median(a)),
            p25_ns=float(np.percentile(a, 25)),
            p75_ns=float(np.percentile(a, 75)),
            min_ns=float(a.min()),
            max_ns=float(a.max()),
            repeats=int(a.size),
            items=int(items),
        )


def _run(calls: Sequence[Callable[[], object]]) -> int:
    gc_was = gc.isenabled()
    gc.disable()
    try:
        t0 = time.perf_counter_ns()
        for c in calls:
            c()
        return time.perf_counter_ns() - t0
    finally:
        if gc_was:
            gc.enable()


def measure(
    make_calls: Callable[[int], Sequence[Callable[[], object]]],
    items_per_call: int,
    repeats: int,
    min_run_s: float,
    max_number: int = 1_000_000,
) -> Timing:
    """Time ``number`` calls per run, ``repeats`` runs; per-item times in ns.

    Args:
        make_calls: ``make_calls(number)`` returns the zero-argument callables of one
            run. It is called before each run, outside the timed region, so it can
            reset state or hand out fresh inputs.
        items_per_call: items (messages) one call processes.
        repeats: timed runs.
        min_run_s: calibrate ``number`` so one run takes at least this long, s.
        max_number: upper bound on calls per run.
    """
    # calibration (doubles as warm-up)
    number = 1
    while True:
        dt_ns = _run(make_calls(number))
        if dt_ns >= min_run_s * 1e9 or number >= max_number:
            break
        grow = 2 if dt_ns <= 0 else min(10.0, max(2.0, 1.2 * min_run_s * 1e9 / dt_ns))
        number = min(max_number, int(math.ceil(number * grow)))
    samples = []
    for _ in range(repeats):
        calls = make_calls(number)
        samples.append(_run(calls) / (number * items_per_call))
    return Timing.from_samples(samples, number * items_per_call)


def measure_loop(
    run_once: Callable[[], int],
    setup: Callable[[], None],
    repeats: int,
) -> Timing:
    """Time a function that runs its own loop over ``items`` and returns that count.

    ``setup()`` runs untimed before every repeat (e.g. to reset a module state).
    """
    samples = []
    items = 0
    setup()
    run_once()  # warm-up
    for _ in range(repeats):
        setup()
        gc_was = gc.isenabled()
        gc.disable()
        try:
            t0 = time.perf_counter_ns()
            items = run_once()
            dt = time.perf_counter_ns() - t0
        finally:
            if gc_was:
                gc.enable()
        samples.append(dt / items)
    return Timing.from_samples(samples, items)
