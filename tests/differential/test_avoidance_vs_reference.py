"""C core vs the independent float64 numpy reference (bambi_fw.reference).

Tolerance, and why: the C core works in float32 (unit roundoff u = 6e-8).

- spec: F = -M S / W with S = sum w_j^2 u_j and W = sum w_j^2. A 72-term sum adds at
  most ~72 u of W to S, so S / W carries ~72 u absolutely, whatever the cancellation
  (|S| / W <= 1): |F_c - F_ref| <= RTOL (M + K) + ATOL, M = K (Dmax/d_f - 1).
- eq2018, thesis2018: the direction S / |S| with S = sum w_j u_j has error ~72 u * cond,
  cond = sum|w_j| / |S| (large when opposite obstacles cancel), and the magnitude has
  relative sensitivity (|F| + K) * rel_err(d_f); the float32 IIR filter keeps rel_err(d_f)
  below ~1e-5. Hence |F_c - F_ref| <= RTOL (|F_ref| + K) (1 + cond) + ATOL.
- The saturated setpoint inherits the thrust tolerance (clipping is 1-Lipschitz), plus the
  braking step's own rounding: its bounds and the vertex of two constraints are computed
  from setpoint + repulsion, so the error scales with (|T0| + |A1| + |A2|) (1 + 1/|det|)
  (RefResult.brake_scale). Which element the layer acts on can flip between float32 and
  float64 when two violations in different directions nearly tie (RefResult.brake_gap
  < 1e-3): such cycles are counted and printed, and may exceed the tolerance only in a
  small share.

RTOL = 2e-5 unfiltered, 2e-4 filtered, ATOL = 1e-6. Acceptance of every message and
every status code must agree exactly.
"""

from __future__ import annotations

import os
import zlib

import numpy as np
import pytest

from bambi_fw import reference as ref
from bambi_fw.avoidance import Avoidance, AvoidanceParams
from bambi_fw.status import Status
from tests.messages import random_cycle_inputs, random_messages, steady_runs

# BAMBI_DIFF_MESSAGES: smaller for the mutation runs (tests/mutation), full size otherwise
N_MESSAGES = int(os.environ.get("BAMBI_DIFF_MESSAGES", "100000"))
ATOL = 1e-6
BRAKE_RTOL = 2e-6
TILT = float(np.float32(np.pi / 4))  # the C config holds tilt as float32
LOW_GAP = 1e-3

CASES = [
    pytest.param(dict(profile="spec", gain=1.0), 2e-5, id="spec-unfiltered"),
    # the disturbance observer makes each cycle depend on the last output, so the reference
    # runs those cycle by cycle (slow); the other spec cases vary the rest with it off
    pytest.param(dict(profile="spec", gain=0.7, filter_cutoff_hz=3.0, approach_gain=0.5,
                      brake_unseen=False, d_keep_m=0.5, gamma_per_s=6.0, dist_tau_s=0.0), 2e-4,
                 id="spec-filtered-approach"),
    pytest.param(dict(profile="spec", gain=1.3, timeout_s=0.3, fade_s=0.0, delay_s=0.1,
                      brake_accel_frac=1.0, gamma_clear_per_s=2.0, dist_tau_s=0.0), 2e-5,
                 id="spec-no-fade"),
    # the hold over scans of a steady layout (tests/messages.py), bounded by its time (slow
    # cycles) or its travel (the random velocities average 3.8 m/s: about 0.26 s)
    pytest.param(dict(profile="spec", gain=0.9, hold_s=0.5, hold_travel_m=1.0, dist_tau_s=0.0), 2e-5,
                 id="spec-hold"),
    pytest.param(dict(profile="eq2018", gain=1.0), 2e-5, id="eq2018-unfiltered"),
    pytest.param(dict(profile="eq2018", gain=0.7, filter_cutoff_hz=3.0, approach_gain=0.5), 2e-4,
                 id="eq2018-filtered-approach"),
    pytest.param(dict(profile="thesis2018"), 2e-5, id="thesis2018"),
]


def _params(kw: dict) -> ref.RefParams:
    # the C config holds every float as float32: give the reference the same values
    f32 = {k: float(np.float32(v)) if isinstance(v, float) else v for k, v in kw.items()}
    return ref.RefParams(tilt_max_rad=TILT, **f32)


