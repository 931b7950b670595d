"""The benchmark suite produces its report (structure and sanity only, never speeds)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from bambi_fw.bench import HEADLINE_FIELDS, BenchConfig, run_suite
from bambi_fw.bench.report import markdown, write_json, write_png
from bambi_fw.bench.timing import Timing
from bambi_fw.bench.workload import make_workload

TINY = BenchConfig(
    quick=True, repeats=2, min_run_s=0.0005, batch_sizes=(1, 50), valid_counts=(8, 72),
    per_message_n=50, api_n=10, overhead_calls=500, frames_n=10, reference_per_message_n=2,
    reference_batch_sizes=(1, 50), callgrind_valid_counts=(72,), headline_batch=50, cortex=False,
)


@pytest.fixture(scope="module")
def report_json(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, Path]:
    rep = run_suite(TINY)
    out = tmp_path_factory.mktemp("bench")
    write_json(rep, out / "bench.json")
    write_png(rep, out / "bench.png")
    assert "| measurement |" in markdown(rep)
    return json.loads((out / "bench.json").read_text()), out


def test_every_headline_field_is_a_positive_number_or_explained(report_json: tuple[dict, Path]) -> None:
    # GIVEN a minimal run WHEN the JSON is read THEN each headline field is there, and is
    # either a positive finite number or null with a reason in not_available
    doc, _ = report_json
    for name in HEADLINE_FIELDS:
        assert name in doc, name
        value = doc[name]
        if value is None:
            assert doc["not_available"].get(name), f"{name} is null without a reason"
        else:
            assert isinstance(value, float) and math.isfinite(value) and value > 0, (name, value)


def test_core_timings_are_always_measured(report_json: tuple[dict, Path]) -> None:
    doc, _ = report_json
    for name in ("c_batch_ns_per_msg", "c_call_ns", "cffi_overhead_ns", "pymavlink_decode_ns"):
        assert doc[name] is not None, name
    assert doc["sanity"]["rejected_scans"] == {"8": 0, "72": 0}
    growth = doc["growth"]["c_batch"]["72"]
    assert set(growth) == {"1", "50"}
    for t in growth.values():
        assert 0 < t["p25_ns"] <= t["median_ns"] <= t["p75_ns"]
        assert t["repeats"] == TINY.repeats


def test_png_is_written(report_json: tuple[dict, Path]) -> None:
    _, out = report_json
    assert (out / "bench.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_timing_summary_orders_its_percentiles() -> None:
    t = Timing.from_samples([3.0, 1.0, 2.0, 10.0], items=4)
    assert (t.min_ns, t.median_ns, t.max_ns) == (1.0, 2.5, 10.0)
    assert t.p25_ns <= t.median_ns <= t.p75_ns


def test_workload_has_the_requested_number_of_valid_readings() -> None:
    wl = make_workload(20, valid=8)
    d = wl.msgs["distances_cm"]
    valid = (d >= wl.msgs["min_distance_cm"][:, None]) & (d <= wl.msgs["max_distance_cm"][:, None])
    assert (valid.sum(axis=1) == 8).all()
    assert (wl.now_us[1:] > wl.now_us[:-1]).all()
