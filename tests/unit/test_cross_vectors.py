"""Cross-check vector generation, file format and instruction-count arithmetic."""

from __future__ import annotations

import numpy as np
import pytest

from bambi_fw._native import ffi, lib
from bambi_fw.cross import compare, toolchain
from bambi_fw.cross.check import insn_counts
from bambi_fw.cross.errors import ToolchainMissingError
from bambi_fw.cross.runners import NOT_CALLED, run_cffi
from bambi_fw.cross.scenes import SCENE_KINDS
from bambi_fw.cross.vectors import (
    FLAG_BRAKING,
    OPT_NO_INGEST,
    OPT_NO_VEL,
    PROFILE_EQ2018,
    PROFILE_SPEC,
    PROFILE_THESIS2018,
    STATS_DTYPE,
    VectorSet,
    generate,
)

SAT = int(lib.BF_INFO_SATURATED)


@pytest.fixture(scope="module")
def run20k():
    vs = generate(20_000, seed=3)
    return vs, run_cffi(vs).out


def _per_cycle(vs: VectorSet, field: np.ndarray) -> np.ndarray:
    return np.repeat(field, vs.seqs["n_cycles"])


def test_generation_is_deterministic_per_seed() -> None:
    # GIVEN two generations with one seed and one with another
    a, b, c = generate(3000, seed=11), generate(3000, seed=11), generate(3000, seed=12)
    # THEN the same seed gives the same bytes, another seed different ones
    assert a.to_bytes() == b.to_bytes()
    assert a.to_bytes() != c.to_bytes()


def test_vectors_cover_the_required_cases(run20k) -> None:
    vs, out = run20k
    cfg = vs.seqs["cfg"]
    msg = vs.cycles["msg"]
    valid = out["init_status"] == 0
    assert valid.sum() == 20_000
    prof = _per_cycle(vs, cfg["profile"])
    for p in (PROFILE_SPEC, PROFILE_THESIS2018, PROFILE_EQ2018):
        assert (valid & (prof == p)).sum() > 2000, p
    assert {0, 1, 12} <= set(np.unique(msg["frame"]))
    assert (msg["increment_f_deg"] < 0).sum() > 1000
    assert (np.abs(msg["angle_offset_deg"]) > 0).sum() > 10_000
    assert ((cfg["filter_cutoff_hz"] > 0) & (cfg["profile"] == 0)).any()
    assert (cfg["filter_cutoff_hz"] == 0).any()
    assert (vs.cycles["opts"] & OPT_NO_INGEST).sum() > 1000
    assert (vs.cycles["opts"] & OPT_NO_VEL).sum() > 500
    ok_cfg = out["init_status"][vs.starts] == 0
    spec_cfg = cfg[(cfg["profile"] == PROFILE_SPEC) & ok_cfg]
    assert set(np.unique(spec_cfg["brake_unseen"])) == {0, 1}
    # every status class the module can return shows up
    assert {0, 1, -101, -102, -103, -104, -105, -106} <= set(np.unique(out["ingest_status"]))
    assert {0, 2, 3, -302, -303} <= set(np.unique(out["thrust_status"][valid]))
    assert {0, 4, -301} <= set(np.unique(out["apply_status"][valid]))
    saturated = np.mean(out["apply_status"][valid] == SAT)
    assert 0.2 < saturated < 0.8


def test_every_invalid_configuration_kind_is_rejected(run20k) -> None:
    vs, out = run20k
    init = out["init_status"][vs.starts]
    # -201 profile ... -207 approach/hover, -208 the braking layer's parameters
    assert set(np.unique(init[init < 0])) == set(range(-208, -200))
    # each invalid kind gives its own status; the braking kinds all give -208
    assert np.count_nonzero(init == int(lib.BF_ERR_CONFIG_BRAKE)) >= 7


def test_braking_layer_acts_in_a_large_share_of_spec_cycles(run20k) -> None:
    vs, out = run20k
    prof = _per_cycle(vs, vs.seqs["cfg"]["profile"])
    scene = _per_cycle(vs, vs.scene)
    ok = (out["init_status"] == 0) & (out["apply_status"] >= 0)
    braked = (out["flags"] & FLAG_BRAKING) != 0
    spec = ok & (prof == PROFILE_SPEC)
    assert braked[spec].mean() > 0.35
    assert not braked[ok & (prof != PROFILE_SPEC)].any()  # spec only
    # every approach scene brakes, and saturation with braking priority happens
    for k, name in enumerate(SCENE_KINDS):
        in_scene = spec & (scene == k)
        assert in_scene.sum() > 50, name
        assert braked[in_scene].mean() > 0.1, name
    assert (braked & spec & (out["apply_status"] == SAT)).mean() > 0.1


