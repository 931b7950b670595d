"""Survivors of ``make mutate`` read and explained: mutant id -> why no test can kill it
(equivalent) or which test now does. The report prints the reason under the survivor's diff.

Ids are the report's: ``path:line:operator:offset`` (C) and mutmut's names (Python); an id
goes stale when its source moves, and then simply shows unexplained in the next report.
"""

from __future__ import annotations

EXPLAINED: dict[str, str] = {
    # -- C --------------------------------------------------------------------------------------
    "native/src/bf_lpf.c:30:const:905":
        "equivalent: delay1 is set from the first sample (initialised = 0) before it is ever "
        "read, and never read while the filter is off",
    "native/src/bf_lpf.c:31:const:929":
        "equivalent: as delay1, delay2 is set from the first sample before it is read",
    "native/src/bf_brake.c:111:const:4463":
        "not killed (open): the SSE2 reduction's tie-break between bit-identical constraint "
        "values when lane 0 holds element 0; the lowest index must win (the scalar loop's "
        "first hit). Killing it needs two elements whose bounds are equal to the last bit",
    "native/src/bf_brake.c:237:const:9930":
        "equivalent: -1 and -2 both mean 'no such element'; every reader tests the index "
        "against 0 (bf_brake_reduce: i4[k] >= 0, best < 0; the caller: j_par >= 0)",
    "native/src/bf_obstacle.c:223:swap:8905":
        "not reached on the host: the fused schedule (BF_SCAN_FUSED) is the Cortex-M one, the "
        "host runs the two-pass one; the Cortex-M cross-check (tests/unit/test_cross_vectors.py, "
        "emulator, outside the C pass's selection) runs it. The swap compiles only because the "
        "CFFI build does not treat int-to-pointer warnings as errors",
    "native/src/bf_obstacle.c:165:cmp:6118":
        "not reached on the host, killed in the emulator: bf_scan_map serves the fused "
        "(Cortex-M) and the BF_NO_SIMD schedules, while x86-64 runs bf_scan_sums_sse2, whose "
        "clear mask is built separately. Applied to the tree, `bambi-fw cross-check --target "
        "cortex-m4 --vectors 5000 --opt O2` finds 575 of 5,052 cycles differing from the host "
        "(thrust_sp_out_ned, brake_thrust_ne, brake_margin_m): the vectors draw brake_unseen "
        "0/1 and readings above max_distance",
    "native/src/bf_avoidance.c:112:const:3919":
        "equivalent: the stored obstacle_bearing_rad is never read; bf_avoidance_get_report "
        "overwrites it (atan2 of the direction, or 0 without one)",
    "native/src/bf_obstacle.c:279:swap:12374":
        "equivalent: the operands of _mm_and_ps (bitwise AND) swapped",
    "native/src/bf_brake.c:279:cmp:11853":
        "not killed (open): c_lo only scales the rounding tolerance of the interval check "
        "(tol / c_lo); taking another lane's |t . u| changes decisions within a few ulps of "
        "infeasible only",
    "native/src/bf_math.c:89:const:2955":
        "killed by tests/unit/test_math.py (smoke C-atan-const), which this run's C selection "
        "did not yet include (added to C_TESTS since)",
    "native/src/bf_saturate.c:64:const:2318":
        "killed since: tests/unit/test_avoidance_conventions.py::"
        "test_saturate_refuses_null_outputs_and_inputs (smoke C-saturate-null)",
    "native/src/bf_math.c:102:cmp:3274":
        "killed by tests/unit/test_math.py (smoke C-atan2-abs), which this run's C selection did "
        "not yet include (added to C_TESTS since)",
    "native/src/bf_obstacle.c:320:const:14355":
        "not compiled on the host: the portable two-pass schedule (no SSE2, not fused: "
        "BF_NO_SIMD builds); the x86-64 build runs the SSE2 one. Outside this run's selection",
    "native/src/bf_math.c:30:const:973":
        "killed since: tests/unit/test_math.py::test_sincos_of_nan_is_that_of_zero (smoke C-math-nan)",
    "native/src/bf_obstacle.c:127:const:4528":
        "killed since: tests/unit/test_avoidance_conventions.py::"
        "test_a_reading_of_65534_cm_counts_when_max_distance_is_65535 (smoke C-obstacle-hi)",
    "native/src/bf_frame.c:57:const:2166":
        "equivalent: `known` is a flag (bf_frame.h: 0 = not in the dialect); every reader "
        "(frames.py, the fuzz target) tests it against 0",
}
