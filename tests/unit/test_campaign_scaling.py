"""measure_scaling on real loopback LocalClusters, at a tiny size: what it reports.

The figures themselves depend on the machine (they are reported by ``bambi-fw campaign
--scaling``, not asserted); what is checked is that each is what its name says: encounters
per second for each worker count over the same runs, the speed-up as their ratio, and the
machine's load beside them.
"""

from __future__ import annotations

import os

import pytest

from bambi_fw.campaign.driver import measure_scaling


@pytest.fixture(scope="module")
def scaling() -> dict:  # type: ignore[type-arg]
    return measure_scaling(seed=3, n_runs=6, workers=(1, 2), chunk=3)


def test_rates_for_each_worker_count_and_their_ratio(scaling: dict) -> None:  # type: ignore[type-arg]
    assert scaling["n_runs"] == 6 and scaling["chunk"] == 3 and scaling["cpus"] == os.cpu_count()
    rates = scaling["rates_per_s"]
    assert sorted(rates) == ["1", "2"] and all(r > 0.0 for r in rates.values())
    assert scaling["speedup_1_to_2"] == pytest.approx(rates["2"] / rates["1"])
    assert sorted(scaling["load_avg_1min"]) == ["1", "2"]
    assert all(v >= 0.0 for v in scaling["load_avg_1min"].values())


def test_one_worker_count_has_no_speedup() -> None:
    out = measure_scaling(seed=3, n_runs=2, workers=(1,), chunk=2)
    assert list(out["rates_per_s"]) == ["1"] and "speedup_1_to_2" not in out
