"""Campaign bookkeeping on hand-made records: shards, manifest, repair, and the driver's resume.

No encounter is flown here: the driver's worker task (``run_chunk``) is replaced by one that
returns records made from the key, so each test states exactly which records a campaign
directory must hold, and which damage repair must find, in milliseconds. The flown
campaigns (Dask, kill -9 at random times) are tests/integration/test_campaign*.py.
"""

from __future__ import annotations

import hashlib
import json
import warnings
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import pytest

from bambi_fw.campaign import driver, shards
from bambi_fw.campaign.encounter import PROFILES
from bambi_fw.campaign.space import SPACE_VERSION


def _rec(profile: str, index: int, collision: bool = False) -> dict[str, Any]:
    return {"profile": profile, "index": index, "collision": collision, "clearance_m": 1.0 + index / 8}


def _campaign(tmp_path: Path, seed: int = 3, n: int = 10) -> Path:
    out = tmp_path / "c"
    shards.write_manifest(out, seed, n, ["spec", "px4cp"])
    return out


# ---- ranges ----------------------------------------------------------------------------------
@pytest.mark.parametrize("indices, expected", [
    ([], []),
    ([4], [[4, 4]]),
    ([3, 1, 2], [[1, 3]]),
    ([0, 1, 3, 4, 4, 7], [[0, 1], [3, 4], [7, 7]]),
    (lambda: (x for x in (9, 8, 5)), [[5, 5], [8, 9]]),  # a generator, made per run
    (["2", 3.0], [[2, 3]]),
])
def test_ranges_are_sorted_inclusive_and_merge_neighbours(indices: Any, expected: list[list[int]]) -> None:
    assert shards.ranges(indices() if callable(indices) else indices) == expected


def test_in_ranges_includes_both_ends() -> None:
    rs = [[2, 4], [9, 9]]
    assert [i for i in range(12) if shards._in_ranges(i, rs)] == [2, 3, 4, 9]


# ---- the manifest ----------------------------------------------------------------------------
def test_write_manifest_records_the_campaign_and_grows_n_and_profiles(tmp_path: Path) -> None:
    out = tmp_path / "new" / "dir"
    m = shards.write_manifest(out, 5, 20, ["spec"])
    on_disk = json.loads((out / shards.MANIFEST).read_text())
    assert on_disk == m
    assert {k: m[k] for k in ("seed", "space", "space_version", "format", "n", "profiles")} == \
        {"seed": 5, "space": "full", "space_version": SPACE_VERSION, "format": "parquet-1", "n": 20,
         "profiles": ["spec"]}
    assert m["shards"] == [] and m["damaged"] == [] and m["sessions"] == [] and m["completed"] == {}
    m2 = shards.write_manifest(out, 5, 8, ["px4cp", "spec"], extra={"physics": {"a": 1}})
    assert m2["n"] == 20 and m2["profiles"] == ["px4cp", "spec"] and m2["physics"] == {"a": 1}


@pytest.mark.parametrize("seed, space, word", [(6, "full", "seed 5"), (5, "envelope", "space 'full'")])
def test_a_resume_with_another_seed_or_space_is_refused(tmp_path: Path, seed: int, space: str, word: str) -> None:
    shards.write_manifest(tmp_path, 5, 4, ["spec"])
    before = (tmp_path / shards.MANIFEST).read_bytes()
    with pytest.raises(ValueError, match="another --out") as ei:
        shards.write_manifest(tmp_path, seed, 4, ["spec"], space=space)
    assert word in str(ei.value)
    assert (tmp_path / shards.MANIFEST).read_bytes() == before