def test_thrust_time_rule_is_exercised(run20k) -> None:
    vs, out = run20k
    dt = vs.cycles["thrust_dt_us"]
    thr = out["thrust_status"]
    assert (dt > 0).sum() > 100 and (dt < 0).sum() > 50
    # a thrust call before the scan just accepted in the same cycle
    early = ((dt < 0) & (out["ingest_status"] >= 0) & (out["ingest_status"] != 0x7FFFFFFF)
             & (thr != int(lib.BF_ERR_THRUST_VELOCITY)))
    assert (thr[early] == int(lib.BF_ERR_THRUST_TIME)).all() and early.sum() > 20
    # a thrust call after the last scan but before the previous thrust call: a cycle without
    # an ingest (an ingest before the previous thrust call is itself refused)
    now = vs.cycles["now_us"].astype(np.int64)
    t_thr = now + dt
    first = np.zeros(len(dt), bool)  # a sequence's first cycle: a fresh module
    first[np.concatenate(([0], np.cumsum(vs.seqs["n_cycles"])[:-1])).astype(np.int64)] = True
    late_prev = np.zeros(len(dt), bool)
    late_prev[1:] = ~first[1:] & ((out["ingest_status"][1:] == NOT_CALLED) & (thr[:-1] >= 0)
                     & (t_thr[1:] < t_thr[:-1]) & (thr[1:] != int(lib.BF_ERR_THRUST_VELOCITY)))
    assert late_prev.sum() > 5 and (thr[late_prev] == int(lib.BF_ERR_THRUST_TIME)).all()
    # an ingest earlier than the previous accepted thrust call
    ing_early = np.zeros(len(dt), bool)
    ing_early[1:] = ~first[1:] & (out["ingest_status"][1:] != NOT_CALLED) & (thr[:-1] >= 0) & (now[1:] < t_thr[:-1])
    assert (out["ingest_status"][ing_early] == int(lib.BF_ERR_INGEST_TIME)).any()


