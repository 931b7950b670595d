"""Campaign bookkeeping at its edges, on hand-made records (no encounter is flown).

What a user meets rarely but must not be surprised by: the default worker count handed to the
cluster, a clock too coarse to advance over a run, a directory that repair cannot fix, a quiet
campaign writing nothing on stderr, a missing shard's number staying reserved, a manifest
without its optional lists (hand-made, or the first write interrupted) holding orphans, and
damaged-record lookups for profiles or entries a shard does not describe.
"""

from __future__ import annotations

import contextlib
import json
from pathlib import Path
from typing import Any, Iterator, Sequence

import pytest

from bambi_fw.campaign import driver, shards
from bambi_fw.campaign.space import SPACE_VERSION


def _rec(profile: str, index: int, collision: bool = False) -> dict[str, Any]:
    return {"profile": profile, "index": index, "collision": collision, "clearance_m": 1.0 + index / 8}


@pytest.fixture
def fake_chunks(monkeypatch: pytest.MonkeyPatch) -> None:
    def fake(seed: int, keys: Sequence[tuple[str, int]], space: str = "full") -> list[dict[str, Any]]:
        return [_rec(p, i) for p, i in keys]

    monkeypatch.setattr(driver, "run_chunk", fake)


def test_the_default_cluster_has_two_workers(tmp_path: Path, fake_chunks: None,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    seen: list[tuple[Any, int]] = []
    real = driver._executor

    @contextlib.contextmanager
    def recording(scheduler: str | None, n_workers: int) -> Iterator[Any]:
        seen.append((scheduler, n_workers))
        with real("inline", n_workers) as pair:
            yield pair

    monkeypatch.setattr(driver, "_executor", recording)
    driver.run_campaign(tmp_path, 2, seed=1, profiles=("spec",), progress=False)
    assert seen == [(None, 2)]          # no scheduler: a LocalCluster of two workers


def test_a_clock_that_does_not_advance_gives_no_rate_rather_than_a_division_by_zero(
        tmp_path: Path, fake_chunks: None, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(driver.time, "perf_counter", lambda: 42.0)
    s = driver.run_campaign(tmp_path, 3, seed=1, profiles=("spec",), scheduler="inline", progress=False)
    assert s.ran == 3 and s.wall_s == 0.0 and s.rate_per_s == 0.0
    assert shards.read_manifest(tmp_path)["sessions"][-1]["rate_per_s"] is None


def test_a_directory_repair_cannot_fix_is_refused_naming_it(tmp_path: Path, fake_chunks: None,
                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    stuck = shards.ShardCheck(good=[], damaged=[], orphans=[tmp_path / "shards" / "shard-000009.parquet"],
                              temporaries=[])
    monkeypatch.setattr(shards, "repair", lambda out, log=None: stuck)
    with pytest.raises(ValueError) as ei:
        driver.run_campaign(tmp_path, 2, seed=1, profiles=("spec",), scheduler="inline", progress=False)
    assert str(ei.value).startswith(f"{tmp_path}: shards could not be repaired: ")


def test_without_progress_a_campaign_writes_nothing_on_stderr(tmp_path: Path, fake_chunks: None,
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    driver.run_campaign(tmp_path, 30, seed=1, profiles=("spec",), scheduler="inline", progress=False)
    assert capsys.readouterr().err == ""


def test_a_missing_shards_number_stays_reserved(tmp_path: Path) -> None:
    out = tmp_path / "c"
    shards.write_manifest(out, 3, 10, ["spec"])
    shards.write_shard(out, [_rec("spec", 0)])
    second = shards.write_shard(out, [_rec("spec", 1)])
    second.unlink()                     # gone from disk, still in the manifest
    assert shards.write_shard(out, [_rec("spec", 2)]).name == "shard-000002.parquet"


def _bare_manifest(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / shards.MANIFEST).write_text(json.dumps({"seed": 1, "space": "full", "space_version": SPACE_VERSION,
                                                   "format": shards.FORMAT, "n": 9, "profiles": ["spec"]}))


def test_repair_of_orphans_under_a_manifest_without_its_lists(tmp_path: Path) -> None:
    # a readable shard from a campaign of the same seed, and a partial file, both unlisted
    donor = tmp_path / "donor"
    shards.write_manifest(donor, 1, 9, ["spec"])
    whole = shards.write_shard(donor, [_rec("spec", 4), _rec("spec", 5)])
    out = tmp_path / "c"
    _bare_manifest(out)
    d = shards.shard_dir(out)
    d.mkdir(parents=True)
    (d / whole.name).write_bytes(whole.read_bytes())
    (d / "shard-000003.parquet").write_bytes(b"PAR1 partial")
    log: list[str] = []
    assert shards.repair(out, log=log.append).ok
    m = shards.read_manifest(out)
    assert [e["file"] for e in m["shards"]] == [whole.name]
    assert [(e["file"], e["reason"]) for e in m["damaged"]] == [("shard-000003.parquet", "orphan: ArrowInvalid")]
    assert m["completed"] == {"spec": [[4, 5]]} and len(log) == 2
    assert shards.done_keys(out) == {("spec", 4), ("spec", 5)}


def test_damaged_record_for_a_profile_or_an_entry_a_shard_does_not_describe(tmp_path: Path) -> None:
    out = tmp_path / "c"
    shards.write_manifest(out, 3, 10, ["spec", "px4cp"])
    a = shards.write_shard(out, [_rec("spec", 0), _rec("spec", 1)])
    a.write_bytes(b"x")                 # damaged, holds spec only
    assert shards.damaged_record(out, "spec", 1) == f"its shard {a.name} is damaged (size 1 bytes, " \
        f"{shards.read_manifest(out)['shards'][0]['bytes']} recorded)"
    assert shards.damaged_record(out, "px4cp", 1) is None
    shards.repair(out, log=lambda line: None)
    # flown again into a good shard: no longer "not flown again", though its old shard is listed
    shards.write_shard(out, [_rec("spec", 1)])
    assert shards.damaged_record(out, "spec", 1) is None
    assert shards.damaged_record(out, "spec", 0).startswith(f"its shard {a.name} was damaged")  # type: ignore[union-attr]
    # a hand-edited damaged entry without ranges is no record's shard
    m = shards.read_manifest(out)
    m["damaged"].append({"file": "shard-000099.parquet", "reason": "hand-made"})
    shards.save_manifest(out, m)
    assert shards.damaged_record(out, "px4cp", 7) is None
