"""measure_scaling's bookkeeping on a recording stand-in for Dask's client and a set clock.

``test_campaign_scaling.py`` runs it on real loopback LocalClusters (that it works there); this
file checks, without a cluster, what it hands out and how it turns the clock into figures: one
cluster per worker count with that many workers, a warm-up of one two-run chunk per worker
outside the timed part, every run of the list exactly once in chunks of ``chunk`` inside it,
profiles taken in turn (index-major), and rate = runs / timed seconds.
"""

from __future__ import annotations

import contextlib
import os
from typing import Any, Iterator

import pytest

from bambi_fw.campaign import driver
from bambi_fw.campaign.encounter import PROFILES


class FakeClient:
    """Records every call; ``gather`` advances the set clock by ``seconds_per_run`` per run."""

    def __init__(self, n_workers: int, clock: list[float], seconds_per_run: float) -> None:
        self.n_workers = n_workers
        self.clock = clock
        self.seconds_per_run = seconds_per_run
        self.ran: list[Any] = []
        self.submitted: list[tuple[Any, int, list[tuple[str, int]], bool]] = []
        self.gathers: list[list[int]] = []

    def run(self, fn: Any) -> None:
        self.ran.append(fn())

    def submit(self, fn: Any, seed: int, keys: list[tuple[str, int]], pure: bool = True) -> int:
        self.submitted.append((fn, seed, list(keys), pure))
        return len(self.submitted) - 1

    def gather(self, futs: list[int]) -> None:
        self.gathers.append(list(futs))
        self.clock[0] += self.seconds_per_run * sum(len(self.submitted[f][2]) for f in futs)


@pytest.fixture
def fake(monkeypatch: pytest.MonkeyPatch) -> dict[str, Any]:
    state: dict[str, Any] = {"clock": [100.0], "clients": [], "scheduler": [], "load": 0.0}

    @contextlib.contextmanager
    def fake_dask_client(scheduler: str | None = None, n_workers: int = 2) -> Iterator[FakeClient]:
        state["scheduler"].append(scheduler)
        c = FakeClient(n_workers, state["clock"], 0.25 if n_workers == 1 else 0.125)
        state["clients"].append(c)
        yield c

    def fake_load() -> tuple[float, float, float]:
        state["load"] += 1.5
        return (state["load"], 9.0, 9.0)

    monkeypatch.setattr(driver, "dask_client", fake_dask_client)
    monkeypatch.setattr(driver.time, "perf_counter", lambda: state["clock"][0])
    monkeypatch.setattr(os, "getloadavg", fake_load)
    return state


def test_one_local_cluster_per_worker_count_with_that_many_workers(fake: dict[str, Any]) -> None:
    driver.measure_scaling(seed=7, n_runs=8, workers=(1, 2, 3), chunk=3)
    assert fake["scheduler"] == [None, None, None]
    assert [c.n_workers for c in fake["clients"]] == [1, 2, 3]
    # the encounter module is imported on every worker before anything is timed
    assert all(len(c.ran) == 1 and c.ran[0].__name__ == "bambi_fw" for c in fake["clients"])


def test_warm_up_is_one_two_run_chunk_per_worker_gathered_before_the_clock(fake: dict[str, Any]) -> None:
    driver.measure_scaling(seed=7, n_runs=8, workers=(1, 2), chunk=3)
    keys = [(PROFILES[i % len(PROFILES)], i // len(PROFILES)) for i in range(8)]
    for c in fake["clients"]:
        warm = c.submitted[:c.n_workers]
        assert all(fn is driver.run_chunk and seed == 7 and k == keys[:2] and pure is False
                   for fn, seed, k, pure in warm)
        assert c.gathers[0] == list(range(c.n_workers))


def test_every_run_once_in_chunks_profiles_in_turn(fake: dict[str, Any]) -> None:
    out = driver.measure_scaling(seed=7, n_runs=8, workers=(2,), chunk=3)
    c = fake["clients"][0]
    timed = c.submitted[c.n_workers:]
    assert [len(k) for _, _, k, _ in timed] == [3, 3, 2]
    assert all(fn is driver.run_chunk and seed == 7 and pure is False for fn, seed, _, pure in timed)
    flat = [key for _, _, k, _ in timed for key in k]
    n_p = len(PROFILES)
    assert flat == [(PROFILES[i % n_p], i // n_p) for i in range(8)]
    assert c.gathers[1] == list(range(c.n_workers, c.n_workers + 3))
    assert out["n_runs"] == 8 and out["chunk"] == 3 and out["cpus"] == os.cpu_count()


def test_rate_is_runs_over_the_timed_seconds_and_speedup_their_ratio(fake: dict[str, Any]) -> None:
    out = driver.measure_scaling(seed=7, n_runs=8, workers=(1, 2), chunk=4)
    # timed part only: 8 runs at 0.25 s (1 worker) and at 0.125 s (2 workers); the warm-up's
    # runs moved the clock too but before t0
    assert out["rates_per_s"] == {"1": pytest.approx(8 / 2.0), "2": pytest.approx(8 / 1.0)}
    assert out["speedup_1_to_2"] == pytest.approx(2.0)
    # the load is read after each worker count's timed part, once each
    assert out["load_avg_1min"] == {"1": 1.5, "2": 3.0}


def test_without_both_one_and_two_workers_there_is_no_speedup(fake: dict[str, Any]) -> None:
    out = driver.measure_scaling(seed=7, n_runs=4, workers=(2, 3), chunk=2)
    assert sorted(out["rates_per_s"]) == ["2", "3"] and "speedup_1_to_2" not in out
    out = driver.measure_scaling(seed=7, n_runs=4, workers=(1,), chunk=2)
    assert "speedup_1_to_2" not in out


def test_defaults_are_two_hundred_runs_in_chunks_of_ten_on_one_and_two_workers(
        fake: dict[str, Any]) -> None:
    out = driver.measure_scaling()
    assert out["n_runs"] == 200 and out["chunk"] == 10
    assert [c.n_workers for c in fake["clients"]] == [1, 2]
    c = fake["clients"][0]
    assert c.submitted[0][1] == 12345 and len(c.submitted) == 1 + 20
