"""Rules of the test suite itself, checked on its source: no test is rerun on failure.

A rerun hides a defect that fails half the time in three CI runs out of four; the multi-process
tests run the SITL in lockstep instead (bambi_fw.sitl.pacing.LockstepPacer).
"""

from __future__ import annotations

import re
from pathlib import Path

TESTS = Path(__file__).resolve().parents[1]
RERUN = re.compile(r"mark\.flaky|\breruns\s*=|--reruns|pytest_rerunfailures")


def test_no_test_carries_a_rerun_marker() -> None:
    offenders = []
    for path in sorted(TESTS.rglob("*.py")):
        if path == Path(__file__).resolve():
            continue
        for n, line in enumerate(path.read_text().splitlines(), 1):
            if RERUN.search(line):
                offenders.append(f"{path.relative_to(TESTS)}:{n}: {line.strip()}")
    assert offenders == [], "rerun markers: " + "; ".join(offenders)


def test_the_rule_sees_a_marker() -> None:
    # the pattern is not vacuous: each spelling a rerun can take is caught
    for line in ("pytestmark = pytest.mark.flaky(reruns=1, reruns_delay=2)", "@pytest.mark.flaky",
                 'addopts = "--reruns 2"'):
        assert RERUN.search(line), line
