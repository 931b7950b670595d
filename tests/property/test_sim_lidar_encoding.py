"""Invariants of the lidar's OBSTACLE_DISTANCE encoding for any sensor layout and any scan."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from bambi_fw.sim import LidarParams
from bambi_fw.sim._simcore import ffi, lib


@st.composite
def scans(draw):
    n = draw(st.integers(1, 72))
    rmin = round(draw(st.floats(0.0, 2.0)), 2)  # whole centimetres, as a sensor spec gives them
    rmax = draw(st.floats(rmin + 0.5, 40.0))
    step = draw(st.floats(0.5, 360.0 / n)) * draw(st.sampled_from([-1.0, 1.0]))
    conv = draw(st.sampled_from(["original", "spec"]))
    lid = LidarParams(n_rays=n, range_min_m=rmin, range_max_m=rmax, step_frd_rad=math.radians(step),
                      first_bearing_frd_rad=draw(st.floats(-math.pi, math.pi)), convention=conv)
    ranges = draw(st.lists(st.floats(0.0, rmax), min_size=n, max_size=n))
    hits = draw(st.lists(st.booleans(), min_size=n, max_size=n))
    return lid, np.array(ranges), np.array(hits, dtype=np.int32)


@settings(max_examples=300, deadline=None)
@given(scans())
def test_encoding_invariants(scan) -> None:
    lid, ranges, hits = scan
    c = lid.to_c(ffi, 1000)
    msg = ffi.new("bf_obstacle_msg_t *")
    rbuf = ffi.new("double[]", list(ranges))
    hbuf = ffi.new("int32_t[]", list(hits))
    assert lib.bf_sim_lidar_encode(c, rbuf, hbuf, 5, msg) == 0
    d = np.array(list(msg.distances_cm))
    n = lid.n_rays
    assert (d[n:] == 65535).all()  # unused tail
    mx = msg.max_distance_cm
    if lid.convention.value == "original":
        assert (d[:n] <= mx).all()
        # no hit, or a hit nearer than range_min (Gazebo's ray starts there), reads range_max
        blind = (hits == 0) | (ranges < lid.range_min_m)
        assert (d[:n][blind] == mx).all()
        assert msg.frame == 0 and msg.increment_f_deg == 0.0
        # mavros truncated the float32 LaserScan increment (deg) into a uint8
        # (wrapping modulo 256 for the > 255 deg steps a single-ray layout allows)
        inc = int(abs(float(np.float32(lid.step_frd_rad))) * 57.29577951308232) % 256
        assert msg.increment_deg == inc
        status = lib.bf_obstacle_check(msg, lib.BF_PROFILE_THESIS2018)
        if inc == 0:
            # a sub-degree scan cannot be expressed in the 2018 encoding: the receiver rejects it
            assert status == lib.BF_ERR_OBSTACLE_INCREMENT
            return
    else:
        assert (d[:n][hits == 0] == mx + 1).all()  # no obstacle
        seen = hits == 1
        assert (np.abs(d[:n][seen] - np.minimum(np.round(ranges[seen] * 100), mx)) <= 1).all()
        assert msg.frame == 12
        assert math.isclose(msg.increment_f_deg, math.degrees(lid.step_frd_rad), rel_tol=1e-6)
        status = lib.bf_obstacle_check(msg, lib.BF_PROFILE_SPEC)
    assert status == 0  # the module accepts what the sensor sends
