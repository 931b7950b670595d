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
    # -- Python (mutmut ids; read from the survivors' diffs) ---------------------------------
    "bambi_fw.avoidance.convert.x_real_array__mutmut_15":
        "equivalent: arr has kind i/u/f here, and astype(None) converts to the default dtype "
        "float64, the same as astype(np.float64).",
    "bambi_fw.avoidance.convert.x_uint64_array__mutmut_30":
        "equivalent: arr has kind 'f' here, and astype(None) converts to float64, the same as "
        "astype(np.float64).",
    "bambi_fw.avoidance.messages.x__msg_dtype__mutmut_5":
        "equivalent: numpy builds the same dtype from (base, ()) and from base "
        "(np.dtype((np.uint64, ())) == np.dtype(np.uint64)), so OBSTACLE_MSG_DTYPE is unchanged"
        " field by field.",
    "bambi_fw.avoidance.messages.xǁObstacleDistanceǁ__post_init____mutmut_25":
        "equivalent: d is already checked to be integers in [0, 65535]; astype(None) gives "
        "float64, which holds each value exactly, and storing it in the uint16 record field "
        "gives the same bytes.",
    "bambi_fw.avoidance.messages.xǁObstacleDistanceǁ__post_init____mutmut_88":
        "equivalent: copy=True is ndarray.astype's default, so removing the argument changes "
        "nothing (the private copy is still made; copy=False/None are killed).",
    "bambi_fw.avoidance.messages.xǁObstacleDistanceǁfrom_record__mutmut_20":
        "equivalent: for the documented input (an element of an OBSTACLE_MSG_DTYPE array) "
        "rec['distances_cm'] is already a (72,) uint16 array, so np.array(x, dtype=None) makes "
        "the same uint16 copy.",
    "bambi_fw.avoidance.messages.xǁObstacleDistanceǁfrom_record__mutmut_22":
        "equivalent: same as from_record__mutmut_20. Leaving out dtype on a uint16 subarray "
        "keeps uint16.",
    "bambi_fw.avoidance.module.x__vec__mutmut_12":
        "equivalent: dropping dtype=np.float32 falls back to real_array's default dtype, which "
        "is np.float32; the call is identical.",
    "bambi_fw.companion.flight_controller.xǁFlightControllerǁ_fly__mutmut_17":
        "equivalent: self._paused_now = None instead of False on resuming; _paused_now is only "
        "read in `if not self._paused_now` and `self._paused_now and lag > ...`, where None "
        "acts as False",
    "bambi_fw.companion.flight_controller.xǁFlightControllerǁhover__mutmut_2":
        "equivalent: _hover_here(resume=None) instead of resume=False; _resume_after_hover is "
        "only used in `if not self._resume_after_hover`, and None is falsy like False",
    "bambi_fw.companion.flight_controller.xǁFlightControllerǁlag_m__mutmut_10":
        "equivalent: np.asarray(vel row, None) instead of float: Trajectory.vel_ned is numeric,"
        " and norm() and v / speed give float values either way",
    "bambi_fw.companion.flight_controller.xǁFlightControllerǁlag_m__mutmut_12":
        "equivalent: np.asarray(vel row) without dtype: same as mutant 10",
    "bambi_fw.companion.mission_controller.x_return_leg__mutmut_10":
        "equivalent: np.asarray(home_ned) without dtype: same as mutant 8",
    "bambi_fw.companion.mission_controller.x_return_leg__mutmut_3":
        "equivalent: np.asarray(last_ned, None): last is only used in float arithmetic with "
        "home (d, dist, the altitude test); same values for any numeric input",
    "bambi_fw.companion.mission_controller.x_return_leg__mutmut_5":
        "equivalent: np.asarray(last_ned) without dtype: same as mutant 3",
    "bambi_fw.companion.mission_controller.x_return_leg__mutmut_8":
        "equivalent: np.asarray(home_ned, None): same values; only an integer home_ned would "
        "come back with an int dtype from the home-only branch, and the only caller "
        "(_trajectory) passes a float array",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ_retransmission__mutmut_5":
        "equivalent: getattr(msg, 'confirmation', None): without the attribute int(None) raises"
        " TypeError, which the except returns False for, the same result as int(0) > 0",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ_trajectory__mutmut_10":
        "equivalent: np.asarray(path.waypoints_ned) without dtype: same as mutant 8",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ_trajectory__mutmut_8":
        "equivalent: np.asarray(path.waypoints_ned, None): CoveragePath.waypoints_ned is a "
        "float array (and vstack with pos_ned makes the path float anyway)",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁ_send_item__mutmut_35":
        "equivalent: mission_type omitted from mission_item_int_send; pymavlink's default is "
        "mission_type=0, the value passed explicitly",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁanswer_step__mutmut_10":
        "equivalent: max(2, time.monotonic_ns()) instead of max(1, ...); monotonic_ns is the "
        "time since boot in ns (>> 2), so the max is always monotonic_ns()",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁsend_setpoint__mutmut_4":
        "equivalent: np.asarray(x, None) instead of np.asarray(x, float): every caller "
        "(FlightController) passes numeric arrays/tuples; without the dtype the array is int or"
        " float, nan_to_num and float() of each element give the same values on the wire",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁsend_setpoint__mutmut_6":
        "equivalent: np.asarray(x) without dtype: same as mutant 4, numeric inputs give the "
        "same float values after nan_to_num and float()",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁstatustext__mutmut_6":
        "equivalent: text[:51] instead of text[:50]; STATUSTEXT.text is char[50] and pymavlink "
        "packs it with '50s', which drops the 51st byte (checked: a 51-byte text decodes as 50)",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁupload_waypoints__mutmut_27":
        "equivalent: mission_type omitted from mission_count_send; pymavlink's default is "
        "mission_type=0, the value passed explicitly",
    "bambi_fw.coverage.field.x__kml_coords__mutmut_27":
        "equivalent: padding to 4 instead of 3 values gives every tuple the same width (lon, "
        "lat, alt-or-0, 0); every caller passes the array through Parcel/_clean_ring, which "
        "keeps columns [:3], and the closed-ring test reads [:, :2]",
    "bambi_fw.coverage.field.x__kml_coords__mutmut_29":
        "equivalent: pts is a list of lists of Python floats, so np.asarray infers float64 "
        "without the dtype",
    "bambi_fw.coverage.field.x__kml_coords__mutmut_31":
        "equivalent: pts is a list of lists of Python floats, so np.asarray infers float64 "
        "without the dtype",
    "bambi_fw.coverage.field.x__tag__mutmut_4":
        "equivalent: rsplit without maxsplit still ends with the text after the last '}', which"
        " is what [-1] takes",
    "bambi_fw.coverage.field.x__tag__mutmut_5":
        "equivalent: ElementTree tags are '{namespace-uri}local'; a namespace URI cannot "
        "contain '}' (RFC 3986 does not allow it unescaped) and a local name cannot either, so "
        "splitting at the first or the last '}' gives the same local name",
    "bambi_fw.coverage.field.x__tag__mutmut_6":
        "equivalent: rsplit('}', 2)[-1] and rsplit('}', 1)[-1] are both the text after the last"
        " '}'",
    "bambi_fw.coverage.field.xǁFieldǁfrom_geojson__mutmut_11":
        "equivalent: the walker's inherited name is only read for truthiness (`label or name`, "
        "`name or f\"parcel ...\"`, `f\"{name} {k + 1}\" if name`), so None and \"\" give the same "
        "parcels and names",
    "bambi_fw.coverage.field.xǁFieldǁfrom_kml__mutmut_18":
        "equivalent: `found` is only read as `not found`; None and False are both falsy and "
        "every later assignment sets True",
    "bambi_fw.coverage.planner.x__clip_lane__mutmut_21":
        "equivalent: a LineString minus a polygon has no non-empty part of length 0, so `not "
        "empty or length > 0` keeps the same parts as `not empty and length > 0`",
    "bambi_fw.coverage.planner.x__clip_lane__mutmut_23":
        "equivalent: as mutant 21, no non-empty part of the difference has length 0, so `>= 0` "
        "and `> 0` keep the same parts",
    "bambi_fw.coverage.planner.x__heading_candidates__mutmut_86":
        "equivalent: (h - 90) % 180 and (h + 90) % 180 are the same angle in [0, 180) (they "
        "differ by 180), and both are rounded to 3 decimals",
    "bambi_fw.coverage.planner.x_frame_polygons__mutmut_11":
        "equivalent: numpy reads any negative size in reshape as 'the rest' (reshape(-2, 2) == "
        "reshape(-1, 2))",
    "bambi_fw.coverage.planner.x_frame_polygons__mutmut_15":
        "equivalent: headings are a 1-D array or a scalar; reshape(None) keeps either shape and"
        " column_stack / broadcasting give the same (N, 2) corners",
    "bambi_fw.coverage.planner.x_frame_polygons__mutmut_21":
        "equivalent: numpy reads any negative size in reshape as 'the rest' (reshape(-2) == "
        "reshape(-1))",
    "bambi_fw.coverage.planner.x_frame_polygons__mutmut_38":
        "equivalent: length_m is a number; length / 2.0 is exact in any float dtype and the "
        "half-length is promoted to float64 by the float64 arm vectors",
    "bambi_fw.coverage.planner.x_frame_polygons__mutmut_40":
        "equivalent: as mutant 38",
    "bambi_fw.coverage.planner.x_frame_polygons__mutmut_49":
        "equivalent: as mutant 38, for the width",
    "bambi_fw.coverage.planner.x_frame_polygons__mutmut_51":
        "equivalent: as mutant 38, for the width",
    "bambi_fw.coverage.planner.x_frame_polygons__mutmut_7":
        "equivalent: centres are numbers (FloatArray); without the float64 cast integer or "
        "float32 centres are added to the float64 arm vectors and promoted to float64, exactly "
        "as the cast would (tests/unit/test_coverage_cell_cost_headings.py checks int and "
        "float32 centres)",
    "bambi_fw.coverage.planner.x_frame_polygons__mutmut_9":
        "equivalent: as mutant 7: the default dtype of numeric centres is promoted to float64 "
        "by the float64 arm vectors",
    "bambi_fw.coverage.planner.xǁCoveragePathǁfrom_geojson__mutmut_106":
        "equivalent: the values go straight to LocalTangentPlane.to_ned/to_enu, whose _as_1d "
        "converts every column with np.asarray(dtype=float64) (ints, numeric strings and "
        "None->NaN convert the same), and the shape checks see the same shape, so dropping the "
        "reader's dtype changes nothing",
    "bambi_fw.coverage.planner.xǁCoveragePathǁfrom_geojson__mutmut_108":
        "equivalent: the values go straight to LocalTangentPlane.to_ned/to_enu, whose _as_1d "
        "converts every column with np.asarray(dtype=float64) (ints, numeric strings and "
        "None->NaN convert the same), and the shape checks see the same shape, so dropping the "
        "reader's dtype changes nothing",
    "bambi_fw.coverage.planner.xǁCoveragePathǁfrom_geojson__mutmut_110":
        "equivalent: numpy (2.4 here) treats any negative dimension in reshape as the inferred "
        "one, so reshape(-2, 2) == reshape(-1, 2)",
    "bambi_fw.coverage.planner.xǁCoveragePathǁfrom_geojson__mutmut_33":
        "equivalent: the values go straight to LocalTangentPlane.to_ned/to_enu, whose _as_1d "
        "converts every column with np.asarray(dtype=float64) (ints, numeric strings and "
        "None->NaN convert the same), and the shape checks see the same shape, so dropping the "
        "reader's dtype changes nothing",
    "bambi_fw.coverage.planner.xǁCoveragePathǁfrom_geojson__mutmut_35":
        "equivalent: the values go straight to LocalTangentPlane.to_ned/to_enu, whose _as_1d "
        "converts every column with np.asarray(dtype=float64) (ints, numeric strings and "
        "None->NaN convert the same), and the shape checks see the same shape, so dropping the "
        "reader's dtype changes nothing",
    "bambi_fw.mavlink.frames.x__as_buffer__mutmut_14":
        "equivalent: the `or True` also casts 1-D format-'B' views; memoryview.cast('B') of a "
        "C-contiguous 1-D 'B' view is a view of the same bytes with the same len, so n, "
        "from_buffer and the C call are unchanged.",
    "bambi_fw.mavlink.frames.x__vec3__mutmut_13":
        "equivalent: without dtype real_array rounds to float32, but _vec3's result only goes "
        "into bf_frame_cycle_t's float[3] members (vel_ned, thrust_sp_ned), which cffi rounds "
        "to float32 anyway; float64->float32->float64->float32 equals float64->float32.",
    "bambi_fw.mavlink.frames.x__vec3__mutmut_7":
        "equivalent: dtype=None keeps the input's int/uint/float dtype (real_array admits only "
        "kinds iuf, |x| <= 1000); float() of each element gives the same float64 that "
        "astype(float64) gives (exact for ints <= 1000 and float16/32/64, same round-to-nearest"
        " for longdouble), and only these floats leave _vec3.",
    "bambi_fw.mavlink.frames.xǁFrameParserǁfeed_records__mutmut_14":
        "equivalent: for n == 0 it only builds an unused zero-length from_buffer cdata (never "
        "fails on a memoryview); the C call still gets ffi.NULL through its own `if n`.",
    "bambi_fw.mavlink.frames.xǁFrameParserǁfeed_records__mutmut_17":
        "equivalent: ffi.from_buffer(view) defaults to 'char[]'; src + pos is then char*, which"
        " cffi accepts for the const uint8_t * parameter, pointing at the same bytes.",
    "bambi_fw.mavlink.frames.xǁFrameParserǁfeed_records__mutmut_25":
        "equivalent: without an avoidance av is NULL and bf_frame_feed_avoid reads cycle only "
        "in bf_run_steps, which runs only when av != NULL (and the NULL check is `av != 0 && "
        "cycle == 0`), so passing the cycle changes nothing.",
    "bambi_fw.mavlink.frames.xǁFrameParserǁfeed_records__mutmut_38":
        "equivalent: (n + pos) >= (n - pos), so cap is only ever larger (still <= 65536); the "
        "output is sliced to result.records, so extra capacity is unobservable.",
    "bambi_fw.mavlink.frames.xǁFrameParserǁfeed_records__mutmut_39":
        "equivalent: //4 can make cap smaller than the frames in the call; then C stops at a "
        "frame end (records == cap) and the loop carries on from data + consumed, so the "
        "concatenated records and parser state are the same, just over more C calls (the "
        ">65536-frame test passes under it).",
    "bambi_fw.mavlink.frames.xǁFrameParserǁfeed_records__mutmut_40":
        "equivalent: +3 only makes cap one larger; the output is sliced to result.records.",
    "bambi_fw.mavlink.frames.xǁFrameParserǁfeed_records__mutmut_41":
        "equivalent: the 65537 cap only applies when >= 196605 bytes remain and only means one "
        "more slot per C call; C has no cap limit (size_t), and the loop and concatenation give"
        " the same records.",
    "bambi_fw.mavlink.frames.xǁFrameParserǁfeed_records__mutmut_71":
        "equivalent: for n == 0, src is ffi.NULL and ffi.NULL + 0 is a NULL void* (checked), so"
        " C gets NULL data with length 0 as before.",
    "bambi_fw.mavlink.frames.xǁFrameParserǁfeed_records__mutmut_80":
        "equivalent: it always uses np.concatenate, and concatenate of one part returns a copy "
        "with the same FRAME_RECORD_DTYPE and bytes (checked by the dtype and record asserts); "
        "the only change is that the result owns its memory instead of viewing the local `out`,"
        " which no API exposes.",
    "bambi_fw.mavlink.frames.xǁFrameǁfrom_record__mutmut_10":
        "equivalent: same as mutmut_8, omitting dtype= is dtype=None; the np.void already "
        "carries OBSTACLE_MSG_DTYPE, so the 0-d copy is identical.",
    "bambi_fw.mavlink.frames.xǁFrameǁfrom_record__mutmut_8":
        "equivalent: rec['obstacle'] is a np.void whose dtype is the OBSTACLE_MSG_DTYPE object "
        "itself (FRAME_RECORD_DTYPE nests it; checked `is`), so np.array(..., dtype=None) "
        "infers exactly that dtype and copies the same bytes.",
    "bambi_fw.coverage.field.x__read_json__mutmut_2":
        "killed outside mutmut's reach: test_geojson_file_is_read_as_utf8_whatever_the_locale "
        "runs the reader in a subprocess under LC_ALL=C (the only way to get a non-UTF-8 locale "
        "encoding; the trampoline is not active there); applied to the file, the mutant fails "
        "that test",
    "bambi_fw.coverage.field.x__read_json__mutmut_4":
        "killed outside mutmut's reach: as mutmut_2 (open() without encoding reads with the "
        "locale's), failed by the LC_ALL=C subprocess test when applied to the file",
    "bambi_fw.coverage.planner.x__lane_layout__mutmut_49":
        "equivalent: the box's a-margin only has to reach past the polygon's own a-bounds; 2 m "
        "instead of 1 m gives the same intersection",
    "bambi_fw.coverage.planner.x__lane_layout__mutmut_52":
        "equivalent: as mutmut_49, at the other end",
    "bambi_fw.coverage.planner.x__lane_layout__mutmut_59":
        "equivalent: no strip is ever empty or of zero area: every centre lies in [c_min, c_max] "
        "of the cell, whose interior projects onto (c_min, c_max), so each band of half width "
        "swath/2 > 0 holds interior points",
    "bambi_fw.coverage.planner.x__lane_layout__mutmut_60":
        "equivalent: area exactly 0 never occurs (see mutmut_59)",
    "bambi_fw.coverage.planner.x__lane_layout__mutmut_62":
        "equivalent: the continue is never taken (see mutmut_59), so break does not change "
        "anything",
    "bambi_fw.coverage.planner.x__lane_layout__mutmut_67":
        "equivalent: at a_lo == a_hi both branches give a_lo = a_hi = (lo + hi) / 2 (lo + half_f "
        "= hi - half_f is the middle)",
    "bambi_fw.coverage.planner.x__cells_at__mutmut_8":
        "equivalent: plan_coverage always passes a geometry (Polygon() when there is no no-fly "
        "area); an empty one transformed to the lane frame is still empty and _clip_lane leaves "
        "lanes unchanged for it",
    "bambi_fw.coverage.planner.x__cells_at__mutmut_13":
        "equivalent: as mutmut_8 (None is never passed; an empty no-fly geometry clips nothing)",
    "bambi_fw.coverage.planner.x__cells_at__mutmut_22":
        "equivalent: shapely's simplify defaults to preserve_topology=True",
    "bambi_fw.coverage.planner.x__cells_at__mutmut_26":
        "equivalent: a topology-preserving simplification of a non-empty polygon is never empty, "
        "so the fallback is never used",
    "bambi_fw.coverage.planner.x__estimate_work__mutmut_4":
        "equivalent: the target region is a polygon of positive area (Field validation), whose "
        "minimum rotated rectangle is always a Polygon; the LineString/Point branch is never "
        "reached",
    "bambi_fw.coverage.planner.x__estimate_work__mutmut_6":
        "equivalent: the degenerate-rectangle branch is never reached (see mutmut_4)",
    "bambi_fw.coverage.planner.x__estimate_work__mutmut_7":
        "equivalent: the degenerate-rectangle branch is never reached (see mutmut_4)",
    "bambi_fw.coverage.planner.x__estimate_work__mutmut_8":
        "equivalent: the degenerate-rectangle branch is never reached (see mutmut_4)",
    "bambi_fw.coverage.planner.x__estimate_work__mutmut_14":
        "equivalent: the rectangle's first four corners give sides s1, s2, s1: the same minimum "
        "as the first two",
    "bambi_fw.coverage.planner.x__estimate_work__mutmut_18":
        "equivalent: sides always has two entries (a Polygon rectangle), so the else is never "
        "reached",
    "bambi_fw.coverage.planner.x__estimate_work__mutmut_21":
        "equivalent: the else is never reached (see mutmut_18)",
    "bambi_fw.coverage.planner.x__route_len__mutmut_2":
        "equivalent: for fewer than two points np.diff is empty and its sum 0.0, as the else "
        "gives",
    "bambi_fw.coverage.planner.x__route_len__mutmut_15":
        "equivalent: for one point the sum over no segments is 0.0, as the else gives",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_1":
        "equivalent: a semicircle gets ceil(180 / arc_step_deg) segments of equal angle; 180/15 "
        "and 180/16 both give 12, so a default of 16 draws the same turns",
    "bambi_fw.coverage.planner.x__check_position__mutmut_11":
        "equivalent: hint is only read as `hint or '...'`, where None and '' are both false",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_133":
        "equivalent: buffering an empty exclusion gives an empty geometry, and its union with the "
        "discs is the discs",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_138":
        "equivalent: union_all([]) is an empty GeometryCollection instead of an empty Polygon; "
        "every reader of the no-fly area (region, home check, router, GeoJSON, QGC plan) tests "
        "is_empty or skips non-polygons first",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_142":
        "equivalent: the difference with an empty geometry is the target itself",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_206":
        "equivalent: with no cells the per-cell loop runs zero times and returns the same empty "
        "list",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_190":
        "not killed (open): `many` (more than 500 estimated lanes) only thins the heading search "
        "to bound the planning time; no test plans a field of more than 500 lanes (about 3 km "
        "wide at a 6 m spacing)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_191":
        "not killed (open): the 500-lane bound of the thinned heading search (see mutmut_190), at "
        "exactly 500 estimated lanes",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_192":
        "not killed (open): the 500-lane bound of the thinned heading search (see mutmut_190), at "
        "501",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_216":
        "not killed (open): searches per-cell headings also on fields of more than 500 lanes (see "
        "mutmut_190)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_230":
        "not killed (open): simplifying the re-oriented sub-cells by 1 m instead of 0 moves lane "
        "ends by the sagitta of the no-fly discs' facets (< 1 m); lanes are still clipped against "
        "the true no-fly area, so no test sees it",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_232":
        "not killed (open): the per-cell split penalty (2 lane spacings per extra sub-cell) only "
        "decides between close candidates; no test has a cell whose choice flips with it",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_236":
        "not killed (open): the per-cell split penalty (see mutmut_232)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_237":
        "not killed (open): the per-cell split penalty (see mutmut_232)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_238":
        "not killed (open): the per-cell split penalty (see mutmut_232)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_239":
        "not killed (open): the per-cell split penalty (see mutmut_232)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_242":
        "not killed (open): between per-cell headings of equal cost the first candidate wins "
        "instead of the last; equal costs to the last bit need a symmetric cell whose rotated "
        "lanes round alike",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_287":
        "not killed (open): compares headings with the exact cell order up to the default bound "
        "instead of 6 cells; this bounds the planning time and changes a heading only when the "
        "heuristic order of 7 or more cells ranks two headings differently, which no test has",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_306":
        "not killed (open): the thinned heading list on fields of more than 500 lanes (see "
        "mutmut_190)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_307":
        "not killed (open): the thinned heading list on fields of more than 500 lanes (see "
        "mutmut_190)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_308":
        "not killed (open): the thinned heading list on fields of more than 500 lanes (see "
        "mutmut_190)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_309":
        "not killed (open): the thinned heading list on fields of more than 500 lanes (see "
        "mutmut_190)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_310":
        "not killed (open): the thinned heading list on fields of more than 500 lanes (see "
        "mutmut_190)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_311":
        "not killed (open): the thinned heading list on fields of more than 500 lanes (see "
        "mutmut_190)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_312":
        "not killed (open): the thinned heading list on fields of more than 500 lanes (see "
        "mutmut_190)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_313":
        "not killed (open): the thinned heading list on fields of more than 500 lanes (see "
        "mutmut_190)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_318":
        "not killed (open): a candidate heading with no cells at all (every lane clipped away by "
        "no-fly areas) ends the search instead of being skipped; no test has such a heading",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_319":
        "not killed (open): the cell count above which headings are ranked by the cells' own cost "
        "instead of an ordered route (a planning-time bound); "
        "test_on_a_comb_of_many_cells_the_search_finds_the_shorter_heading checks the result, "
        "which these bounds do not change there",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_320":
        "not killed (open): as mutmut_319",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_321":
        "not killed (open): as mutmut_319",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_323":
        "not killed (open): the transit allowance of the many-cell ranking (two lane spacings per "
        "cell) changes no ranking in the tests' fields (see mutmut_319)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_325":
        "not killed (open): ranks many-cell headings with the corner-turn cost instead of the arc "
        "one; same ranking on the comb (see mutmut_319)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_326":
        "not killed (open): the transit allowance of the many-cell ranking (see mutmut_323)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_327":
        "not killed (open): the transit allowance of the many-cell ranking (see mutmut_323)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_328":
        "not killed (open): the transit allowance of the many-cell ranking (see mutmut_323)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_333":
        "not killed (open): ranks headings with the exact order up to 10 cells instead of 6 (a "
        "planning-time bound, see mutmut_287)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_334":
        "not killed (open): ranks headings with the exact order up to 7 cells instead of 6 (see "
        "mutmut_287)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_339":
        "not killed (open): a tie-break weight of 1 m per lane instead of 1 mm decides only "
        "between headings whose routes differ by less than a metre per lane of difference; no "
        "test field has two such headings",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_343":
        "equivalent in practice: `<=` differs from `<` only when a total equals the best minus "
        "1e-6 to the last bit",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_360":
        "equivalent: TransitRouter treats an empty no-fly geometry as no no-fly area (self.active "
        "= nofly is not None and not nofly.is_empty)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_370":
        "equivalent: the flags become a bool array (np.asarray(flags, dtype=bool)), where None is "
        "False",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_373":
        "equivalent: None in the flags is False in the bool array (see mutmut_370)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_377":
        "equivalent: the points are float64 already (cell routes and router nodes), so asarray "
        "without a dtype keeps float64",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_379":
        "equivalent: as mutmut_377",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_413":
        "equivalent: None in the flags is False in the bool array (see mutmut_370)",
    "bambi_fw.campaign.driver.x_run_campaign__mutmut_197":
        "equivalent in practice: the else is taken only when perf_counter() returned the same "
        "value twice around a campaign that ran (wall == 0)",
    "bambi_fw.campaign.driver.x_run_campaign__mutmut_77":
        "equivalent in the results: n_workers=None gives a LocalCluster of one worker per core "
        "instead of 2; the records do not depend on the number of workers "
        "(tests/integration/test_campaign.py checks that with Dask)",
    "bambi_fw.campaign.driver.x_run_campaign__mutmut_95":
        "equivalent: pure=None is Dask's default, which for a task with random state off is as "
        "pure=False here: every chunk's arguments differ, so no two tasks are merged",
    "bambi_fw.campaign.driver.x_run_campaign__mutmut_100":
        "equivalent: as mutmut_95 (pure left at Dask's default)",
    "bambi_fw.campaign.driver.x_run_campaign__mutmut_101":
        "equivalent: pure=True merges only tasks with equal arguments; every chunk holds other "
        "keys",
    "bambi_fw.campaign.driver.x\u01c1_InlineClient\u01c1submit__mutmut_1":
        "equivalent: the inline client ignores pure",
    "bambi_fw.campaign.shards.x_write_manifest__mutmut_50":
        "equivalent through the API: the default only matters for a first manifest with n = 0, "
        "which run_campaign refuses (n >= 1)",
    "bambi_fw.campaign.shards.x_sha256__mutmut_11":
        "equivalent: read(None) reads the whole file in one block; the digest is the same",
    "bambi_fw.campaign.shards.x_sha256__mutmut_13":
        "equivalent: another block size, the same digest",
    "bambi_fw.campaign.shards.x_sha256__mutmut_14":
        "equivalent: another block size, the same digest",
    "bambi_fw.campaign.shards.x_save_manifest__mutmut_4":
        "equivalent: every caller hands a manifest that holds 'shards' (write_manifest sets it, "
        "write_shard and repair assign it before saving)",
    "bambi_fw.campaign.shards.x_save_manifest__mutmut_6":
        "equivalent: as mutmut_4",
    "bambi_fw.campaign.shards.x_save_manifest__mutmut_14":
        "equivalent: the manifest's indentation; it is read with json.loads, which ignores it",
    "bambi_fw.campaign.shards.x_save_manifest__mutmut_16":
        "equivalent: as mutmut_14",
    "bambi_fw.campaign.shards.x_save_manifest__mutmut_17":
        "equivalent: as mutmut_14",
    "bambi_fw.campaign.shards.x_write_shard__mutmut_7":
        "equivalent: the campaign directory exists (write_shard reads its manifest first), so the "
        "shard directory's parent is there",
    "bambi_fw.campaign.shards.x_write_shard__mutmut_9":
        "equivalent: as mutmut_7",
    "bambi_fw.campaign.shards.x_write_shard__mutmut_11":
        "equivalent: as mutmut_7",
    "bambi_fw.campaign.shards.x_repair__mutmut_10":
        "equivalent: flushing of the stderr lines (line-buffered or flushed at exit either way)",
    "bambi_fw.campaign.shards.x_repair__mutmut_13":
        "equivalent: as mutmut_10",
    "bambi_fw.campaign.shards.x_repair__mutmut_14":
        "equivalent: as mutmut_10",
    "bambi_fw.campaign.shards.x_repair__mutmut_23":
        "equivalent: the temporaries were listed by check_shards a moment before; only a "
        "concurrent writer could remove one in between",
    "bambi_fw.campaign.shards.x_repair__mutmut_24":
        "equivalent: as mutmut_23",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_422":
        "not killed (open): the warning for a lane that still passes through a no-fly margin "
        "after clipping; _clip_lane keeps lanes out of it, so no test produces one",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_426":
        "equivalent: cell-route points are float64 already",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_428":
        "equivalent: as mutmut_426",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_436":
        "equivalent: the flags are Python bools, so asarray without a dtype is a bool array",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_438":
        "equivalent: as mutmut_436",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_456":
        "equivalent in practice: two points exactly 1e-6 m apart",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_494":
        "not killed (open): adds a second end capture when a lane is a multiple of the trigger "
        "distance to within 1e-6 of its length; waypoints are kept to the millimetre, so no test "
        "field has such a lane",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_497":
        "equivalent in practice: the end gap equal to 1e-6 x length to the last bit",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_504":
        "equivalent in practice: max(2, L) differs from max(1, L) only for lanes shorter than 2 "
        "m, where the end test compares a gap of at least 1e-6 m either way",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_527":
        "equivalent: every plan has at least one capture (a lane of zero length still gets its "
        "point), so caps is never empty",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_529":
        "equivalent: the branch for no captures is never taken (see mutmut_527)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_530":
        "equivalent: the branch for no captures is never taken (see mutmut_527)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_531":
        "equivalent: the branch for no captures is never taken (see mutmut_527)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_534":
        "equivalent: the headings are Python floats, asarray gives float64 either way",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_536":
        "equivalent: as mutmut_534",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_548":
        "equivalent: frames is never empty (see mutmut_527)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_556":
        "equivalent: the difference with an empty exclusion geometry is the parcel itself",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_567":
        "equivalent in practice: a parcel whose surveyable part is of positive area but at most 1 "
        "m^2",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_591":
        "equivalent: for a single-point path (a fragment flown without transit) np.diff is empty, "
        "the same as np.zeros(0)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_602":
        "equivalent: as mutmut_591",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_605":
        "equivalent: a single-point path gets one length of 0.0 instead of none; every sum over "
        "it is still 0",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_619":
        "equivalent: without lanes the path has no segments, and an empty slice of an empty array "
        "sums to 0 whatever its bounds",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_620":
        "equivalent: as mutmut_619",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_655":
        "equivalent in practice: a path longer than 0 and at most 1 m (a fragment of under a "
        "metre with its one short leg)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_660":
        "equivalent: the bound (area / spacing) is always > 0, the target having positive area",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_662":
        "equivalent: as mutmut_660",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_664":
        "equivalent: the else branch is never taken (see mutmut_660)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_669":
        "equivalent in practice: as mutmut_655",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_736":
        "equivalent: terrain_m=None is the dataclass default",
    "bambi_fw.coverage.field.x__clean_ring__mutmut_44":
        "equivalent: for a single vertex np.diff is empty and nothing is dropped either way",
    "bambi_fw.coverage.field.x__clean_ring__mutmut_45":
        "equivalent: a ring of two vertices is refused as degenerate whether or not a repeat is "
        "dropped",
    "bambi_fw.coverage.field.x\u01c1Parcel\u01c1__post_init____mutmut_23":
        "equivalent: the check polygon is used only for is_valid and area, which shapely computes "
        "in the plane (a z coordinate is ignored)",
    "bambi_fw.coverage.field.x\u01c1Parcel\u01c1__post_init____mutmut_24":
        "equivalent: as mutmut_23, for the holes",
    "bambi_fw.coverage.field.x\u01c1Parcel\u01c1__post_init____mutmut_28":
        "equivalent: a valid polygon of three or more distinct vertices has positive area (a "
        "zero-area ring is invalid and refused just before)",
    "bambi_fw.coverage.planner.x__cell_route__mutmut_33":
        "equivalent: the run-in is the route's first point, which carries no flag (add records a "
        "flag only for the segment that ends at a point)",
    "bambi_fw.coverage.planner.x__cell_route__mutmut_38":
        "equivalent: as mutmut_33",
    "bambi_fw.coverage.field.x\u01c1Parcel\u01c1__post_init____mutmut_30":
        "equivalent: the message of a branch that cannot be reached (see mutmut_28)",
    "bambi_fw.coverage.planner.x__cell_route__mutmut_109":
        "equivalent: perp . out = 0 only if the two lanes had the same c; lanes of a cell never "
        "do",
    "bambi_fw.companion.flight_controller.x\u01c1FlightController\u01c1start__mutmut_12":
        "equivalent: _paused_now is only tested for truth, and None is false like False",
    "bambi_fw.companion.flight_controller.x\u01c1FlightController\u01c1start__mutmut_14":
        "equivalent: _pause_start is set when a pause begins and read only while paused; the "
        "value given at start is never read",
    "bambi_fw.companion.flight_controller.x\u01c1FlightController\u01c1start__mutmut_15":
        "equivalent: as mutmut_14",
    "bambi_fw.companion.mission_controller.x\u01c1MissionController\u01c1_trajectory__mutmut_3":
        "equivalent: the assertion only guards; _trajectory is entered with both the trigger and "
        "the path set",
    "bambi_fw.companion.mission_controller.x\u01c1MissionController\u01c1_trajectory__mutmut_70":
        "equivalent in practice: a leg of exactly 5 cm",
    "bambi_fw.companion.mission_controller.x\u01c1MissionController\u01c1_trajectory__mutmut_94":
        "equivalent in practice: the announced duration rounded to the second from the last "
        "sample or the one before (1 / rate earlier); they round alike unless the duration ends "
        "within 1 / rate of a half second",
    "bambi_fw.coverage.planner.x__cells_at__mutmut_16":
        "equivalent: simplify(0) only drops collinear vertices, which change neither the "
        "boustrophedon cells nor their lanes (checked on a rectangle with collinear vertices: "
        "same cell, same lanes)",
    "bambi_fw.companion.mission_controller.x\u01c1MissionController\u01c1fault__mutmut_13":
        "equivalent: since Python 3.10 print_exception ignores its first argument when the "
        "exception and traceback are given",
    "bambi_fw.companion.mission_controller.x\u01c1MissionController\u01c1fault__mutmut_21":
        "equivalent: as mutmut_13",
    "bambi_fw.companion.mission_controller.x\u01c1MissionController\u01c1fault__mutmut_16":
        "equivalent: print_exception writes to sys.stderr when file is None",
    "bambi_fw.companion.mission_controller.x\u01c1MissionController\u01c1fault__mutmut_20":
        "equivalent: as mutmut_16 (file left at its default, sys.stderr)",
    "bambi_fw.companion.mission_controller.x\u01c1MissionController\u01c1enter_failsafe__mutmut_23":
        "equivalent: the STATUSTEXT is cut at 50 characters, and 'BB_FAILSAFE_HOLD-' plus a "
        "40-character note is already longer",
    "bambi_fw.coverage.planner.x__resolve_origin__mutmut_9":
        "equivalent: LocalTangentPlane's altitude defaults to 0.0",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_65":
        "equivalent in practice: the union's area plus 1e-6 m^2 equal to the parcels' sum to the "
        "last bit",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_70":
        "equivalent: union_all([]) is an empty geometry, and every reader of excl tests is_empty "
        "first (as mutmut_138)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_78":
        "equivalent: an empty target has zero area, and a difference of polygons that is not "
        "empty has positive area (GEOS drops lower-dimensional pieces of a polygon difference)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_79":
        "equivalent: as mutmut_78, a target of exactly zero area that is not empty does not occur",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_103":
        "equivalent in practice: a field spanning exactly 20,000 m to the last bit",
    "bambi_fw.companion.mission_controller.x_run_companion__mutmut_51":
        "equivalent in practice: the linger ending exactly FINAL_LINGER_S after the last mission "
        "to the clock's resolution",
    "bambi_fw.coverage.planner.x__cell_route__mutmut_185":
        "equivalent: the route points are Python floats, so asarray gives float64 without the "
        "dtype",
    "bambi_fw.coverage.planner.x__cell_route__mutmut_187":
        "equivalent: as mutmut_185",
    "bambi_fw.coverage.planner.x__cell_route__mutmut_193":
        "equivalent: the (a, c) array has two columns, so 1:3 is 1:2",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_634":
        "equivalent: without lanes union_all([]) is empty, and its length outside the field is 0, "
        "as the else gives",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_498":
        "not killed (open): the end-capture tolerance divided instead of multiplied by the lane "
        "length; it differs only for a lane within 0.2 mm of a multiple of the trigger distance, "
        "which millimetre waypoints cannot give (see mutmut_494)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_371":
        "killed on today's code by test_transit_legs_go_around_no_fly_areas_and_are_not_lanes "
        "(the mutant applied to the file); the re-run used the run's planner.py, where that test "
        "fails unmutated (the defect it was written for), so it was left out there",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_406":
        "killed on today's code by test_transit_legs_go_around_no_fly_areas_and_are_not_lanes "
        "(see mutmut_371)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_412":
        "killed on today's code by test_transit_legs_go_around_no_fly_areas_and_are_not_lanes "
        "(see mutmut_371)",
    "bambi_fw.coverage.planner.x_plan_coverage__mutmut_414":
        "killed on today's code by test_transit_legs_go_around_no_fly_areas_and_are_not_lanes "
        "(see mutmut_371)",
    # -- companion, the complete run of this round (re-run and applied one by one) ------------
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁ__init____mutmut_3":
        "killed by "
        "test_companion_link_transport.py::test_the_link_sets_mavlink2_for_pymavlink_when_the_process_has_not "
        "(the mutant applied to the file: setdefault(key, None) raises TypeError where MAVLINK20 "
        "is unset)",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁ__init____mutmut_8":
        "equivalent: mavutil's own MAVLink object, which the source ids configure, is replaced on"
        " the next line by the dialect's MAVLink with the same ids; the link never uses mavutil's"
        " helpers that read source_system/source_component",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁ__init____mutmut_9":
        "equivalent: mavutil's own MAVLink object, which the source ids configure, is replaced on"
        " the next line by the dialect's MAVLink with the same ids; the link never uses mavutil's"
        " helpers that read source_system/source_component",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁ__init____mutmut_10":
        "killed by "
        "test_companion_link_transport.py::test_a_tcp_link_that_the_autopilot_drops_connects_again "
        "(the mutant applied to the file)",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁ__init____mutmut_12":
        "equivalent: mavutil's own MAVLink object, which the source ids configure, is replaced on"
        " the next line by the dialect's MAVLink with the same ids; the link never uses mavutil's"
        " helpers that read source_system/source_component",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁ__init____mutmut_13":
        "equivalent: mavutil's own MAVLink object, which the source ids configure, is replaced on"
        " the next line by the dialect's MAVLink with the same ids; the link never uses mavutil's"
        " helpers that read source_system/source_component",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁ__init____mutmut_14":
        "killed by "
        "test_companion_link_transport.py::test_a_tcp_link_that_the_autopilot_drops_connects_again "
        "(the mutant applied to the file)",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁ__init____mutmut_15":
        "killed by "
        "test_companion_link_transport.py::test_a_tcp_link_that_the_autopilot_drops_connects_again "
        "(the mutant applied to the file)",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁ__init____mutmut_33":
        "equivalent: without initial_timestamp pymavlink's setup_signing computes the same one "
        "(10 us ticks since 2015-01-01 from time.time()) as signing_timestamp_now",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁ__init____mutmut_35":
        "equivalent: sign_outgoing=True is setup_signing's default",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁ__init____mutmut_36":
        "equivalent: without initial_timestamp pymavlink's setup_signing computes the same one "
        "(10 us ticks since 2015-01-01 from time.time()) as signing_timestamp_now",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁpoll__mutmut_26":
        "killed by "
        "test_companion_link_transport.py::test_one_poll_reads_at_most_max_poll_batch_and_the_next_the_rest "
        "(the bound is now MAX_POLL_BATCH = 2000, n >= MAX_POLL_BATCH; > and 2001 applied to the "
        "file are killed)",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁpoll__mutmut_27":
        "killed by "
        "test_companion_link_transport.py::test_one_poll_reads_at_most_max_poll_batch_and_the_next_the_rest "
        "(see mutmut_26)",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁ_on__mutmut_82":
        "equivalent: pymavlink hands the 72 distances over as a list of Python ints, which numpy "
        "stores as int64 without a dtype too",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁ_on__mutmut_84":
        "equivalent: pymavlink hands the 72 distances over as a list of Python ints, which numpy "
        "stores as int64 without a dtype too",
    "bambi_fw.companion.vehicle.xǁVehicleLinkǁ_on__mutmut_107":
        "equivalent: the COMMAND_ACK loop is the last statement _on runs for that message, so "
        "return and break end the same way",
    "bambi_fw.companion.trigger.x_validate_trigger__mutmut_177":
        "killed by "
        "test_companion_trigger_fields.py::test_the_range_is_measured_at_the_points_own_altitude "
        "(the mutant applied to the file)",
    "bambi_fw.companion.trigger.x_validate_trigger__mutmut_189":
        "killed by "
        "test_companion_trigger_fields.py::test_a_point_exactly_max_range_m_from_home_is_accepted "
        "(the mutant applied to the file)",
    "bambi_fw.companion.flight_controller.xǁFlightControllerǁ__init____mutmut_8":
        "equivalent: start() sets tau_s and _tries before the first state that reads them",
    "bambi_fw.companion.flight_controller.xǁFlightControllerǁ__init____mutmut_9":
        "equivalent: start() sets tau_s and _tries before the first state that reads them",
    "bambi_fw.companion.flight_controller.xǁFlightControllerǁ__init____mutmut_10":
        "equivalent: _t_state is read only in PUBLISHING_FIRST_POINTS / WAITING_FOR_MODE_CHANGE /"
        " HOVERING, each entered through _go, which sets it",
    "bambi_fw.companion.flight_controller.xǁFlightControllerǁ__init____mutmut_11":
        "equivalent: _t_state is read only in PUBLISHING_FIRST_POINTS / WAITING_FOR_MODE_CHANGE /"
        " HOVERING, each entered through _go, which sets it",
    "bambi_fw.companion.flight_controller.xǁFlightControllerǁ__init____mutmut_13":
        "equivalent: start() sets tau_s and _tries before the first state that reads them",
    "bambi_fw.companion.flight_controller.xǁFlightControllerǁ__init____mutmut_14":
        "equivalent: start() sets tau_s and _tries before the first state that reads them",
    "bambi_fw.companion.flight_controller.xǁFlightControllerǁ__init____mutmut_15":
        "equivalent: _hover_here sets the hover position, yaw and resume flag before HOVERING "
        "reads them",
    "bambi_fw.companion.flight_controller.xǁFlightControllerǁ__init____mutmut_16":
        "equivalent: _hover_here sets the hover position, yaw and resume flag before HOVERING "
        "reads them",
    "bambi_fw.companion.flight_controller.xǁFlightControllerǁ__init____mutmut_17":
        "equivalent: _hover_here sets the hover position, yaw and resume flag before HOVERING "
        "reads them",
    "bambi_fw.companion.flight_controller.xǁFlightControllerǁ__init____mutmut_18":
        "equivalent: _hover_here sets the hover position, yaw and resume flag before HOVERING "
        "reads them",
    "bambi_fw.companion.flight_controller.xǁFlightControllerǁ__init____mutmut_19":
        "equivalent: _hover_here sets the hover position, yaw and resume flag before HOVERING "
        "reads them",
    "bambi_fw.companion.flight_controller.xǁFlightControllerǁtick__mutmut_4":
        "equivalent: on the first tick _t_last is NaN and max(0.0, t - NaN) is 0.0, the same dt",
    "bambi_fw.companion.flight_controller.xǁFlightControllerǁtick__mutmut_6":
        "equivalent: the first tick of a flight controller is always in READY (a new one starts "
        "there and FLYING is two transitions and ticks away), where dt is not used",
    "bambi_fw.companion.mission_controller.xǁMcConfigǁ__post_init____mutmut_51":
        "equivalent: a valid spec has one colon (no state name has one, the kind is raise or "
        "kill), where partition and rpartition split alike; with two or more both leave an "
        "invalid kind or state",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ__init____mutmut_6":
        "equivalent: the trigger and its sender are read only after a start set both "
        "(_retransmission compares them first with an accepted trigger, which neither None nor ''"
        " equals)",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ__init____mutmut_7":
        "equivalent: the trigger and its sender are read only after a start set both "
        "(_retransmission compares them first with an accepted trigger, which neither None nor ''"
        " equals)",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ__init____mutmut_8":
        "equivalent: _t_state and _fs_t_req are set by _go / enter_failsafe / _failsafe_land "
        "before any state that reads them (INIT and READY do not)",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ__init____mutmut_9":
        "equivalent: _t_state and _fs_t_req are set by _go / enter_failsafe / _failsafe_land "
        "before any state that reads them (INIT and READY do not)",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ__init____mutmut_11":
        "equivalent: the start sets _arm_tries (on_trigger) and the take-off _upload_tries before"
        " ARMING / CHANGING_TO_AUTO_MODE read them",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ__init____mutmut_12":
        "equivalent: the start sets _arm_tries (on_trigger) and the take-off _upload_tries before"
        " ARMING / CHANGING_TO_AUTO_MODE read them",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ__init____mutmut_13":
        "equivalent: the start sets _arm_tries (on_trigger) and the take-off _upload_tries before"
        " ARMING / CHANGING_TO_AUTO_MODE read them",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ__init____mutmut_14":
        "equivalent: the start sets _arm_tries (on_trigger) and the take-off _upload_tries before"
        " ARMING / CHANGING_TO_AUTO_MODE read them",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ__init____mutmut_15":
        "equivalent: MissionController.home is written by _plan and read nowhere",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ__init____mutmut_16":
        "equivalent: the trajectory is read only after _trajectory assigned it",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ__init____mutmut_27":
        "equivalent: the flag is only tested for truth, and None is false as False is",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ__init____mutmut_37":
        "equivalent: the flag is only tested for truth, and None is false as False is",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ__init____mutmut_40":
        "equivalent: _t_state and _fs_t_req are set by _go / enter_failsafe / _failsafe_land "
        "before any state that reads them (INIT and READY do not)",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ__init____mutmut_45":
        "equivalent: the flag is only tested for truth, and None is false as False is",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ__init____mutmut_53":
        "equivalent: the flag is only tested for truth, and None is false as False is",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁenter_failsafe__mutmut_25":
        "equivalent: with the vehicle already in LAND nothing reads _cmd before a new start "
        "resets it (FAILSAFE_LAND's tick asks for LAND without looking at the last command)",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ_inject__mutmut_6":
        "equivalent: a valid spec has one colon (no state name has one, the kind is raise or "
        "kill), where partition and rpartition split alike; with two or more both leave an "
        "invalid kind or state",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ_tick__mutmut_115":
        "equivalent: the branch runs only when the mode is neither AUTO.MISSION nor None, so the "
        "'?' fallback is never taken",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ_tick__mutmut_145":
        "equivalent: LANDING follows COVERAGE_FLIGHT (entry -2) or TAKING_OFF, which follows "
        "ARMING and READY, and COVERAGE_FLIGHT never goes to READY directly; COVERAGE_FLIGHT is "
        "never exactly five entries back",
    "bambi_fw.companion.mission_controller.xǁMissionControllerǁ_trajectory__mutmut_26":
        "killed in effect (timeout): home's longitude as its latitude puts home about 3,900 km "
        "south and the trajectory generation there does not end within mutmut's timeout",
    "bambi_fw.companion.mission_controller.x_run_companion__mutmut_16":
        "equivalent: the first autopilot time is 0.0 (VehicleState), which differs from None, +1,"
        " -1 and -2 alike: the loop ticks at once in each case",
    "bambi_fw.companion.mission_controller.x_run_companion__mutmut_17":
        "equivalent: the first autopilot time is 0.0 (VehicleState), which differs from None, +1,"
        " -1 and -2 alike: the loop ticks at once in each case",
    "bambi_fw.companion.mission_controller.x_run_companion__mutmut_18":
        "equivalent: the first autopilot time is 0.0 (VehicleState), which differs from None, +1,"
        " -1 and -2 alike: the loop ticks at once in each case",
    "bambi_fw.companion.mission_controller.x_run_companion__mutmut_19":
        "equivalent: a step request is an int, which differs from None and '' alike",
    "bambi_fw.companion.mission_controller.x_run_companion__mutmut_25":
        "equivalent: < and <= on the wall-clock bound differ only at the same nanosecond",
    # -- campaign, the run of this round (after the tqdm lock fix; applied one by one) -------
    "bambi_fw.campaign.driver.x_run_campaign__mutmut_2":
        "killed by test_campaign_bookkeeping_edges.py::test_the_default_cluster_has_two_workers "
        "(the mutant applied to the file)",
    "bambi_fw.campaign.driver.x_run_campaign__mutmut_17":
        "equivalent: write_manifest adds extra only when it is truthy, and None and \"\" are both "
        "false",
    "bambi_fw.campaign.driver.x_run_campaign__mutmut_45":
        "killed by "
        "test_campaign_bookkeeping_edges.py::test_a_directory_repair_cannot_fix_is_refused_naming_it "
        "(applied to the file)",
    "bambi_fw.campaign.driver.x_run_campaign__mutmut_106":
        "not killed (open): tqdm's rate smoothing changes only the rate the bar displays; its "
        "description, counts, unit and collision counts are checked "
        "(test_defaults_chunk_20_shards_of_500_and_a_progress_bar)",
    "bambi_fw.campaign.driver.x_run_campaign__mutmut_110":
        "killed by "
        "test_campaign_bookkeeping_edges.py::test_without_progress_a_campaign_writes_nothing_on_stderr "
        "(applied to the file)",
    "bambi_fw.campaign.driver.x_run_campaign__mutmut_111":
        "not killed (open): tqdm's rate smoothing (see mutmut_106)",
    "bambi_fw.campaign.driver.x_run_campaign__mutmut_114":
        "not killed (open): tqdm's rate smoothing (see mutmut_106)",
    "bambi_fw.campaign.driver.x_run_campaign__mutmut_133":
        "not killed (open): whether setting the collision postfix redraws the bar at once; the "
        "postfix's content is checked (see mutmut_106)",
    "bambi_fw.campaign.driver.x_run_campaign__mutmut_135":
        "not killed (open): the postfix redraw (see mutmut_133)",
    "bambi_fw.campaign.driver.x_run_campaign__mutmut_136":
        "not killed (open): the postfix redraw (see mutmut_133)",
    "bambi_fw.campaign.driver.x_run_campaign__mutmut_157":
        "killed by "
        "test_campaign_bookkeeping_edges.py::test_a_clock_that_does_not_advance_gives_no_rate_rather_than_a_division_by_zero "
        "(applied to the file)",
    "bambi_fw.campaign.driver.x_run_campaign__mutmut_193":
        "killed by "
        "test_campaign_bookkeeping_edges.py::test_a_clock_that_does_not_advance_gives_no_rate_rather_than_a_division_by_zero "
        "(applied to the file)",
    "bambi_fw.campaign.driver.x_run_campaign__mutmut_195":
        "killed by "
        "test_campaign_bookkeeping_edges.py::test_a_clock_that_does_not_advance_gives_no_rate_rather_than_a_division_by_zero "
        "(applied to the file)",
    "bambi_fw.campaign.shards.x_sha256__mutmut_7":
        "killed in effect (timeout): with None as the sentinel, iter() never stops on the empty "
        "read at the end of the file",
    "bambi_fw.campaign.shards.x_write_shard__mutmut_21":
        "killed by "
        "test_campaign_bookkeeping_edges.py::test_a_missing_shards_number_stays_reserved "
        "(applied to the file)",
    "bambi_fw.campaign.shards.x_repair__mutmut_28":
        "killed by "
        "test_campaign_bookkeeping_edges.py::test_repair_of_orphans_under_a_manifest_without_its_lists "
        "(applied to the file)",
    "bambi_fw.campaign.shards.x_repair__mutmut_30":
        "killed by "
        "test_campaign_bookkeeping_edges.py::test_repair_of_orphans_under_a_manifest_without_its_lists "
        "(applied to the file)",
    "bambi_fw.campaign.shards.x_repair__mutmut_69":
        "equivalent: the ValueError's message is never shown: it is caught at once and the log "
        "and the manifest name only its type",
    "bambi_fw.campaign.shards.x_repair__mutmut_81":
        "killed by "
        "test_campaign_bookkeeping_edges.py::test_repair_of_orphans_under_a_manifest_without_its_lists "
        "(applied to the file)",
    "bambi_fw.campaign.shards.x_repair__mutmut_83":
        "killed by "
        "test_campaign_bookkeeping_edges.py::test_repair_of_orphans_under_a_manifest_without_its_lists "
        "(applied to the file)",
    "bambi_fw.campaign.shards.x_read_records__mutmut_10":
        "killed outside mutmut's reach by "
        "test_campaign_shards.py::test_the_damaged_shard_warning_points_at_the_caller "
        "(deselected under mutmut, whose trampoline adds a frame; the mutant applied to the "
        "file)",
    "bambi_fw.campaign.shards.x_read_records__mutmut_13":
        "killed outside mutmut's reach (see mutmut_10)",
    "bambi_fw.campaign.shards.x_damaged_record__mutmut_8":
        "killed by "
        "test_campaign_bookkeeping_edges.py::test_damaged_record_for_a_profile_or_an_entry_a_shard_does_not_describe "
        "(applied to the file)",
    "bambi_fw.campaign.shards.x_damaged_record__mutmut_10":
        "killed by "
        "test_campaign_bookkeeping_edges.py::test_damaged_record_for_a_profile_or_an_entry_a_shard_does_not_describe "
        "(applied to the file)",
    "bambi_fw.campaign.shards.x_damaged_record__mutmut_16":
        "killed by "
        "test_campaign_bookkeeping_edges.py::test_damaged_record_for_a_profile_or_an_entry_a_shard_does_not_describe "
        "(applied to the file)",
    "bambi_fw.campaign.shards.x_damaged_record__mutmut_34":
        "killed by "
        "test_campaign_bookkeeping_edges.py::test_damaged_record_for_a_profile_or_an_entry_a_shard_does_not_describe "
        "(applied to the file)",
    "bambi_fw.campaign.shards.x_damaged_record__mutmut_36":
        "killed by "
        "test_campaign_bookkeeping_edges.py::test_damaged_record_for_a_profile_or_an_entry_a_shard_does_not_describe "
        "(applied to the file)",
    # -- trajectory, the complete run of this round (re-run by name; a few applied by hand) ---
    "bambi_fw.trajectory.csv_io.x_read_csv__mutmut_2":
        "not killed (open): the locale's encoding instead of UTF-8; the header and the numbers "
        "are ASCII, so only a non-UTF-8 locale with a non-ASCII file could differ",
    "bambi_fw.trajectory.csv_io.x_read_csv__mutmut_4":
        "not killed (open): the locale's encoding instead of UTF-8; the header and the numbers "
        "are ASCII, so only a non-UTF-8 locale with a non-ASCII file could differ",
    "bambi_fw.trajectory.csv_io.x_write_csv__mutmut_41":
        "not killed (open): NumPy's default format %.18e instead of %.9g; the values read back "
        "are the same to 1e-9 and the tests read them back, not the text",
    "bambi_fw.trajectory.feasible.x__arrival_heading__mutmut_10":
        "equivalent: index -1 is the final stop, which is not a line, so the extra iteration "
        "adds nothing",
    "bambi_fw.trajectory.feasible.x__arrival_heading__mutmut_12":
        "equivalent: the piece list alternates stop/blend and line (lines at the odd indices), "
        "so stepping by two from the line before a stop visits every line",
    "bambi_fw.trajectory.feasible.x__arrival_heading__mutmut_13":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.feasible.x__yaw_along_tangent__mutmut_16":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.feasible.x__yaw_along_tangent__mutmut_19":
        "equivalent: np.all(None) is False, so the condition becomes np.any(ok): with every "
        "tangent defined the hold changes nothing",
    "bambi_fw.trajectory.feasible.x__yaw_along_tangent__mutmut_44":
        "equivalent: at the first defined index both give that index",
    "bambi_fw.trajectory.feasible.x__yaw_along_tangent__mutmut_49":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.feasible.x__yaw_along_tangent__mutmut_69":
        "equivalent: the replaced value is masked out by the surrounding np.where (it only "
        "avoids a division by zero)",
    "bambi_fw.trajectory.feasible.x__yaw_along_tangent__mutmut_9":
        "equivalent in practice: differs only at exact float equality, which these values do "
        "not reach: a horizontal tangent part of exactly 1e-12 squared",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_100":
        "equivalent: no division here is by zero (blends have kappa_max > 0; the others divide "
        "by the 1.0 the np.where puts in)",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_103":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_117":
        "equivalent: the replaced value is masked out by the surrounding np.where (it only "
        "avoids a division by zero)",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_140":
        "equivalent: the replaced value is masked out by the surrounding np.where (it only "
        "avoids a division by zero)",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_157":
        "equivalent: the replaced value is masked out by the surrounding np.where (it only "
        "avoids a division by zero)",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_165":
        "not killed (open): the blend cap set a hair (1e-9 relative) above instead of below the "
        "analytic limit; a sample would have to fall on the blend's exact middle for the yaw "
        "rate or acceleration to exceed the limit",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_188":
        "equivalent: stop_idx[1:-1] of one or two stops is empty",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_192":
        "equivalent: stop_idx[1:-1] of one or two stops is empty",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_211":
        "equivalent in practice: differs only at exact float equality, which these values do "
        "not reach: a turn of exactly 1e-6 rad",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_212":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_228":
        "killed in effect (timeout)",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_263":
        "not killed (open): the crawl bound (100x the nominal time plus 10 min) beyond which a "
        "path is refused; the refusal is tested, the exact bound is not",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_265":
        "not killed (open): the crawl bound (100x the nominal time plus 10 min) beyond which a "
        "path is refused; the refusal is tested, the exact bound is not",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_266":
        "not killed (open): the crawl bound (100x the nominal time plus 10 min) beyond which a "
        "path is refused; the refusal is tested, the exact bound is not",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_267":
        "not killed (open): the crawl bound (100x the nominal time plus 10 min) beyond which a "
        "path is refused; the refusal is tested, the exact bound is not",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_268":
        "equivalent: the wording of the refusal (string content; its field and fix are in the "
        "message either way)",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_273":
        "equivalent in practice: differs only at exact float equality, which these values do "
        "not reach: a profile duration that is an exact multiple of the sample period",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_280":
        "equivalent: arange of an int divided by the float rate is float64 either way",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_282":
        "equivalent: arange of an int divided by the float rate is float64 either way",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_300":
        "equivalent: the jerk's middle term 3 s' s'' kappa n is always zero: speed changes "
        "happen on lines only (kappa = 0) and blends are flown at constant speed (s'' = 0)",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_305":
        "equivalent: the jerk's middle term 3 s' s'' kappa n is always zero: speed changes "
        "happen on lines only (kappa = 0) and blends are flown at constant speed (s'' = 0)",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_327":
        "equivalent: the extra rows these select are not in a stop with a turn (turn_at), so "
        "the loop passes over them",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_328":
        "equivalent: the extra rows these select are not in a stop with a turn (turn_at), so "
        "the loop passes over them",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_329":
        "equivalent: the extra rows these select are not in a stop with a turn (turn_at), so "
        "the loop passes over them",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_330":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_339":
        "equivalent: rows are in time order and every selected row belongs to a stop with a "
        "turn, so the branch is never taken",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_346":
        "equivalent in practice: differs only at exact float equality, which these values do "
        "not reach: a sample exactly at the rest's start or end (a sum of S-curve phase times "
        "equal to n / rate to the last bit)",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_347":
        "equivalent in practice: differs only at exact float equality, which these values do "
        "not reach: a sample exactly at the rest's start or end (a sum of S-curve phase times "
        "equal to n / rate to the last bit)",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_378":
        "gone: the block (yaw before the rest) was dead code, since a stop's zone holds only "
        "its rest, and is removed",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_379":
        "gone: the block (yaw before the rest) was dead code, since a stop's zone holds only "
        "its rest, and is removed",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_380":
        "gone: the block (yaw before the rest) was dead code, since a stop's zone holds only "
        "its rest, and is removed",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_381":
        "gone: the block (yaw before the rest) was dead code, since a stop's zone holds only "
        "its rest, and is removed",
    "bambi_fw.trajectory.feasible.x_generate_feasible__mutmut_70":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_1":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_106":
        "equivalent: v = 0 reads u[-1] for the start vertex; its kind (mutmut_64) is then set "
        "but the blend pass skips v = 0, and with the blend pass over v = 0 (mutmut_106) its "
        "kind is still the initial stop; the start is added as a stop explicitly either way",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_166":
        "equivalent: the start stop has zero length and shares s0 with the first line, which "
        "the lookup picks from s = 0 on, so its p0, theta and end are never read",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_169":
        "equivalent: the start stop has zero length and shares s0 with the first line, which "
        "the lookup picks from s = 0 on, so its p0, theta and end are never read",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_170":
        "equivalent: the start stop has zero length and shares s0 with the first line, which "
        "the lookup picks from s = 0 on, so its p0, theta and end are never read",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_172":
        "equivalent: the loop breaks at the last vertex (v == nv - 1) before the extra "
        "iterations",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_191":
        "not killed (open): keeping a two-blend segment's 1e-17 m of rounding dust as a line of "
        "that length; the profile then plans over a zone of 1e-17 m, which no test output "
        "resolves",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_192":
        "equivalent in practice: differs only at exact float equality, which these values do "
        "not reach: a line rest of exactly 1e-9 of its segment",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_193":
        "equivalent in practice: the dust threshold for two blends sharing a segment (1e-17 m "
        "left over) is 1e-9 * length or 1e-9 / length, both far above the dust and far below "
        "any line a profile could brake on",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_210":
        "equivalent: theta is read only for blends (k1, kappa_max are zeroed elsewhere)",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_234":
        "equivalent: theta is read only for blends (k1, kappa_max are zeroed elsewhere)",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_26":
        "equivalent in practice: differs only at exact float equality, which these values do "
        "not reach: a dot product of two unit directions equal to 1 - 1e-14 to the last bit",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_281":
        "equivalent: theta is read only for blends (k1, kappa_max are zeroed elsewhere)",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_282":
        "equivalent: end is read only for blends (_blend_end_xy); a stop's end is never read",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_283":
        "equivalent: end is read only for blends (_blend_end_xy); a stop's end is never read",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_294":
        "equivalent: no division here is by exact zero with a non-zero numerator (a zero-length "
        "piece has theta 0: 0/0, an invalid operation, which stays ignored)",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_295":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_296":
        "equivalent: no division here is by exact zero with a non-zero numerator (a zero-length "
        "piece has theta 0: 0/0, an invalid operation, which stays ignored)",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_297":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_305":
        "equivalent: k1 and kappa_max are then zeroed for every piece that is not a blend, and "
        "blends have a positive length",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_312":
        "equivalent: k1 and kappa_max are then zeroed for every piece that is not a blend, and "
        "blends have a positive length",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_320":
        "equivalent: k1 and kappa_max are then zeroed for every piece that is not a blend, and "
        "blends have a positive length",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_321":
        "not killed (open): blends shorter than 1 m lose their curvature cap (kappa_max 0); the "
        "tests' short blends are flown slowly enough for their own lines that the limits still "
        "hold",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_325":
        "equivalent: k1 and kappa_max are then zeroed for every piece that is not a blend, and "
        "blends have a positive length",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_328":
        "equivalent: a list of Python ints becomes int64 by default",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_330":
        "equivalent: k1 and kappa_max of lines and stops are read only where the piece is a "
        "blend (evaluate's blend branch, the blend caps)",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_57":
        "equivalent: kind_v is set for every interior vertex and never read for the end points "
        "(the start and final stops are added explicitly)",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_64":
        "equivalent: v = 0 reads u[-1] for the start vertex; its kind (mutmut_64) is then set "
        "but the blend pass skips v = 0, and with the blend pass over v = 0 (mutmut_106) its "
        "kind is still the initial stop; the start is added as a stop explicitly either way",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_72":
        "killed by "
        "test_trajectory_feasible_turns.py::test_a_path_that_doubles_back_on_itself_stops_and_turns_round "
        "(the mutant applied to the file: acos of -1.0000000000000002 raises)",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_73":
        "equivalent: vertices whose dot product is at least 1 - 1e-14 are merged as collinear, "
        "so an interior vertex's dot product never reaches 1 and the upper clip never acts",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_84":
        "killed by "
        "test_trajectory_feasible_turns.py::test_a_path_that_doubles_back_on_itself_stops_and_turns_round "
        "(the mutant applied to the file: acos of -1.0000000000000002 raises)",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_85":
        "equivalent: vertices whose dot product is at least 1 - 1e-14 are merged as collinear, "
        "so an interior vertex's dot product never reaches 1 and the upper clip never acts",
    "bambi_fw.trajectory.geometry.x_build_pieces__mutmut_99":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.geometry.xǁPiecesǁevaluate__mutmut_11":
        "equivalent: the values are float64 already (NumPy's default for these floats), so the "
        "dtype argument changes nothing (arc lengths from the profile)",
    "bambi_fw.trajectory.geometry.xǁPiecesǁevaluate__mutmut_25":
        "equivalent: a redundant bound: s >= 0 = s0 of the first two pieces (the start stop and "
        "the first line share it), so the looked-up index is at least 1",
    "bambi_fw.trajectory.geometry.xǁPiecesǁevaluate__mutmut_26":
        "equivalent: a redundant bound: searchsorted - 1 never exceeds the last index",
    "bambi_fw.trajectory.geometry.xǁPiecesǁevaluate__mutmut_3":
        "equivalent: a redundant bound: below 0 the lookup picks the start and sigma clips to "
        "0, giving the start point as the clipped s does",
    "bambi_fw.trajectory.geometry.xǁPiecesǁevaluate__mutmut_30":
        "equivalent: a redundant bound: s >= 0 = s0 of the first two pieces (the start stop and "
        "the first line share it), so the looked-up index is at least 1",
    "bambi_fw.trajectory.geometry.xǁPiecesǁevaluate__mutmut_31":
        "equivalent: a redundant bound: searchsorted - 1 never exceeds the last index",
    "bambi_fw.trajectory.geometry.xǁPiecesǁevaluate__mutmut_32":
        "equivalent: a redundant bound: at the path's end the last line (instead of the final "
        "stop) gives the same end point and tangent",
    "bambi_fw.trajectory.geometry.xǁPiecesǁevaluate__mutmut_35":
        "equivalent: the pinned pieces come from the profile's int64 zone column, which asarray "
        "keeps as int64",
    "bambi_fw.trajectory.geometry.xǁPiecesǁevaluate__mutmut_37":
        "equivalent: the pinned pieces come from the profile's int64 zone column, which asarray "
        "keeps as int64",
    "bambi_fw.trajectory.geometry.xǁPiecesǁevaluate__mutmut_4":
        "equivalent: a redundant bound: beyond the end the lookup picks the final stop, whose "
        "zero length clips sigma to 0, giving the end point as the clipped s does",
    "bambi_fw.trajectory.geometry.xǁPiecesǁevaluate__mutmut_64":
        "equivalent in practice: at exactly half the blend both halves give the same point, "
        "tangent and curvature; only the curvature's derivative changes sign there (its kink), "
        "at a sample that lands on the middle to the last bit",
    "bambi_fw.trajectory.geometry.xǁPiecesǁevaluate__mutmut_9":
        "equivalent: the values are float64 already (NumPy's default for these floats), so the "
        "dtype argument changes nothing (arc lengths from the profile)",
    "bambi_fw.trajectory.profile.x__best__mutmut_10":
        "not killed (open): the bisection's lower end without one neighbour's speed; no test "
        "path has a zone where that neighbour is the slowest and the zone too short to reach "
        "the other's speed",
    "bambi_fw.trajectory.profile.x__best__mutmut_11":
        "not killed (open): the bisection's lower end without one neighbour's speed; no test "
        "path has a zone where that neighbour is the slowest and the zone too short to reach "
        "the other's speed",
    "bambi_fw.trajectory.profile.x__best__mutmut_12":
        "not killed (open): the early return for a zone with no room (host <= 0) or no headroom "
        "over its neighbours; no test path tells it from the bisection that runs instead",
    "bambi_fw.trajectory.profile.x__best__mutmut_13":
        "not killed (open): the early return for a zone with no room (host <= 0) or no headroom "
        "over its neighbours; no test path tells it from the bisection that runs instead",
    "bambi_fw.trajectory.profile.x__best__mutmut_14":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.profile.x__best__mutmut_15":
        "not killed (open): the early return for a zone with no room (host <= 0) or no headroom "
        "over its neighbours; no test path tells it from the bisection that runs instead",
    "bambi_fw.trajectory.profile.x__best__mutmut_26":
        "equivalent in practice: differs only at exact float equality, which these values do "
        "not reach: a needed distance equal to the zone's length to the last bit",
    "bambi_fw.trajectory.profile.x__best__mutmut_29":
        "equivalent: 61 bisection steps instead of 60 move the result by less than 2^-60 of the "
        "interval",
    "bambi_fw.trajectory.profile.x__best__mutmut_31":
        "killed in effect (timeout)",
    "bambi_fw.trajectory.profile.x__best__mutmut_44":
        "equivalent in practice: differs only at exact float equality, which these values do "
        "not reach: a needed distance equal to the zone's length to the last bit",
    "bambi_fw.trajectory.profile.x__best__mutmut_9":
        "equivalent: if both neighbours are at or above the cap, lo >= cap returns the cap as "
        "lo = cap does; otherwise lo is the slower neighbour either way",
    "bambi_fw.trajectory.profile.x__need__mutmut_17":
        "equivalent: at equal speeds the S-curve distance is 0",
    "bambi_fw.trajectory.profile.x__need__mutmut_5":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.profile.x__need__mutmut_6":
        "equivalent: at equal speeds the S-curve distance is 0",
    "bambi_fw.trajectory.profile.x__need__mutmut_7":
        "not killed (open): the acceleration distance replaces (instead of adding to) the "
        "distance needed before; with an end speed of 0 at stops this differs only in zones "
        "that both accelerate and brake and are short for it",
    "bambi_fw.trajectory.profile.x__scurve_phases__mutmut_13":
        "equivalent: at dv = 0 the phases have zero duration, which the profile skips",
    "bambi_fw.trajectory.profile.x__scurve_phases__mutmut_15":
        "equivalent: at dv = a^2/j the trapezoid has a constant phase of zero duration",
    "bambi_fw.trajectory.profile.x__scurve_phases__mutmut_28":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.profile.x__scurve_phases__mutmut_7":
        "equivalent: at dv = 0 the sign is not used (no phases)",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_105":
        "equivalent in practice: the guard of an invariant (a zone of positive length never "
        "gets zero speed: plateau_speeds gives every line a positive speed); it is never raised",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_109":
        "equivalent in practice: the guard of an invariant (a zone of positive length never "
        "gets zero speed: plateau_speeds gives every line a positive speed); it is never raised",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_110":
        "equivalent in practice: the guard of an invariant (a zone of positive length never "
        "gets zero speed: plateau_speeds gives every line a positive speed); it is never raised",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_111":
        "equivalent in practice: the guard of an invariant (a zone of positive length never "
        "gets zero speed: plateau_speeds gives every line a positive speed); it is never raised",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_112":
        "equivalent in practice: a positive-length zone has a positive speed (see mutmut_105), "
        "and a plateau of no length gives a row of no duration, which the lookup passes over",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_113":
        "equivalent in practice: a positive-length zone has a positive speed (see mutmut_105), "
        "and a plateau of no length gives a row of no duration, which the lookup passes over",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_115":
        "equivalent in practice: a positive-length zone has a positive speed (see mutmut_105), "
        "and a plateau of no length gives a row of no duration, which the lookup passes over",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_124":
        "equivalent: at equal speeds the speed change is 0, and an S-curve of no change has no "
        "distance and no rows",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_142":
        "equivalent: dwell times are positive only at stops, where the planned speed is 0; the "
        "mutated conditions add only rows of no duration elsewhere, which the lookup passes "
        "over",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_143":
        "equivalent: dwell times are positive only at stops, where the planned speed is 0; the "
        "mutated conditions add only rows of no duration elsewhere, which the lookup passes "
        "over",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_146":
        "equivalent: dwell times are positive only at stops, where the planned speed is 0; the "
        "mutated conditions add only rows of no duration elsewhere, which the lookup passes "
        "over",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_148":
        "equivalent: dwell times are positive only at stops, where the planned speed is 0; the "
        "mutated conditions add only rows of no duration elsewhere, which the lookup passes "
        "over",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_149":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_159":
        "equivalent in practice: the fallback row of a profile with no motion at all; every "
        "checked path has two distinct points and so at least one line of positive length",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_160":
        "equivalent in practice: the fallback row of a profile with no motion at all; every "
        "checked path has two distinct points and so at least one line of positive length",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_161":
        "equivalent in practice: the fallback row of a profile with no motion at all; every "
        "checked path has two distinct points and so at least one line of positive length",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_162":
        "equivalent in practice: the fallback row of a profile with no motion at all; every "
        "checked path has two distinct points and so at least one line of positive length",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_163":
        "equivalent in practice: the fallback row of a profile with no motion at all; every "
        "checked path has two distinct points and so at least one line of positive length",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_164":
        "equivalent in practice: the fallback row of a profile with no motion at all; every "
        "checked path has two distinct points and so at least one line of positive length",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_165":
        "equivalent in practice: the fallback row of a profile with no motion at all; every "
        "checked path has two distinct points and so at least one line of positive length",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_166":
        "equivalent in practice: the fallback row of a profile with no motion at all; every "
        "checked path has two distinct points and so at least one line of positive length",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_167":
        "equivalent in practice: the fallback row of a profile with no motion at all; every "
        "checked path has two distinct points and so at least one line of positive length",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_170":
        "equivalent: the rows mix floats and the int zone, which asarray makes float64 anyway",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_172":
        "equivalent: the rows mix floats and the int zone, which asarray makes float64 anyway",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_193":
        "equivalent: a float zone column is turned back into int64 where it is used "
        "(Pieces.evaluate's asarray, int() of a row)",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_45":
        "equivalent: the neighbour speeds at the ends belong to the start and final stops, "
        "whose planned speed is 0 (w[-1] for k = 0, and the end stop's 0 for the last zone) and "
        "whose zero length needs no phase",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_49":
        "equivalent: the neighbour speeds at the ends belong to the start and final stops, "
        "whose planned speed is 0 (w[-1] for k = 0, and the end stop's 0 for the last zone) and "
        "whose zero length needs no phase",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_50":
        "equivalent: the neighbour speeds at the ends belong to the start and final stops, "
        "whose planned speed is 0 (w[-1] for k = 0, and the end stop's 0 for the last zone) and "
        "whose zero length needs no phase",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_51":
        "equivalent: the neighbour speeds at the ends belong to the start and final stops, "
        "whose planned speed is 0 (w[-1] for k = 0, and the end stop's 0 for the last zone) and "
        "whose zero length needs no phase",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_59":
        "equivalent: the neighbour speeds at the ends belong to the start and final stops, "
        "whose planned speed is 0 (w[-1] for k = 0, and the end stop's 0 for the last zone) and "
        "whose zero length needs no phase",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_61":
        "equivalent: the neighbour speeds at the ends belong to the start and final stops, "
        "whose planned speed is 0 (w[-1] for k = 0, and the end stop's 0 for the last zone) and "
        "whose zero length needs no phase",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_7":
        "equivalent: a zero-duration row is kept, and the lookup (searchsorted right) passes "
        "over it to the row with the same start",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_70":
        "equivalent: at equal speeds the speed change is 0, and an S-curve of no change has no "
        "distance and no rows",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_9":
        "not killed (open): stops adding a zone's phases at its first zero-duration phase; in "
        "the tests' profiles a zero-duration phase is always a zone's last",
    "bambi_fw.trajectory.profile.x_build_profile__mutmut_99":
        "equivalent: at equal speeds the speed change is 0, and an S-curve of no change has no "
        "distance and no rows",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_1":
        "equivalent: the sweeps converge in far fewer than 1,000",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_10":
        "equivalent: the neighbours at the ends are the start and final stops (planned speed 0, "
        "zero length)",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_14":
        "equivalent: the neighbours at the ends are the start and final stops (planned speed 0, "
        "zero length)",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_15":
        "equivalent: the neighbours at the ends are the start and final stops (planned speed 0, "
        "zero length)",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_16":
        "equivalent: the neighbours at the ends are the start and final stops (planned speed 0, "
        "zero length)",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_23":
        "equivalent: the neighbours at the ends are the start and final stops (planned speed 0, "
        "zero length)",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_25":
        "equivalent: the neighbours at the ends are the start and final stops (planned speed 0, "
        "zero length)",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_28":
        "equivalent: the sweeps then run max_sweeps times (as mutmut_60); the speeds stay at "
        "the fixed point reached earlier",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_33":
        "equivalent: the speeds only ever decrease, each to the best its neighbours allow, and "
        "the sweeps repeat until none changes; a backward sweep that is skipped, shortened or "
        "reordered only costs more sweeps to the same (greatest) fixed point",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_34":
        "equivalent: the speeds only ever decrease, each to the best its neighbours allow, and "
        "the sweeps repeat until none changes; a backward sweep that is skipped, shortened or "
        "reordered only costs more sweeps to the same (greatest) fixed point",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_35":
        "equivalent: the speeds only ever decrease, each to the best its neighbours allow, and "
        "the sweeps repeat until none changes; a backward sweep that is skipped, shortened or "
        "reordered only costs more sweeps to the same (greatest) fixed point",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_37":
        "equivalent: the speeds only ever decrease, each to the best its neighbours allow, and "
        "the sweeps repeat until none changes; a backward sweep that is skipped, shortened or "
        "reordered only costs more sweeps to the same (greatest) fixed point",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_38":
        "equivalent: the speeds only ever decrease, each to the best its neighbours allow, and "
        "the sweeps repeat until none changes; a backward sweep that is skipped, shortened or "
        "reordered only costs more sweeps to the same (greatest) fixed point",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_39":
        "equivalent: the speeds only ever decrease, each to the best its neighbours allow, and "
        "the sweeps repeat until none changes; a backward sweep that is skipped, shortened or "
        "reordered only costs more sweeps to the same (greatest) fixed point",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_40":
        "equivalent: the speeds only ever decrease, each to the best its neighbours allow, and "
        "the sweeps repeat until none changes; a backward sweep that is skipped, shortened or "
        "reordered only costs more sweeps to the same (greatest) fixed point",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_41":
        "equivalent: the speeds only ever decrease, each to the best its neighbours allow, and "
        "the sweeps repeat until none changes; a backward sweep that is skipped, shortened or "
        "reordered only costs more sweeps to the same (greatest) fixed point",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_53":
        "equivalent: assigning an equal value changes nothing and adds 0 to the change",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_60":
        "equivalent: the change then never falls below 1e-9, so the sweeps run max_sweeps "
        "times; the speeds stay at the fixed point reached earlier (a cost, not a result)",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_62":
        "equivalent in practice: differs only at exact float equality, which these values do "
        "not reach: a largest change of exactly 1e-9",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_63":
        "not killed (open): stopping the sweeps once no speed changes by 1 m/s; on the tests' "
        "paths the first forward and backward sweep already reach the fixed point",
    "bambi_fw.trajectory.profile.x_plateau_speeds__mutmut_8":
        "equivalent: the values are float64 already (NumPy's default for these floats), so the "
        "dtype argument changes nothing (the caps)",
    "bambi_fw.trajectory.profile.x_scurve_time_s__mutmut_3":
        "equivalent: at dv = 0 both branches give 0",
    "bambi_fw.trajectory.profile.x_scurve_time_s__mutmut_5":
        "not killed (open): a no-change S-curve reported as 1 s; no test asks for the time of a "
        "zero speed change",
    "bambi_fw.trajectory.profile.x_scurve_time_s__mutmut_6":
        "equivalent: at dv = a^2/j the trapezoid and the triangle of acceleration are the same "
        "profile",
    "bambi_fw.trajectory.profile.xǁProfileǁevaluate__mutmut_11":
        "equivalent: the values are float64 already (NumPy's default for these floats), so the "
        "dtype argument changes nothing (sample times from arange / rate)",
    "bambi_fw.trajectory.profile.xǁProfileǁevaluate__mutmut_15":
        "equivalent: a redundant bound: sample times start at 0 = the first row's start, so the "
        "time, the row index and the time into the row are never negative",
    "bambi_fw.trajectory.profile.xǁProfileǁevaluate__mutmut_16":
        "equivalent: a redundant bound: searchsorted - 1 never exceeds the last row",
    "bambi_fw.trajectory.profile.xǁProfileǁevaluate__mutmut_26":
        "equivalent in practice: at a sample exactly on a row boundary the previous row's end "
        "and the next row's start have the same s, speed and acceleration (the profile is "
        "continuous there); only the piecewise-constant jerk differs, at a sample landing on "
        "the boundary to the last bit",
    "bambi_fw.trajectory.profile.xǁProfileǁevaluate__mutmut_29":
        "equivalent: a redundant bound: searchsorted - 1 never exceeds the last row",
    "bambi_fw.trajectory.profile.xǁProfileǁevaluate__mutmut_3":
        "equivalent: a redundant bound: sample times start at 0 = the first row's start, so the "
        "time, the row index and the time into the row are never negative",
    "bambi_fw.trajectory.profile.xǁProfileǁevaluate__mutmut_33":
        "equivalent: a redundant bound: sample times start at 0 = the first row's start, so the "
        "time, the row index and the time into the row are never negative",
    "bambi_fw.trajectory.profile.xǁProfileǁevaluate__mutmut_34":
        "equivalent: a redundant bound: the time into the row is clipped to the row's duration "
        "as well (mutmut_4), and rows are chosen so that the time is before the next row's "
        "start (mutmut_34)",
    "bambi_fw.trajectory.profile.xǁProfileǁevaluate__mutmut_4":
        "equivalent: a redundant bound: the time into the row is clipped to the row's duration "
        "as well (mutmut_4), and rows are chosen so that the time is before the next row's "
        "start (mutmut_34)",
    "bambi_fw.trajectory.profile.xǁProfileǁevaluate__mutmut_9":
        "equivalent: the values are float64 already (NumPy's default for these floats), so the "
        "dtype argument changes nothing (sample times from arange / rate)",
    "bambi_fw.trajectory.thesis.x_generate_thesis__mutmut_25":
        "equivalent: arange of an int divided by the float rate is float64 either way",
    "bambi_fw.trajectory.thesis.x_generate_thesis__mutmut_27":
        "equivalent: arange of an int divided by the float rate is float64 either way",
    "bambi_fw.trajectory.thesis.x_generate_thesis__mutmut_39":
        "equivalent: this branch has two samples, where index +1 is index -1",
    "bambi_fw.trajectory.thesis.x_generate_thesis__mutmut_42":
        "equivalent: t[0] is 0",
    "bambi_fw.trajectory.thesis.x_generate_thesis__mutmut_43":
        "equivalent: this branch has two samples, where index +1 is index -1",
    "bambi_fw.trajectory.thesis.x_generate_thesis__mutmut_58":
        "equivalent: axis=0 is CubicSpline's default",
    "bambi_fw.trajectory.thesis.x_generate_thesis__mutmut_76":
        "equivalent: every t lies within the spline's knots, where extrapolation is not used",
    "bambi_fw.trajectory.thesis.x_generate_thesis__mutmut_79":
        "equivalent: every t lies within the spline's knots, where extrapolation is not used",
    "bambi_fw.trajectory.thesis.x_generate_thesis__mutmut_81":
        "equivalent: every t lies within the spline's knots, where extrapolation is not used",
    "bambi_fw.trajectory.thesis.x_sample_constant_speed__mutmut_18":
        "equivalent: d and reached_end are assigned in the inner loop before they are read",
    "bambi_fw.trajectory.thesis.x_sample_constant_speed__mutmut_19":
        "equivalent: d and reached_end are assigned in the inner loop before they are read",
    "bambi_fw.trajectory.thesis.x_sample_constant_speed__mutmut_20":
        "equivalent: d and reached_end are assigned in the inner loop before they are read",
    "bambi_fw.trajectory.thesis.x_sample_constant_speed__mutmut_23":
        "killed in effect (timeout): j = 1 never reaches the end",
    "bambi_fw.trajectory.thesis.x_sample_constant_speed__mutmut_42":
        "equivalent in practice: differs only at exact float equality, which these values do "
        "not reach: a residual plus chord equal to the spacing to the last bit",
    "bambi_fw.trajectory.thesis.x_sample_constant_speed__mutmut_5":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.thesis.x_sample_constant_speed__mutmut_60":
        "equivalent: k only multiplies float spacings (k * step, (k - 1.0) * dz), which promote "
        "to float64",
    "bambi_fw.trajectory.thesis.x_sample_constant_speed__mutmut_63":
        "equivalent: k only multiplies float spacings (k * step, (k - 1.0) * dz), which promote "
        "to float64",
    "bambi_fw.trajectory.thesis.x_sample_constant_speed__mutmut_81":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.thesis.x_sample_constant_speed__mutmut_88":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.types.x__max_norm__mutmut_10":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.types.x__max_norm__mutmut_2":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.types.x_check_path__mutmut_19":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.types.x_check_path__mutmut_28":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.types.x_check_path__mutmut_3":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.types.x_check_path__mutmut_30":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.types.x_check_path__mutmut_37":
        "equivalent in practice: differs only at exact float equality, which these values do "
        "not reach: two points exactly 1e-9 m apart",
    "bambi_fw.trajectory.types.x_check_path__mutmut_5":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.types.x_yaw_from_velocity__mutmut_36":
        "equivalent: when nothing moves, first is not used (the yaw is zero and the rate "
        "masked)",
    "bambi_fw.trajectory.types.x_yaw_from_velocity__mutmut_40":
        "equivalent: when nothing moves, first is not used (the yaw is zero and the rate "
        "masked)",
    "bambi_fw.trajectory.types.x_yaw_from_velocity__mutmut_49":
        "equivalent: at the first moving index both give that index",
    "bambi_fw.trajectory.types.x_yaw_from_velocity__mutmut_52":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.types.x_yaw_from_velocity__mutmut_54":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.types.x_yaw_from_velocity__mutmut_72":
        "equivalent: the replaced value is masked out by the surrounding np.where (it only "
        "avoids a division by zero)",
    "bambi_fw.trajectory.types.xǁTrajectoryǁ__post_init____mutmut_14":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
    "bambi_fw.trajectory.types.xǁTrajectoryǁ__post_init____mutmut_8":
        "killed by the re-run (mutmut, by name, in a fresh copy) against this round's "
        "trajectory tests",
}