@pytest.mark.parametrize(("kw", "rtol"), CASES)
def test_c_matches_reference(kw: dict, rtol: float) -> None:
    rng = np.random.default_rng(zlib.crc32(repr(sorted(kw.items())).encode()))
    msgs = random_messages(rng, N_MESSAGES)
    yaw, t_us, sp, vel = random_cycle_inputs(rng, N_MESSAGES)
    if kw.get("hold_s", 0.0) > 0:
        msgs, yaw = steady_runs(rng, msgs, yaw)

    out = Avoidance(AvoidanceParams(**kw)).batch(msgs, yaw, t_us, sp, vel)
    r = ref.run(msgs, yaw.astype(np.float64), t_us, _params(kw), sp.astype(np.float64),
                vel.astype(np.float64))

    accepted_c = out.status[:, 0] >= 0
    assert np.array_equal(accepted_c, r.scan.accepted), "acceptance differs"
    assert accepted_c.sum() > 0.9 * N_MESSAGES
    no_valid = out.status[:, 0] == Status.BF_INFO_NO_VALID
    assert np.array_equal(no_valid, accepted_c & (r.scan.valid_count == 0))

    gain = kw.get("gain", 0.5)
    spec = kw["profile"] == "spec"
    if spec:
        tol = rtol * (r.magnitude + gain) + ATOL
    else:
        tol = rtol * (r.magnitude + gain) * (1.0 + r.cond) + ATOL
    err = np.hypot(*(out.thrust_ne - r.thrust_ne).T)
    worst = int(np.argmax(err / tol))
    f_ref = np.hypot(*r.thrust_ne.T)
    well = (r.cond < 10) & (f_ref > 0.01)
    rel_max = float((err[well] / f_ref[well]).max())
    print(f"\n{kw}: worst thrust error {err[worst]:.3g} (|F| {r.magnitude[worst]:.4g}, "
          f"cond {r.cond[worst]:.3g}, {err[worst] / tol[worst]:.3f} of tolerance); "
          f"max relative error where |F| > 0.01 and cond < 10: {rel_max:.3g}")
    if not spec:
        ill = int((r.cond > 1e4).sum())
        assert ill < 0.01 * N_MESSAGES, "too few well-conditioned cycles to mean anything"
        print(f"ill-conditioned (cond > 1e4) cycles: {ill}")
    assert np.all(err <= tol), f"cycle {worst}: C {out.thrust_ne[worst]} ref {r.thrust_ne[worst]}"

    sat_err = np.abs(out.thrust_sp_ned - r.thrust_sp_ned).max(axis=1)
    sat_tol = tol + 1e-6 * (1 + np.abs(r.thrust_sp_ned).max(axis=1)) + BRAKE_RTOL * r.brake_scale
    over = sat_err > sat_tol
    if spec:
        braked_share = float(r.braked.mean())
        low = r.brake_gap < LOW_GAP
        # boxed in (no thrust meets every bound) the result is a compromise found by the
        # active-set search; where that search ends can flip between float32 and float64
        boxed = r.brake_infeasible
        fragile = low | boxed
        ratio = sat_err / sat_tol
        print(f"braking acted in {braked_share:.1%} of cycles; near-tie choices (gap < "
              f"{LOW_GAP:g}): {int(low.sum())}, boxed in: {int(boxed.sum())}; of these outside "
              f"the tolerance: {int((over & fragile).sum())}; worst ratio elsewhere "
              f"{ratio[~fragile].max():.3f}")
        assert braked_share > 0.1, "the braking layer is hardly exercised"
        if kw.get("hold_s", 0.0) > 0:
            held = r.scan.held_count[r.scan.accepted]
            print(f"a held reading stood in for the scan's in {np.mean(held > 0):.1%} of scans "
                  f"({held.mean():.1f} elements on average)")
            assert np.mean(held > 0) > 0.2, "the hold is hardly exercised"
        braked_c = (out.status[:, 2] >= 0) & r.braked
        assert braked_c.sum() > 0
        assert (over & fragile).sum() <= 2e-3 * N_MESSAGES
        over &= ~fragile
    k = int(np.argmax(np.where(over, sat_err, -1.0)))
    assert not over.any(), f"cycle {k}: C {out.thrust_sp_ned[k]} ref {r.thrust_sp_ned[k]}"

    d_tol = 1e-6 + (rtol * 10) * np.abs(r.distance_m)
    assert np.all(np.abs(out.distance_m - r.distance_m) <= d_tol)


def test_saturation_alone_matches_reference() -> None:
    """The saturation alone, with no avoidance thrust: clip bounds from the equations."""
    rng = np.random.default_rng(7)
    n = 20_000
    # |Tz| stays away from thr_max: sqrt(thr_max^2 - Tz^2) cancels catastrophically there
    sp = np.column_stack([rng.normal(0, 1, n), rng.normal(0, 1, n), -rng.uniform(0, 0.85, n)])
    from bambi_fw._native import ffi, lib

    tan_t = np.tan(np.float32(0.6))
    out = np.zeros(3, np.float32)
    zero = np.zeros(2, np.float32)
    expect = ref.saturate(sp, np.zeros((n, 2)), float(np.arctan(np.float64(tan_t))), 0.9)
    for k in range(0, n, 37):
        s = sp[k].astype(np.float32)
        lib.bf_saturate_apply(ffi.from_buffer("float[]", s), ffi.from_buffer("float[]", zero),
                              ffi.NULL, ffi.NULL, float(tan_t), 0.9, ffi.from_buffer("float[]", out))
        assert np.allclose(out, expect[k], rtol=2e-6, atol=2e-7)