def test_a_manifest_of_another_format_or_version_is_refused(tmp_path: Path) -> None:
    shards.write_manifest(tmp_path, 5, 4, ["spec"])
    m = json.loads((tmp_path / shards.MANIFEST).read_text())
    (tmp_path / shards.MANIFEST).write_text(json.dumps({**m, "space_version": SPACE_VERSION - 1}))
    with pytest.raises(ValueError, match=f"version {SPACE_VERSION - 1}"):
        shards.write_manifest(tmp_path, 5, 4, ["spec"])
    m["space_version"] = SPACE_VERSION
    (tmp_path / shards.MANIFEST).write_text(json.dumps({**m, "format": "parquet-0"}))
    with pytest.raises(ValueError, match="format 'parquet-0', this version writes 'parquet-1'"):
        shards.write_manifest(tmp_path, 5, 4, ["spec"])
    del m["format"]
    (tmp_path / shards.MANIFEST).write_text(json.dumps(m))
    with pytest.raises(ValueError, match="format 'csv'"):
        shards.write_manifest(tmp_path, 5, 4, ["spec"])


def test_csv_shards_without_a_manifest_are_refused(tmp_path: Path) -> None:
    shards.shard_dir(tmp_path).mkdir(parents=True)
    (shards.shard_dir(tmp_path) / "shard-000000.csv").write_text("profile,index\n")
    with pytest.raises(ValueError, match="CSV shards"):
        shards.write_manifest(tmp_path, 5, 4, ["spec"])
    assert not (tmp_path / shards.MANIFEST).exists()


@pytest.mark.parametrize("text, word", [(None, "not a campaign directory"), ("{", "damaged manifest"),
                                        ("[1, 2]", "not a JSON object"), (b"\xff\xfe", "damaged manifest")])
def test_read_manifest_names_what_is_wrong(tmp_path: Path, text: Any, word: str) -> None:
    if isinstance(text, bytes):
        (tmp_path / shards.MANIFEST).write_bytes(text)
    elif text is not None:
        (tmp_path / shards.MANIFEST).write_text(text)
    with pytest.raises((FileNotFoundError, ValueError), match=word):
        shards.read_manifest(tmp_path)


# ---- writing shards --------------------------------------------------------------------------
def test_write_shard_numbers_files_and_records_size_checksum_and_ranges(tmp_path: Path) -> None:
    out = _campaign(tmp_path)
    a = shards.write_shard(out, [_rec("spec", 0), _rec("spec", 1), _rec("px4cp", 0), _rec("spec", 3)])
    b = shards.write_shard(out, [_rec("spec", 2)])
    assert (a.name, b.name) == ("shard-000000.parquet", "shard-000001.parquet")
    m = shards.read_manifest(out)
    e = m["shards"][0]
    assert e["file"] == a.name and e["rows"] == 4 and e["bytes"] == a.stat().st_size
    assert e["sha256"] == hashlib.sha256(a.read_bytes()).hexdigest()
    assert e["ranges"] == {"spec": [[0, 1], [3, 3]], "px4cp": [[0, 0]]}
    assert m["completed"] == {"px4cp": [[0, 0]], "spec": [[0, 3]]}
    assert not list(shards.shard_dir(out).glob(".*tmp"))  # nothing left of the writes
    assert shards.read_records(out) == sorted(
        [_rec("spec", 0), _rec("spec", 1), _rec("px4cp", 0), _rec("spec", 3), _rec("spec", 2)],
        key=lambda r: (r["profile"], r["index"]))


def test_write_shard_never_reuses_the_number_of_a_damaged_or_stray_file(tmp_path: Path) -> None:
    out = _campaign(tmp_path)
    m = shards.read_manifest(out)
    m["damaged"] = [{"file": "shard-000004.parquet", "reason": "checksum mismatch", "ranges": {}}]
    shards.save_manifest(out, m)
    assert shards.write_shard(out, [_rec("spec", 0)]).name == "shard-000005.parquet"
    (shards.shard_dir(out) / "shard-000009.parquet").write_bytes(b"stray")
    assert shards.write_shard(out, [_rec("spec", 1)]).name == "shard-000010.parquet"