def _brake_case(vs: VectorSet, out: np.ndarray, k: int) -> str | None:
    """Re-solve cycle k's braking step with bf_brake_solve from the cycle's own inputs
    (fresh scan, no fading) and classify the active constraints. Returns
    None if the cycle does not qualify or the re-solve does not reproduce the module's
    correction bit for bit."""
    s = vs.sequence_of(k)
    cfg = vs.seqs[s : s + 1]["cfg"]
    c = vs.cycles[k]
    cp = ffi.cast("bf_avoidance_config_t *", ffi.from_buffer(np.ascontiguousarray(cfg)))
    table = ffi.new("bf_obstacle_table_t *")
    table.key_layout = -1
    msg = np.ascontiguousarray(vs.cycles["msg"][k : k + 1])
    lib.bf_obstacle_table_update(table, ffi.cast("bf_obstacle_msg_t *", ffi.from_buffer(msg)), 0)
    sin, cos = ffi.new("float *"), ffi.new("float *")
    lib.bf_math_sincos_rad(cp.tilt_max_rad, sin, cos)
    tan = np.float32(sin[0]) / np.float32(cos[0])
    a = lib.bf_brake_accel_m_s2(float(tan), cp.thr_max, cp.hover_thrust, cp.brake_accel_frac)
    bp = ffi.new("bf_brake_params_t *")
    lib.bf_brake_params_init(bp, cp.d_keep_m, cp.delay_s, cp.gamma_per_s, cp.gamma_clear_per_s,
                             a, cp.hover_thrust)
    # the scan's distance map (bf_obstacle_dist_map_t of the spec ingest): d_j - d_keep, m
    d = c["msg"]["distances_cm"].astype(np.int64)
    lo, hi = int(c["msg"]["min_distance_cm"]), int(c["msg"]["max_distance_cm"])
    valid = (d == 0) | ((d >= lo) & (d <= min(hi, 65534)))
    clear = (d > hi) & (d != 65535) & bool(cp.brake_unseen)
    d_sel = np.where(valid, np.maximum(d, 1), hi).astype(np.float32)
    keep = np.float32(-np.float32(bp.d_keep_m))
    e = np.float32(0.01) * d_sel + keep
    e = np.where(valid | clear, e, np.float32(lib.BF_BRAKE_FAR)).astype(np.float32)
    e_clear = np.float32(np.float32(0.01) * np.float32(hi) + keep)
    dx = np.frombuffer(ffi.buffer(table.dir_x), np.float32).copy()
    dy = np.frombuffer(ffi.buffer(table.dir_y), np.float32).copy()
    # message frame: body-frame scans turn by the yaw (bf_avoidance.c's bf_rotate/unrotate)
    rot_c, rot_s = np.float32(1.0), np.float32(0.0)
    if int(c["msg"]["frame"]) == 12:
        lib.bf_math_sincos_rad(float(c["yaw_rad"]), sin, cos)
        rot_c, rot_s = np.float32(cos[0]), np.float32(sin[0])

    def unrotate(x: np.ndarray) -> np.ndarray:
        return np.array([rot_c * x[0] + rot_s * x[1], -rot_s * x[0] + rot_c * x[1]], np.float32)

    vel = unrotate(c["vel_ned"][:2])
    rep = out["thrust_ne"][k].astype(np.float32)  # apply's repulsion: capped in norm
    cap = np.float32(lib.BF_AVOIDANCE_REPULSION_CAP) * np.float32(cp.thr_max)
    norm = np.sqrt(rep[0] * rep[0] + rep[1] * rep[1])
    if norm > cap:
        rep = rep * (cap / norm)
    t0 = unrotate((c["thrust_sp_ned"][:2] + rep).astype(np.float32))
    res = ffi.new("bf_brake_result_t *")
    fp = lambda x: ffi.cast("float *", ffi.from_buffer(x))  # noqa: E731
    acted = lib.bf_brake_solve(bp, fp(e), float(e_clear), fp(dx), fp(dy), fp(vel), fp(t0),
                               cp.delay_s, res)
    x, y = np.float32(res.correction[0]), np.float32(res.correction[1])
    got = np.array([rot_c * x - rot_s * y, rot_s * x + rot_c * y], np.float32)
    if not acted or got.tobytes() != out["brake_thrust_ne"][k].tobytes():
        return None
    j1, j2 = res.active[0], res.active[1]
    if j2 >= 0 and abs(dx[j1] * dy[j2] - dy[j1] * dx[j2]) <= lib.BF_BRAKE_PARALLEL_SIN:
        return "parallel" if dx[j1] * dx[j2] + dy[j1] * dy[j2] > 0 else "opposite"
    if res.infeasible:
        return "infeasible"  # a line with no point meeting every bound
    if j2 < 0:
        return "one, push away" if res.bound[0] < 0 else "one"
    return "vertex"


def test_braking_vectors_reach_every_branch_of_the_solver(run20k) -> None:
    # GIVEN spec cycles that brake on the scan they ingest, without the disturbance
    # observer (its estimate, which the layer adds to the setpoint, is not in the report)
    # and without a held reading standing in for the scan's
    vs, out = run20k
    prof = _per_cycle(vs, vs.seqs["cfg"]["profile"])
    observer = _per_cycle(vs, vs.seqs["cfg"]["dist_tau_s"]) > 0
    c = vs.cycles
    fresh = ((out["init_status"] == 0) & (prof == PROFILE_SPEC) & (out["ingest_status"] >= 0)
             & (out["ingest_status"] != 0x7FFFFFFF) & (out["thrust_status"] == 0)
             & (out["apply_status"] >= 0) & (c["thrust_dt_us"] == 0)
             & ((c["opts"] & OPT_NO_VEL) == 0) & ((out["flags"] & FLAG_BRAKING) != 0)
             & ~observer & ((out["flags"] & int(lib.BF_AVOIDANCE_FLAG_HELD)) == 0))
    idx = np.flatnonzero(fresh)
    cases = [_brake_case(vs, out, int(k)) for k in idx]
    # THEN re-solving reproduces the module's correction, and the solver's outcomes occur:
    # one bound (with and without a push away: the saturation's priority direction), the
    # vertex of two, and two opposite parallel bounds that cannot both hold (halfway,
    # flagged infeasible in the report). Not required: two parallel bounds in the same
    # direction (with the first the most violated, the second's slack on its line is
    # >= -viol1 (1 - cos 0.06 deg) > -BF_BRAKE_SLACK_TOL scale), and a search that ends on
    # an empty line (closing elements lie within 90 deg of the velocity, so -v always
    # meets every bound; only rounding and the four-line limit get there).
    assert cases.count(None) < 0.02 * len(cases)
    counts = {k: cases.count(k) for k in set(cases)}
    for case in ("one", "one, push away", "vertex", "opposite"):
        assert counts.get(case, 0) >= 10, (case, counts)
    infeasible = (out["flags"][idx] & int(lib.BF_AVOIDANCE_FLAG_BRAKE_INFEASIBLE)) != 0
    assert [c in ("infeasible", "opposite") for c in cases] == list(infeasible)
    # and saturation with the braking priority direction
    push = np.array([c == "one, push away" for c in cases])
    assert (out["apply_status"][idx][push] == SAT).sum() >= 10


