"""Latency benchmarks of the avoidance module (``bambi-fw bench``, ``make bench``).

Measures and reports (median, spread, ratios, side by side in one run); it never
fails because a machine is slow. See benchmarks/README.md for what each row means.
"""

from bambi_fw.bench.suite import HEADLINE_FIELDS, BenchConfig, BenchReport, run_suite

__all__ = ["BenchConfig", "BenchReport", "HEADLINE_FIELDS", "run_suite"]
