"""The fixed smoke set that ``make test`` runs: the four mutants an audit found surviving the
whole suite (P1, P2, F1, F2) and representative mutants of every operator in every module
that ``make mutate`` covers. Each names the few tests that must kill it, so the whole set
costs a few minutes; each must be killed (``tests/mutation/test_smoke_mutants.py``).

A mutant is a textual change of one spot: ``old`` must occur exactly once in ``path``.
"""

from __future__ import annotations

from dataclasses import dataclass

U = "tests/unit/"
CONV = U + "test_avoidance_conventions.py"
FRAME = U + "test_frame.py"
COMP = U + "test_companion_state_machines.py"
COV = U + "test_coverage.py"


@dataclass(frozen=True)
class SmokeMutant:
    ident: str
    path: str
    old: str
    new: str
    tests: tuple[str, ...]
    why: str  #: what it breaks

    @property
    def is_c(self) -> bool:
        return self.path.endswith(".c")


SMOKE: tuple[SmokeMutant, ...] = (
    # -- the four survivors of the audit -----------------------------------------------------
    SmokeMutant("P1", "bambi_fw/coverage/planner.py", "coverage = float(covered.intersection(target).area / target.area)",
                "coverage = 1.0", (COV,), "the planner reports full coverage whatever it flies"),
    SmokeMutant("P2", "bambi_fw/coverage/planner.py",
                "frames = frame_polygons(captures, capture_heading, camera.footprint_length_m, camera.swath_width_m)",
                "frames = frame_polygons(captures, capture_heading, camera.footprint_length_m, camera.swath_width_m * 2.5)",
                (COV,), "coverage counted with swaths 2.5x too wide"),
    SmokeMutant("F1", "native/src/bf_frame.c", "bf_avoidance_thrust(ctx->av, now_us, vel, rec->thrust_ne)",
                "bf_avoidance_thrust(ctx->av, now_us, 0, rec->thrust_ne)", (FRAME,),
                "the frame path never passes the velocity to thrust"),
    SmokeMutant("F2", "native/src/bf_frame.c", "&rec->obstacle, cy->yaw_rad, now_us)",
                "&rec->obstacle, 0.0f, now_us)", (FRAME,), "the frame path ingests at yaw 0"),
    # -- C core ------------------------------------------------------------------------------
    SmokeMutant("C-approach-const", "native/src/bf_avoidance.c", "closing * closing / (2.0f * d)",
                "closing * closing / (3.0f * d)", (CONV + "::test_approach_term_of_eq_3_9_by_hand",),
                "eq. 3.9 with 3 d instead of 2 d"),
    SmokeMutant("C-approach-cmp", "native/src/bf_avoidance.c", "if (!(closing > 0.0f)) {",
                "if (!(closing <= 0.0f)) {", (CONV + "::test_approach_term_of_eq_3_9_by_hand",),
                "the approach term for a receding vehicle instead of a closing one"),
    SmokeMutant("C-approach-drop", "native/src/bf_avoidance.c",
                "vel_ned[0] * av->dir_ned[0] + vel_ned[1] * av->dir_ned[1];",
                "vel_ned[0] * av->dir_ned[0];", (CONV + "::test_approach_term_of_eq_3_9_by_hand",),
                "closing speed without its east component"),
    SmokeMutant("C-range-cmp", "native/src/bf_obstacle.c", "r.lo = lo <= hi ? lo : 0xFFFFFFFFu;",
                "r.lo = lo > hi ? lo : 0xFFFFFFFFu;", (CONV,), "every reading invalid"),
    SmokeMutant("C-lpf-const", "native/src/bf_lpf.c", "lpf->a2 = (1.0f - k + ohm * ohm) / den;",
                "lpf->a2 = (2.0f - k + ohm * ohm) / den;",
                (CONV + "::test_filter_starts_at_first_sample_and_matches_scipy_butterworth",),
                "wrong Butterworth coefficient"),
    SmokeMutant("C-saturate-cmp", "native/src/bf_saturate.c", "return lim_tilt < lim_thr ? lim_tilt : lim_thr;",
                "return lim_tilt >= lim_thr ? lim_tilt : lim_thr;", (FRAME, U + "test_avoidance_braking.py"),
                "the looser of the two saturation limits"),
    SmokeMutant("C-saturate-null", "native/src/bf_saturate.c", "if (avoid_ne == 0 || out_ned == 0) {",
                "if (avoid_ne == 1 || out_ned == 0) {",
                (CONV + "::test_saturate_refuses_null_outputs_and_inputs",), "a NULL avoidance thrust is read"),
    SmokeMutant("C-atan2-abs", "native/src/bf_math.c", "const float ay = y < 0.0f ? -y : y;",
                "const float ay = y >= 0.0f ? -y : y;", (U + "test_math.py",), "atan2 with -|y| for |y|"),
    SmokeMutant("C-atan-const", "native/src/bf_math.c", "x = (t - 1.0f) / (t + 1.0f);",
                "x = (t - 1.0f) / (t + 2.0f);", (U + "test_math.py",),
                "atan wrong above tan(pi/8) (bearings only)"),
    SmokeMutant("C-brake-swap", "native/src/bf_brake.c",
                "bf_brake_cycle_init(p, e_clear, tau_s, &c);\n    float a[",
                "bf_brake_cycle_init(p, tau_s, e_clear, &c);\n    float a[",
                (U + "test_avoidance_braking.py",), "scan age and sensor-range margin swapped"),
    SmokeMutant("C-hold-countdown", "native/src/bf_brake.c",
                "const float held = h->e_m[j] - (c_closing > 0.0f ? c_closing : 0.0f) * age_s;",
                "const float held = h->e_m[j];", (U + "test_avoidance_hold.py",),
                "a held reading not counted down by the closing speed"),
    SmokeMutant("C-math-nan", "native/src/bf_math.c", "return 0.0f; /* NaN: every ordered comparison is false */",
                "return 1.0f; /* NaN: every ordered comparison is false */",
                (U + "test_math.py::test_sincos_of_nan_is_that_of_zero",), "a NaN angle maps to 1 rad, not 0"),
    SmokeMutant("C-obstacle-hi", "native/src/bf_obstacle.c", "dmax : BF_OBSTACLE_UNUSED - 1u;",
                "dmax : BF_OBSTACLE_UNUSED - 2u;",
                (CONV + "::test_a_reading_of_65534_cm_counts_when_max_distance_is_65535",),
                "the largest valid reading (65534 cm) dropped"),
    # -- Python: avoidance wrapper and frames ------------------------------------------------
    SmokeMutant("Py-params-filter", "bambi_fw/avoidance/params.py",
                "cfg.filter_cutoff_hz = self.filter_cutoff_hz", "cfg.filter_cutoff_hz = 0.0",
                (CONV + "::test_filter_starts_at_first_sample_and_matches_scipy_butterworth",),
                "the filter setting never reaches C"),
    SmokeMutant("Py-module-vel", "bambi_fw/avoidance/module.py",
                "            vel = ffi.from_buffer(\"float[]\", v)\n", "            vel = ffi.NULL\n",
                (CONV + "::test_approach_term_of_eq_3_9_by_hand",), "Avoidance.thrust drops the velocity"),
    SmokeMutant("Py-batch-vel", "bambi_fw/avoidance/module.py",
                'vel = None if vel_ned is None else real_array("vel_ned", vel_ned, (n, 3), InputError)',
                "vel = None", (CONV + "::test_batch_with_setpoints_and_velocities_equals_the_cycles_one_by_one",),
                "batch drops the velocities"),
    SmokeMutant("Py-report-wire", "bambi_fw/avoidance/module.py",
                "            self.avoidance_thrust_ne[0],\n            self.avoidance_thrust_ne[1],",
                "            self.avoidance_thrust_ne[1],\n            self.avoidance_thrust_ne[0],",
                (CONV + "::test_report_goes_on_the_wire_field_by_field",),
                "north and east swapped in COLLISION_AVOIDANCE_STATUS"),
    SmokeMutant("Py-frames-yaw", "bambi_fw/mavlink/frames.py", "self._cycle.yaw_rad = yaw",
                "self._cycle.yaw_rad = 0.0", (FRAME,), "FrameParser.feed ignores yaw_rad"),
    SmokeMutant("Py-frames-vel", "bambi_fw/mavlink/frames.py", "self._cycle.steps |= STEP_VELOCITY",
                "self._cycle.steps &= ~STEP_VELOCITY", (FRAME,), "FrameParser.feed ignores vel_ned"),
    # -- coverage, trajectory, campaign bookkeeping -------------------------------------------
    SmokeMutant("Py-camera-overlap", "bambi_fw/coverage/camera.py",
                "return self.swath_width_m * (1.0 - self.overlap)",
                "return self.swath_width_m * (1.0 + self.overlap)", (COV,), "lanes farther apart than a swath"),
    SmokeMutant("Py-planner-margin", "bambi_fw/coverage/planner.py",
                "nofly_parts = ([excl.buffer(obstacle_margin_m)] if not excl.is_empty else []) + discs",
                "nofly_parts = ([excl] if not excl.is_empty else []) + discs", (COV,),
                "no clearance kept around no-fly areas"),
    SmokeMutant("Py-feasible-vmax", "bambi_fw/trajectory/feasible.py",
                "cap = np.where(kind == KIND_STOP, 0.0, v_max)", "cap = np.where(kind == KIND_STOP, 0.0, 2 * v_max)",
                (U + "test_trajectory_feasible.py",), "lines flown above v_max"),
    SmokeMutant("Py-shards-first", "bambi_fw/campaign/shards.py",
                "seen.setdefault((str(rec[\"profile\"]), int(rec[\"index\"])), rec)",
                "seen[(str(rec[\"profile\"]), int(rec[\"index\"]))] = rec",
                (U + "test_campaign_space.py::test_shards_round_trip_exactly_and_first_record_wins",),
                "a re-run encounter overwrites the first record"),
    # -- companion ----------------------------------------------------------------------------
    SmokeMutant("Py-trigger-param1", "bambi_fw/companion/trigger.py", "if p1 not in (0.0, 1.0):",
                "if p1 not in (0.0, 1.0, 2.0):", (COMP,), "param1 = 2 accepted"),
    SmokeMutant("Py-mc-busy", "bambi_fw/companion/mission_controller.py",
                "if self.state is not McState.READY or self.link.state.home is None:",
                "if self.link.state.home is None:", (COMP,), "a start while busy restarts the mission"),
    SmokeMutant("Py-mc-arm-tries", "bambi_fw/companion/mission_controller.py",
                "if self._arm_tries >= self.cfg.max_arming_tries:", "if self._arm_tries > self.cfg.max_arming_tries:",
                (COMP,), "one arming try too many"),
    SmokeMutant("Py-mc-abort-takeoff", "bambi_fw/companion/mission_controller.py",
                "            self._cmd = self.link.set_mode(pm.LAND)\n            self._go(McState.LANDING, \"aborted\")",
                "            self._cmd = self.link.set_mode(pm.RTL)\n            self._go(McState.LANDING, \"aborted\")",
                (COMP,), "an aborted take-off returns instead of landing"),
    SmokeMutant("Py-fc-send-acc", "bambi_fw/companion/flight_controller.py",
                "tr.pos_ned[k], tr.vel_ned[k], tr.acc_ff_ned[k],", "tr.pos_ned[k], tr.vel_ned[k], tr.acc_ned[k],",
                (COMP + "::test_flight_controller_streams_the_trajectory_row_by_row_with_px4_masks",),
                "the setpoint carries the acceleration, not its feed-forward"),
    SmokeMutant("Py-fc-hover-yaw", "bambi_fw/companion/flight_controller.py", "self._hover_yaw = st.yaw_rad",
                "self._hover_yaw = 0.0",
                (COMP + "::test_hover_after_an_offboard_loss_holds_where_and_how_the_vehicle_was",),
                "the hover turns to north"),
    SmokeMutant("Py-fc-offboard-tries", "bambi_fw/companion/flight_controller.py",
                "    def _request_offboard(self) -> None:\n        if self._tries >= self.cfg.max_offboard_tries:",
                "    def _request_offboard(self) -> None:\n        if self._tries > self.cfg.max_offboard_tries:",
                (COMP,), "one OFFBOARD request too many"),
)