def test_file_round_trip_and_replay_prefix(tmp_path) -> None:
    vs = generate(2000, seed=5)
    back = VectorSet.read(vs.write(tmp_path / "v.bin"))
    assert back.to_bytes() == vs.to_bytes()
    seq = int(np.flatnonzero(vs.seqs["n_cycles"] >= 16)[2])
    k = int(vs.starts[seq]) + 7
    rep = vs.prefix(seq, k)
    assert len(rep.seqs) == 1 and len(rep.cycles) == 8
    # the replayed prefix reproduces the original run's outputs bit for bit
    full, part = run_cffi(vs).out, run_cffi(rep).out
    assert full[int(vs.starts[seq]) : k + 1].tobytes() == part.tobytes()


def test_an_old_vector_file_is_refused(tmp_path) -> None:
    vs = generate(100, seed=5)
    raw = bytearray(vs.to_bytes())
    raw[4:8] = (1).to_bytes(4, "little")  # version 1
    (tmp_path / "old.bin").write_bytes(bytes(raw))
    with pytest.raises(Exception, match="version-3"):
        VectorSet.read(tmp_path / "old.bin")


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


def test_reference_comparison_catches_a_wrong_braking_correction() -> None:
    # GIVEN a clean run, and the same run with every braking correction 1 % too large
    # (without the hold, whose boxed-in cycles carry wide tolerances; next test)
    vs = generate(6000, seed=4)
    vs.seqs["cfg"]["hold_us"] = 0
    good = run_cffi(vs)
    clean = compare.compare_reference(vs, good)
    assert clean.ok
    braked = (good.out["flags"] & FLAG_BRAKING) != 0
    bad = run_cffi(vs)
    bad.out["brake_thrust_ne"][braked] *= np.float32(1.01)
    # THEN most of the compared braked cycles are flagged (a few have a tolerance that
    # wide: tiny corrections, ill-conditioned cycles), the first of them a braked one
    res = compare.compare_reference(vs, bad)
    assert clean.n_brake_strict > 200
    assert res.n_mismatch > 0.5 * clean.n_brake_strict
    assert braked[res.first] and "braking" in res.reason


def test_reference_comparison_sees_the_hold() -> None:
    # GIVEN spec sequences with the hold on, run by the module
    vs = generate(6000, seed=4)
    cfg = vs.seqs["cfg"]
    on = (cfg["profile"] == PROFILE_SPEC) & (cfg["hold_us"] > 0)
    assert on.sum() >= 3
    run = run_cffi(vs)
    held = (run.out["flags"] & int(lib.BF_AVOIDANCE_FLAG_HELD)) != 0
    assert held.sum() > 200
    # WHEN the reference is told the hold was off
    blind = VectorSet(seqs=vs.seqs.copy(), cycles=vs.cycles, seed=vs.seed, scene=vs.scene)
    blind.seqs["cfg"]["hold_us"] = 0
    # THEN it disagrees with the module, while the true configuration agrees
    assert compare.compare_reference(vs, run).ok
    res = compare.compare_reference(blind, run)
    assert res.n_mismatch > 50 and "braking" in res.reason


