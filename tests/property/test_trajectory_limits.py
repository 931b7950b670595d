"""Hypothesis: the feasible generator never exceeds v/a/j on random paths; Algorithm 2.1 spacing."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bambi_fw.trajectory import generate_feasible, sample_constant_speed

PROFILE = settings(
    max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
RATE = 50.0


@st.composite
def paths(draw: st.DrawFn) -> np.ndarray:
    n = draw(st.integers(2, 7))
    horiz = st.floats(-60.0, 60.0, allow_nan=False)
    down = st.floats(-30.0, -2.0, allow_nan=False)
    pts = [[draw(horiz), draw(horiz), draw(down)] for _ in range(n)]
    p = np.asarray(pts, dtype=float)
    # Keep at least two distinct points.
    if np.all(np.linalg.norm(p - p[0], axis=1) < 1e-3):
        p[-1, 0] += 5.0
    return p


@PROFILE
@given(
    path=paths(),
    v=st.floats(0.5, 8.0),
    a=st.floats(0.3, 5.0),
    j=st.floats(0.3, 10.0),
    stop_angle=st.floats(20.0, 180.0),
)
def test_feasible_never_exceeds_limits(path: np.ndarray, v: float, a: float, j: float, stop_angle: float) -> None:
    traj = generate_feasible(path, v, a, j, RATE, stop_angle_deg=stop_angle)
    tol = 1e-9
    # Reported maxima (analytic fields) stay within the limits ...
    assert traj.max_speed_m_s <= v * (1 + tol)
    assert traj.max_acc_m_s2 <= a * (1 + tol)
    assert traj.max_jerk_m_s3 <= j * (1 + tol)
    # ... and so do finite differences of the samples, which do not trust those fields.
    dt = 1.0 / RATE
    fv = np.linalg.norm(np.diff(traj.pos_ned, axis=0), axis=1) / dt
    fa = np.linalg.norm(np.diff(traj.vel_ned, axis=0), axis=1) / dt
    fj = np.linalg.norm(np.diff(traj.acc_ned, axis=0), axis=1) / dt
    assert fv.max() <= v * (1 + 1e-6) + 1e-9
    assert fa.max() <= a * (1 + 1e-6) + 1e-9
    assert fj.max() <= j * (1 + 1e-6) + 1e-9
    # Rest to rest, from the first to the last point, nothing non-finite.
    assert np.all(np.isfinite(traj.pos_ned)) and np.all(np.isfinite(traj.yaw_rad))
    np.testing.assert_allclose(traj.pos_ned[0], path[0], atol=1e-9)
    np.testing.assert_allclose(traj.pos_ned[-1], path[-1], atol=1e-6)
    assert np.linalg.norm(traj.vel_ned[-1]) < 1e-9


@PROFILE
@given(path=paths(), spacing=st.floats(0.05, 3.0))
def test_thesis_samples_are_never_farther_apart_than_the_spacing(path: np.ndarray, spacing: float) -> None:
    out = sample_constant_speed(path, spacing)
    step = np.hypot(*np.diff(out[:, :2], axis=0).T)
    # Within a chord the step is the spacing; across chords the triangle inequality keeps it below.
    assert step.max() <= spacing * (1 + 1e-9)
    np.testing.assert_allclose(out[0], path[0])
    np.testing.assert_allclose(out[-1], path[-1])
    # Samples never outnumber the horizontal length / spacing (+ the two end points).
    length_2d = float(np.sum(np.hypot(*np.diff(path[:, :2], axis=0).T)))
    assert len(out) <= length_2d / spacing + 2 + 1e-6