def test_write_shard_refuses_no_rows_and_mixed_fields(tmp_path: Path) -> None:
    out = _campaign(tmp_path)
    with pytest.raises(ValueError, match="no rows"):
        shards.write_shard(out, [])
    with pytest.raises(ValueError, match="same fields in the same order"):
        shards.write_shard(out, [_rec("spec", 0), {"index": 1, "profile": "spec", "collision": False,
                                                    "clearance_m": 1.0}])
    assert shards.read_manifest(out)["shards"] == []
    assert not list(shards.shard_dir(out).glob("*.parquet"))


# ---- checking, repairing, reading ------------------------------------------------------------
def _three_shards(tmp_path: Path) -> tuple[Path, list[Path]]:
    out = _campaign(tmp_path)
    paths = [shards.write_shard(out, [_rec("spec", 0), _rec("spec", 1)]),
             shards.write_shard(out, [_rec("spec", 2), _rec("px4cp", 2, collision=True)]),
             shards.write_shard(out, [_rec("spec", 3)])]
    return out, paths


def test_check_shards_tells_missing_resized_and_altered_shards_apart(tmp_path: Path) -> None:
    out, (a, b, c) = _three_shards(tmp_path)
    assert shards.check_shards(out).ok and len(shards.check_shards(out).good) == 3
    a.unlink()
    data = bytearray(b.read_bytes())
    data[len(data) // 2] ^= 0x01  # same size, other bytes
    b.write_bytes(bytes(data))
    c.write_bytes(c.read_bytes() + b"\0")
    chk = shards.check_shards(out)
    assert not chk.ok and chk.good == []
    assert [(e["file"], why) for e, why in chk.damaged] == [
        (a.name, "missing"), (b.name, "checksum mismatch"),
        (c.name, f"size {c.stat().st_size} bytes, {c.stat().st_size - 1} recorded")]


def test_check_shards_lists_orphans_and_temporaries(tmp_path: Path) -> None:
    out, _ = _three_shards(tmp_path)
    d = shards.shard_dir(out)
    (d / "shard-000007.parquet").write_bytes(b"x")
    (d / ".shard-000008.parquet.tmp").write_bytes(b"x")
    chk = shards.check_shards(out)
    assert len(chk.good) == 3 and chk.damaged == []
    assert chk.orphans == [d / "shard-000007.parquet"] and chk.temporaries == [d / ".shard-000008.parquet.tmp"]
    assert not chk.ok


def test_read_records_leaves_damaged_shards_out_with_a_warning(tmp_path: Path) -> None:
    out, (a, b, c) = _three_shards(tmp_path)
    b.write_bytes(b.read_bytes()[:-3])
    with pytest.warns(shards.DamagedShardWarning, match=f"1 damaged shard.*{b.name}"):
        recs = shards.read_records(out)
    assert [(r["profile"], r["index"]) for r in recs] == [("spec", 0), ("spec", 1), ("spec", 3)]
    assert shards.done_keys(out) == {("spec", 0), ("spec", 1), ("spec", 3)}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        shards.repair(out, log=lambda line: None)
        assert len(shards.read_records(out)) == 3  # after repair: no warning


def test_repair_moves_damaged_shards_aside_and_says_what_will_be_flown_again(tmp_path: Path) -> None:
    out, (a, b, c) = _three_shards(tmp_path)
    b.write_bytes(b"garbage")
    a.unlink()
    log: list[str] = []
    chk = shards.repair(out, log=log.append)
    assert chk.ok and [e["file"] for e in chk.good] == [c.name]
    assert log == [f"campaign: shard {a.name} damaged (missing): its 2 record(s) will be flown again",
                   f"campaign: shard {b.name} damaged (size 7 bytes, "
                   f"{shards.read_manifest(out)['damaged'][1]['bytes']} recorded): its 2 record(s) will be flown again"]
    q = shards.quarantine_dir(out)
    assert sorted(p.name for p in q.iterdir()) == [b.name]
    m = shards.read_manifest(out)
    assert [(e["file"], e["reason"]) for e in m["damaged"]] == [(a.name, "missing"), (b.name, m["damaged"][1]["reason"])]
    assert m["completed"] == {"spec": [[3, 3]]}
    assert shards.damaged_record(out, "px4cp", 2) == (
        f"its shard {b.name} was damaged ({m['damaged'][1]['reason']}) and it has not been flown again yet")
    assert shards.damaged_record(out, "spec", 3) is None
    assert shards.damaged_record(out, "spec", 9) is None


def test_damaged_record_before_repair_names_the_shard(tmp_path: Path) -> None:
    out, (a, b, c) = _three_shards(tmp_path)
    b.unlink()
    assert shards.damaged_record(out, "px4cp", 2) == f"its shard {b.name} is damaged (missing)"
    assert shards.damaged_record(out, "spec", 2) == f"its shard {b.name} is damaged (missing)"
    assert shards.damaged_record(out, "spec", 1) is None
    assert shards.damaged_record(out, "px4cp", 1) is None


def test_repair_adopts_a_whole_orphan_and_moves_a_broken_or_overlapping_one_aside(tmp_path: Path) -> None:
    out, (a, b, c) = _three_shards(tmp_path)
    d = shards.shard_dir(out)
    # a shard written (renamed) but not yet entered in the manifest: take it out of the manifest
    whole = shards.write_shard(out, [_rec("spec", 4), _rec("spec", 5), _rec("px4cp", 4)])
    m = shards.read_manifest(out)
    m["shards"] = m["shards"][:-1]
    shards.save_manifest(out, m)
    broken = d / "shard-000020.parquet"
    broken.write_bytes(b"PAR1 partial")
    overlapping = d / "shard-000021.parquet"
    overlapping.write_bytes(a.read_bytes())  # the records of shard 0 again
    (d / ".shard-000022.parquet.tmp").write_bytes(b"partial")
    log: list[str] = []
    chk = shards.repair(out, log=log.append)
    assert chk.ok
    assert log == [f"campaign: shard {whole.name} was written but not yet in the manifest: adopted (3 records)",
                   f"campaign: shard {broken.name} not in the manifest and unreadable (ArrowInvalid): moved aside",
                   f"campaign: shard {overlapping.name} not in the manifest and unreadable (ValueError): moved aside"]
    m = shards.read_manifest(out)
    adopted = m["shards"][-1]
    assert adopted["file"] == whole.name and adopted["rows"] == 3
    assert adopted["sha256"] == hashlib.sha256(whole.read_bytes()).hexdigest()
    assert adopted["ranges"] == {"spec": [[4, 5]], "px4cp": [[4, 4]]}
    assert [(e["file"], e["reason"], e["ranges"]) for e in m["damaged"]] == [
        (broken.name, "orphan: ArrowInvalid", {}), (overlapping.name, "orphan: ValueError", {})]
    assert sorted(p.name for p in shards.quarantine_dir(out).iterdir()) == [broken.name, overlapping.name]
    assert not list(d.glob(".*.tmp"))
    assert m["completed"] == {"px4cp": [[2, 2], [4, 4]], "spec": [[0, 5]]}


def test_repair_of_a_sound_directory_changes_nothing(tmp_path: Path) -> None:
    out, _ = _three_shards(tmp_path)
    before = (out / shards.MANIFEST).read_bytes()
    log: list[str] = []
    assert shards.repair(out, log=log.append).ok
    assert log == [] and (out / shards.MANIFEST).read_bytes() == before


def test_repair_reports_on_stderr_without_a_log(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out, (a, _, _) = _three_shards(tmp_path)
    a.unlink()
    shards.repair(out)
    assert capsys.readouterr().err == f"campaign: shard {a.name} damaged (missing): its 2 record(s) will be flown again\n"


def test_copy_campaign_copies_shards_and_manifest(tmp_path: Path) -> None:
    out, _ = _three_shards(tmp_path)
    dst = tmp_path / "copy"
    shards.copy_campaign(out, dst)
    assert shards.check_shards(dst).ok and shards.read_records(dst) == shards.read_records(out)


# ---- the driver, with records made from the key ----------------------------------------------
class FakeChunks:
    """Stands in for run_chunk: a record per key, a collision at every index divisible by 3."""

    def __init__(self) -> None:
        self.calls: list[tuple[int, list[tuple[str, int]], str]] = []

    def __call__(self, seed: int, keys: Sequence[tuple[str, int]], space: str = "full") -> list[dict[str, Any]]:
        self.calls.append((seed, list(keys), space))
        return [_rec(p, i, collision=i % 3 == 0) for p, i in keys]


@pytest.fixture
def chunks(monkeypatch: pytest.MonkeyPatch) -> FakeChunks:
    fake = FakeChunks()
    monkeypatch.setattr(driver, "run_chunk", fake)
    return fake


def test_plan_is_index_major_and_skips_what_is_done() -> None:
    assert driver.plan(3, ["a", "b"], {("b", 0), ("a", 2)}) == [("a", 0), ("a", 1), ("b", 1), ("b", 2)]
    assert driver.plan(2, ["a"], {("a", 0), ("a", 1)}) == []


def test_run_campaign_runs_every_key_once_in_chunks_and_shards(tmp_path: Path, chunks: FakeChunks) -> None:
    s = driver.run_campaign(tmp_path, 7, seed=11, profiles=("spec", "px4cp"), scheduler="inline", chunk=4,
                            shard_size=5, progress=False)
    keys = [(p, i) for i in range(7) for p in ("spec", "px4cp")]
    assert [c[1] for c in chunks.calls] == [keys[k:k + 4] for k in range(0, 14, 4)]
    assert {c[0] for c in chunks.calls} == {11} and {c[2] for c in chunks.calls} == {"full"}
    assert (s.n, s.seed, s.ran, s.already_done, s.total_records, s.workers, s.interrupted) == \
        (7, 11, 14, 0, 14, 1, False)
    assert s.collisions == {"spec": 3, "px4cp": 3}  # indices 0, 3, 6
    # flushed when 5 or more are buffered (after chunks of 4: 8, then 4 + 2 at the end)
    assert [shards.read_manifest(tmp_path)["shards"][k]["rows"] for k in range(len(s.shards_written))] == [8, 6]
    assert sorted((r["profile"], r["index"]) for r in shards.read_records(tmp_path)) == sorted(keys)
    sess = shards.read_manifest(tmp_path)["sessions"]
    assert len(sess) == 1 and sess[0]["ran"] == 14 and sess[0]["scheduler"] == "inline"
    assert sess[0]["interrupted"] is False and sess[0]["rate_per_s"] > 0


def test_run_campaign_stop_after_then_resume_runs_only_the_rest(tmp_path: Path, chunks: FakeChunks) -> None:
    s1 = driver.run_campaign(tmp_path, 10, seed=2, profiles=("spec",), scheduler="inline", chunk=3,
                             shard_size=100, progress=False, stop_after=6)
    assert s1.interrupted and s1.ran == 6 and s1.total_records == 6  # stopped once 6 were written
    assert s1.collisions == {"spec": 2}  # 0, 3
    chunks.calls.clear()
    s2 = driver.run_campaign(tmp_path, 10, seed=2, profiles=("spec",), scheduler="inline", chunk=3,
                             shard_size=100, progress=False)
    assert [k for c in chunks.calls for k in c[1]] == [("spec", i) for i in range(6, 10)]
    assert (s2.already_done, s2.ran, s2.total_records, s2.interrupted) == (6, 4, 10, False)
    assert s2.collisions == {"spec": 4}  # 0, 3 from the first session, 6, 9 from this one
    assert [x["interrupted"] for x in shards.read_manifest(tmp_path)["sessions"]] == [True, False]
    chunks.calls.clear()
    s3 = driver.run_campaign(tmp_path, 10, seed=2, profiles=("spec",), scheduler="inline", progress=False)
    assert chunks.calls == [] and s3.ran == 0 and s3.already_done == 10 and s3.workers == 0
    assert s3.collisions == {"spec": 4}


def test_run_campaign_counts_only_records_inside_n_and_of_its_profiles(tmp_path: Path, chunks: FakeChunks) -> None:
    driver.run_campaign(tmp_path, 9, seed=2, profiles=("spec", "px4cp"), scheduler="inline", progress=False)
    s = driver.run_campaign(tmp_path, 4, seed=2, profiles=("spec",), scheduler="inline", progress=False)
    assert s.ran == 0 and s.collisions == {"spec": 2}  # 0 and 3; not 6 (>= n) nor px4cp's


def test_run_campaign_reflies_the_records_of_a_damaged_shard(tmp_path: Path, chunks: FakeChunks) -> None:
    driver.run_campaign(tmp_path, 6, seed=2, profiles=("spec",), scheduler="inline", chunk=2, shard_size=2,
                        progress=False)
    first = shards.shard_dir(tmp_path) / shards.read_manifest(tmp_path)["shards"][1]["file"]
    first.write_bytes(b"damaged")
    chunks.calls.clear()
    s = driver.run_campaign(tmp_path, 6, seed=2, profiles=("spec",), scheduler="inline", chunk=2,
                            progress=False)
    assert [k for c in chunks.calls for k in c[1]] == [("spec", 2), ("spec", 3)]
    assert s.already_done == 4 and s.ran == 2 and s.total_records == 6


@pytest.mark.parametrize("kw, word", [({"profiles": ("spec", "nope")}, "profile: 'nope'"),
                                      ({"n": 0}, "n must be >= 1, got 0"),
                                      ({"space": "moon"}, "space: 'moon'")])
def test_run_campaign_bad_arguments_name_the_field_and_write_nothing(tmp_path: Path, chunks: FakeChunks,
                                                                     kw: dict[str, Any], word: str) -> None:
    args: dict[str, Any] = {"n": 3, "profiles": ("spec",), **kw}
    with pytest.raises(ValueError, match=word):
        driver.run_campaign(tmp_path / "c", args.pop("n"), scheduler="inline", progress=False, **args)
    assert not (tmp_path / "c").exists() and chunks.calls == []


def test_profiles_default_to_every_profile(tmp_path: Path, chunks: FakeChunks) -> None:
    s = driver.run_campaign(tmp_path, 1, scheduler="inline", progress=False)
    assert s.profiles == list(PROFILES) and s.seed == 0
    assert sorted(p for p, _ in chunks.calls[0][1]) == sorted(PROFILES)


def test_defaults_chunk_20_shards_of_500_and_a_progress_bar(tmp_path: Path, chunks: FakeChunks,
                                                            capsys: pytest.CaptureFixture[str]) -> None:
    import time

    t0 = time.perf_counter()
    s = driver.run_campaign(tmp_path, 501, seed=4, profiles=("spec",), scheduler="inline")
    took = time.perf_counter() - t0
    assert [len(c[1]) for c in chunks.calls] == [20] * 25 + [1]
    assert [e["rows"] for e in shards.read_manifest(tmp_path)["shards"]] == [500, 1]
    err = capsys.readouterr().err
    assert "campaign seed 4: 100%" in err and "501/501" in err and "run/s" in err and "coll_spec=167" in err
    assert s.collisions == {"spec": 167}  # 0, 3, ..., 498
    assert s.out == str(tmp_path) and 0.0 < s.wall_s <= took
    assert s.rate_per_s == pytest.approx(501 / s.wall_s)
    sess = shards.read_manifest(tmp_path)["sessions"][-1]
    assert sess["rate_per_s"] == pytest.approx(sess["ran"] / sess["wall_s"]) and sess["wall_s"] > 0.0


def test_nothing_left_to_run_reports_no_rate(tmp_path: Path, chunks: FakeChunks) -> None:
    driver.run_campaign(tmp_path, 2, seed=4, profiles=("spec",), scheduler="inline", progress=False)
    s = driver.run_campaign(tmp_path, 2, seed=4, profiles=("spec",), scheduler="inline", progress=False)
    assert s.ran == 0 and s.rate_per_s == 0.0
    assert shards.read_manifest(tmp_path)["sessions"][-1]["rate_per_s"] is None


def test_a_record_at_index_n_is_not_counted(tmp_path: Path, chunks: FakeChunks) -> None:
    driver.run_campaign(tmp_path, 4, seed=2, profiles=("spec",), scheduler="inline", progress=False)
    s = driver.run_campaign(tmp_path, 3, seed=2, profiles=("spec",), scheduler="inline", progress=False)
    assert s.collisions == {"spec": 1}  # index 0; index 3 (a collision) lies outside n = 3


def test_an_envelope_campaign_records_its_physics_and_refuses_other_physics(tmp_path: Path,
                                                                              chunks: FakeChunks) -> None:
    from bambi_fw.campaign.space import physics_constants

    driver.run_campaign(tmp_path, 3, seed=8, profiles=("spec",), scheduler="inline", progress=False,
                        space="envelope-physics")
    m = shards.read_manifest(tmp_path)
    assert m["physics"] == physics_constants().as_dict() and m["space"] == "envelope-physics" and m["seed"] == 8
    assert {c[2] for c in chunks.calls} == {"envelope-physics"}
    # a resume under the same physics goes on
    assert driver.run_campaign(tmp_path, 4, seed=8, profiles=("spec",), scheduler="inline", progress=False,
                               space="envelope-physics").ran == 1
    m["physics"] = {**m["physics"], "a_brake_m_s2": -1.0}
    (tmp_path / shards.MANIFEST).write_text(json.dumps(m))
    before = (tmp_path / shards.MANIFEST).read_bytes()
    with pytest.raises(ValueError, match=r"campaign\.json: the envelope was sampled with .*use another --out"):
        driver.run_campaign(tmp_path, 5, seed=8, profiles=("spec",), scheduler="inline", progress=False,
                            space="envelope-physics")
    assert (tmp_path / shards.MANIFEST).read_bytes() == before


def test_a_full_space_campaign_records_no_physics(tmp_path: Path, chunks: FakeChunks) -> None:
    driver.run_campaign(tmp_path, 2, seed=8, profiles=("spec",), scheduler="inline", progress=False)
    assert "physics" not in shards.read_manifest(tmp_path)


def test_sigterm_stops_the_campaign_like_an_interrupt_and_the_handler_is_restored(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import os
    import signal

    calls = {"n": 0}

    def chunk_then_term(seed: int, keys: Sequence[tuple[str, int]], space: str = "full") -> list[dict[str, Any]]:
        calls["n"] += 1
        if calls["n"] == 3:
            os.kill(os.getpid(), signal.SIGTERM)  # as a scheduler's kill would
        return [_rec(p, i) for p, i in keys]

    monkeypatch.setattr(driver, "run_chunk", chunk_then_term)
    before = signal.getsignal(signal.SIGTERM)
    s = driver.run_campaign(tmp_path, 10, seed=1, profiles=("spec",), scheduler="inline", chunk=2, shard_size=100,
                            progress=False)
    assert s.interrupted and s.ran == 4 and s.total_records == 4  # the two chunks before the signal
    assert signal.getsignal(signal.SIGTERM) is before
    assert shards.read_manifest(tmp_path)["sessions"][-1]["interrupted"] is True


def test_a_campaign_off_the_main_thread_leaves_signals_alone(tmp_path: Path, chunks: FakeChunks) -> None:
    import signal
    import threading

    before = signal.getsignal(signal.SIGTERM)
    seen: list[Any] = []

    def run() -> None:
        seen.append(driver.run_campaign(tmp_path, 2, seed=1, profiles=("spec",), scheduler="inline", progress=False))

    t = threading.Thread(target=run)
    t.start()
    t.join(30.0)
    assert seen and seen[0].ran == 2 and signal.getsignal(signal.SIGTERM) is before


def test_a_manifest_with_only_the_campaign_keys_is_read_as_empty(tmp_path: Path) -> None:
    """A manifest written without the optional lists (an interrupted first write, a
    hand-made one): no shards, nothing damaged, and the next shard is number 0."""
    (tmp_path / shards.MANIFEST).write_text(json.dumps({"seed": 1, "space": "full", "space_version": SPACE_VERSION,
                                                        "format": shards.FORMAT, "n": 3, "profiles": ["spec"]}))
    assert shards.check_shards(tmp_path).ok and shards.read_records(tmp_path) == []
    assert shards.done_keys(tmp_path) == set() and shards.damaged_record(tmp_path, "spec", 0) is None
    assert shards.repair(tmp_path, log=lambda line: None).ok
    assert shards.write_shard(tmp_path, [_rec("spec", 0)]).name == "shard-000000.parquet"
    m = shards.read_manifest(tmp_path)
    m.pop("damaged", None)
    (tmp_path / shards.MANIFEST).write_text(json.dumps(m))
    assert shards.write_shard(tmp_path, [_rec("spec", 1)]).name == "shard-000001.parquet"
    (shards.shard_dir(tmp_path) / "shard-000001.parquet").unlink()
    log: list[str] = []
    assert shards.repair(tmp_path, log=log.append).ok and len(log) == 1
    assert [e["file"] for e in shards.read_manifest(tmp_path)["damaged"]] == ["shard-000001.parquet"]
    assert shards.damaged_record(tmp_path, "px4cp", 1) is None  # a profile the shard does not hold


def test_a_manifest_without_a_space_is_a_full_space_campaign(tmp_path: Path) -> None:
    shards.write_manifest(tmp_path, 5, 4, ["spec"])
    m = json.loads((tmp_path / shards.MANIFEST).read_text())
    del m["space"]
    (tmp_path / shards.MANIFEST).write_text(json.dumps(m))
    assert shards.write_manifest(tmp_path, 5, 4, ["spec"])["space"] == "full"
    with pytest.raises(ValueError, match="space 'full'"):
        shards.write_manifest(tmp_path, 5, 4, ["spec"], space="envelope")


def test_n_is_kept_from_the_manifest_when_a_resume_asks_for_fewer(tmp_path: Path) -> None:
    shards.write_manifest(tmp_path, 5, 1, ["spec"])
    assert shards.read_manifest(tmp_path)["n"] == 1
    assert shards.write_manifest(tmp_path, 5, 0, ["spec"])["n"] == 1


def test_two_damaged_shards_on_disk_are_both_moved_aside(tmp_path: Path) -> None:
    out, (a, b, c) = _three_shards(tmp_path)
    b.write_bytes(b"x")
    c.write_bytes(b"y")
    assert shards.repair(out, log=lambda line: None).ok
    assert sorted(p.name for p in shards.quarantine_dir(out).iterdir()) == [b.name, c.name]


def test_the_damaged_shard_warning_points_at_the_caller(tmp_path: Path) -> None:
    out, (a, _, _) = _three_shards(tmp_path)
    a.unlink()
    with pytest.warns(shards.DamagedShardWarning) as rec:
        shards.read_records(out)
    assert rec[0].filename == __file__


def test_run_chunk_flies_each_key_as_run_one_does() -> None:
    """The worker task itself (the tests above replace it): one record per (profile, index),
    in order, each the record run_one gives for that seed, index, profile and space."""
    from bambi_fw.campaign.encounter import run_one

    def same(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:  # all but the measured wall time
        return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]

    keys = [("spec", 1), ("px4cp", 2)]
    for space in ("full", "envelope-physics"):
        got = driver.run_chunk(3, keys, space)
        np.testing.assert_equal(same(got), same([run_one(3, i, p, space) for p, i in keys]))  # NaN == NaN
        assert [(r["profile"], r["index"]) for r in got] == keys
    np.testing.assert_equal(same(driver.run_chunk(3, keys)), same(driver.run_chunk(3, keys, "full")))