def _one_sequence(cfg_fields: dict, msg_fields: dict, n: int, vel: tuple, sp: tuple) -> VectorSet:
    """A hand-made sequence: default configuration with cfg_fields, n equal cycles."""
    from bambi_fw.cross.vectors import CONFIG_DTYPE, CYCLE_DTYPE, SEQ_DTYPE

    cfg = ffi.new("bf_avoidance_config_t *")
    lib.bf_avoidance_config_default(cfg)
    seqs = np.zeros(1, SEQ_DTYPE)
    seqs["cfg"] = np.frombuffer(ffi.buffer(cfg), CONFIG_DTYPE, count=1)[0]
    for k, v in cfg_fields.items():
        seqs["cfg"][k] = v
    seqs["n_cycles"] = n
    cyc = np.zeros(n, CYCLE_DTYPE)
    cyc["msg"]["distances_cm"] = 65535
    for k, v in msg_fields.items():
        cyc["msg"][k] = v
    cyc["now_us"] = 1_000_000 + 50_000 * np.arange(n)
    cyc["vel_ned"] = vel
    cyc["thrust_sp_ned"] = sp
    return VectorSet(seqs=seqs, cycles=cyc)


def test_a_reading_at_max_distance_brakes_as_the_reference_says() -> None:
    # GIVEN an obstacle read at exactly max_distance (10 m, valid) straight ahead, closing at
    # 2 m/s, a nearer one behind (9.9 m), no-obstacle readings not constraining, and a slow
    # rate for the range limit
    d = np.full(72, 65535, np.uint16)
    d[0] = 1000
    d[36] = 990
    vs = _one_sequence({"brake_unseen": 0, "gamma_per_s": 1.5, "gamma_clear_per_s": 0.001},
                       {"distances_cm": d, "max_distance_cm": 1000, "min_distance_cm": 20,
                        "increment_deg": 5, "frame": 1}, 5, (2.0, 0.0, 0.0), (0.1, 0.0, -0.5))
    run = run_cffi(vs)
    out = run.out
    res = compare.compare_reference(vs, run)
    # THEN the module brakes there as the reference does
    assert res.n_braked == 5
    assert res.ok, res.reason
    assert ((out["flags"] & FLAG_BRAKING) != 0).all()


def test_insn_counts_arithmetic() -> None:
    # GIVEN 2,000,000 calibration instructions in 50,000 ticks (40 per tick), empty
    # brackets of 0.25 tick, and 100 spec ingest cycles: 40 of them braking, the three
    # calls taking 3,000 / 500 / 2,500 ticks in total (braking ones 1,200 / 200 / 1,600)
    st = np.zeros((), STATS_DTYPE)
    st["calib_loop_insns"], st["calib_loop_ticks"] = 2_000_000, 50_000
    st["empty_n"], st["empty_ticks"] = 4, 1
    st["ticks"][0, 1, 0] = (1_800, 300, 900)
    st["ticks"][0, 1, 1] = (1_200, 200, 1_600)
    st["n"][0, 1] = (60, 40)
    st["max_ticks"][0, 1] = (60, 75)
    c = insn_counts(st)
    # THEN per call: ticks / n * 40 - 10 overhead; per cycle the sum of the three
    assert c.insns_per_tick == 40.0
    assert c.overhead == 10.0
    assert c.by_call["spec_ingest_ingest"] == 3000 / 100 * 40 - 10
    assert c.by_call["spec_ingest_braking_apply"] == 1600 / 40 * 40 - 10
    assert c.by_kind["spec_ingest"] == pytest.approx(6000 / 100 * 40 - 30)
    assert c.by_kind["spec_ingest_braking"] == pytest.approx(3000 / 40 * 40 - 30)
    assert set(c.by_kind) == {"spec_ingest", "spec_ingest_braking"}
    assert c.per_msg == pytest.approx(6000 / 100 * 40 - 30)
    assert c.max_by_kind == {"spec_ingest": 3000.0}
    assert c.count_by_kind["spec_ingest"] == 100 and c.count_by_kind["eq2018_ingest"] == 0


def test_missing_toolchain_names_the_debian_package(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(toolchain.shutil, "which", lambda prog: None)
    with pytest.raises(ToolchainMissingError, match="gcc-arm-none-eabi"):
        toolchain.find_toolchain()
    monkeypatch.setattr(toolchain.shutil, "which",
                        lambda prog: None if prog == "qemu-system-arm" else f"/usr/bin/{prog}")
    monkeypatch.setattr(toolchain, "_check_newlib", lambda gcc: None)
    with pytest.raises(ToolchainMissingError, match="install the Debian package qemu-system-arm"):
        toolchain.find_toolchain()
