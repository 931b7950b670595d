"""Cross-check vector generation, file format and instruction-count arithmetic."""

from __future__ import annotations

import numpy as np
import pytest

from bambi_fw.cross import compare, toolchain
from bambi_fw.cross.check import insn_counts
from bambi_fw.cross.errors import ToolchainMissingError
from bambi_fw.cross.runners import run_cffi
from bambi_fw.cross.vectors import (
    OPT_NO_INGEST,
    OPT_NO_VEL,
    PROFILE_THESIS2018,
    STATS_DTYPE,
    VectorSet,
    generate,
)


def test_generation_is_deterministic_per_seed() -> None:
    # GIVEN two generations with one seed and one with another
    a, b, c = generate(3000, seed=11), generate(3000, seed=11), generate(3000, seed=12)
    # THEN the same seed gives the same bytes, another seed different ones
    assert a.to_bytes() == b.to_bytes()
    assert a.to_bytes() != c.to_bytes()


def test_vectors_cover_the_required_cases() -> None:
    vs = generate(20_000, seed=3)
    cfg = vs.seqs["cfg"]
    msg = vs.cycles["msg"]
    out = run_cffi(vs).out
    valid = out["init_status"] == 0
    assert valid.sum() == 20_000
    assert set(np.unique(cfg["profile"])) == {0, PROFILE_THESIS2018}
    assert {0, 1, 12} <= set(np.unique(msg["frame"]))
    assert (msg["increment_f_deg"] < 0).sum() > 1000
    assert (np.abs(msg["angle_offset_deg"]) > 0).sum() > 10_000
    assert ((cfg["filter_cutoff_hz"] > 0) & (cfg["profile"] == 0)).any()
    assert (cfg["filter_cutoff_hz"] == 0).any()
    assert (vs.cycles["opts"] & OPT_NO_INGEST).sum() > 1000
    assert (vs.cycles["opts"] & OPT_NO_VEL).sum() > 1000
    # every status class the module can return shows up
    assert {0, 1, -101, -102, -103, -104, -105, -106} <= set(np.unique(out["ingest_status"]))
    assert {0, 2, 3, -302} <= set(np.unique(out["thrust_status"][valid]))
    assert {0, 4, -301} <= set(np.unique(out["apply_status"][valid]))
    assert (out["init_status"] < 0).any()
    saturated = np.mean(out["apply_status"][valid] == 4)
    assert 0.2 < saturated < 0.8


def test_file_round_trip_and_replay_prefix(tmp_path) -> None:
    vs = generate(2000, seed=5)
    back = VectorSet.read(vs.write(tmp_path / "v.bin"))
    assert back.to_bytes() == vs.to_bytes()
    k = int(vs.starts[3]) + 7
    rep = vs.prefix(vs.sequence_of(k), k)
    assert len(rep.seqs) == 1 and len(rep.cycles) == 8
    # the replayed prefix reproduces the original run's outputs bit for bit
    full, part = run_cffi(vs).out, run_cffi(rep).out
    assert full[int(vs.starts[3]) : k + 1].tobytes() == part.tobytes()


def test_compare_bits_finds_a_flipped_bit() -> None:
    vs = generate(1000, seed=2)
    a, b = run_cffi(vs), run_cffi(vs)
    assert compare.compare_bits(a, b, "a", "b").n_mismatch == 0
    # GIVEN one output differing in the last mantissa bit (1 ULP)
    b.out["thrust_sp_out_ned"][517, 1] = np.nextafter(b.out["thrust_sp_out_ned"][517, 1],
                                                      np.float32(np.inf))
    res = compare.compare_bits(a, b, "a", "b")
    # THEN exactly that row and field are reported
    assert (res.n_mismatch, res.first, res.fields) == (1, 517, ["thrust_sp_out_ned"])


def test_insn_counts_arithmetic() -> None:
    # GIVEN 2,000,000 calibration instructions in 50,000 ticks (40 per tick), empty
    # brackets of 0.25 tick, and 100 spec ingest cycles taking 6,000 ticks in total
    st = np.zeros((), STATS_DTYPE)
    st["calib_loop_insns"], st["calib_loop_ticks"] = 2_000_000, 50_000
    st["empty_n"], st["empty_ticks"] = 4, 1
    st["ticks"][0, 1], st["n"][0, 1], st["max_ticks"][0, 1] = 6_000, 100, 75
    c = insn_counts(st)
    # THEN 60 ticks * 40 - 10 overhead = 2390 instructions per message, max 75 * 40
    assert c.insns_per_tick == 40.0
    assert c.overhead == 10.0
    assert c.by_kind == {"spec_ingest": 2390.0}
    assert c.per_msg == 2390.0
    assert c.max_by_kind == {"spec_ingest": 3000.0}


def test_missing_toolchain_names_the_debian_package(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(toolchain.shutil, "which", lambda prog: None)
    with pytest.raises(ToolchainMissingError, match="gcc-arm-none-eabi"):
        toolchain.find_toolchain()
    monkeypatch.setattr(toolchain.shutil, "which",
                        lambda prog: None if prog == "qemu-system-arm" else f"/usr/bin/{prog}")
    monkeypatch.setattr(toolchain, "_check_newlib", lambda gcc: None)
    with pytest.raises(ToolchainMissingError, match="install the Debian package qemu-system-arm"):
        toolchain.find_toolchain()
