"""Latency benchmarks of the avoidance module (same as ``bambi-fw bench``).

Usage: python benchmarks/bench_avoidance.py [--json FILE] [--png FILE] [--quick]
Not collected by pytest (tests/ is the only test path); see benchmarks/README.md.
"""

from __future__ import annotations

import sys

from bambi_fw.cli.bench import main

if __name__ == "__main__":
    sys.exit(main())
