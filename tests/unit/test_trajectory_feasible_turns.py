"""generate_feasible's corners, against hand-derived numbers and the trajectory's own calculus.

- A stop (a corner turning by at least ``stop_angle_deg``): the vehicle brakes onto the vertex,
  rests there while its yaw turns from the incoming to the outgoing leg by a smoothstep
  psi_in + d (3x^2 - 2x^3), x = (t - t0) / T, over T = 1.5 |d| / yaw_rate_max (peak rate at
  the limit), then leaves. Checked: the dwell's length (the profile is longer by exactly T
  than with a constant yaw), the peak rate, the rate integrating to the yaw, the direction.
- A vertical leg has no heading: its corners become stops, and the yaw turns at rest on the
  far one from the heading held through the climb (it used to jump there by the whole turn).
- A blend is sized for v_max: L = 1.01 max(2 theta v^2 / a, sqrt(4 v^3 theta sqrt(1 + theta^2) / j));
  the path leaves the incoming line a tangent length T_b before the vertex, with
  T_b sin(theta) = int_0^L sin(phi(s)) ds (the clothoid pair's lateral extent, integrated
  here). In "travel" yaw mode its speed is also capped at yaw_rate_max / kappa_max.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from bambi_fw.trajectory import generate_feasible
from bambi_fw.trajectory.errors import TrajectoryInputError

F = 50.0
V, A, J = 4.0, 2.0, 4.0


def _ned(*pts: tuple[float, float, float]) -> np.ndarray:
    return np.array(pts, dtype=float)


NORTH_THEN_EAST = _ned((0, 0, -10), (20, 0, -10), (20, 20, -10))
NORTH_THEN_WEST = _ned((0, 0, -10), (20, 0, -10), (20, -20, -10))


def _at_rest_on(tr, p: np.ndarray) -> np.ndarray:  # type: ignore[no-untyped-def]
    return (np.linalg.norm(tr.pos_ned - p, axis=1) < 1e-9) & (np.linalg.norm(tr.vel_ned, axis=1) == 0.0)


@pytest.mark.parametrize("path, d", [(NORTH_THEN_EAST, math.pi / 2), (NORTH_THEN_WEST, -math.pi / 2)])
@pytest.mark.parametrize("rate_max", [math.radians(60.0), 0.5])
def test_at_a_stop_the_yaw_turns_at_rest_by_a_smoothstep_at_the_rate_limit(path: np.ndarray, d: float,
                                                                          rate_max: float) -> None:
    tr = generate_feasible(path, V, A, J, stop_angle_deg=60.0, yaw_rate_max_rad_s=rate_max)
    const = generate_feasible(path, V, A, J, stop_angle_deg=60.0, yaw_mode="constant")
    dwell = 1.5 * abs(d) / rate_max
    assert tr.info["profile_duration_s"] - const.info["profile_duration_s"] == pytest.approx(dwell, abs=1e-9)
    assert tr.generator == "feasible" and tr.info["stops"] == 1
    rest = _at_rest_on(tr, path[1])
    t_rest = tr.t_s[rest]
    assert t_rest[-1] - t_rest[0] == pytest.approx(dwell, abs=1.0 / F + 1e-9)
    yaw = np.unwrap(tr.yaw_rad)
    rate = tr.yaw_rate_rad_s
    # facing the incoming leg until the rest, the outgoing one after it; all the turning at rest
    first, last = np.nonzero(rest)[0][[0, -1]]
    assert np.all(yaw[:first + 1] == 0.0) and yaw[last + 1:] == pytest.approx(np.full(len(yaw) - last - 1, d))
    assert abs(yaw[last] - d) < rate_max / F          # the turn ends within the last sample at rest
    assert np.all(rate[:first + 1] == 0.0) and np.all(rate[last + 1:] == 0.0)
    # the smoothstep: monotone towards d, its peak rate the limit, zero rate at both ends
    steps = np.diff(yaw[first:last + 1]) * np.sign(d)
    assert np.all(steps >= 0.0)
    assert np.max(np.abs(rate)) == pytest.approx(rate_max, rel=2e-3) and np.max(np.abs(rate)) <= rate_max * (1 + 1e-9)
    assert np.all(np.sign(rate[rate != 0.0]) == np.sign(d))
    # the rate is the yaw's derivative (trapezoids over 20 ms; the two samples astride each end
    # of the turn are off by a fraction of a sample's worth of the smoothstep's flat ends)
    assert np.diff(yaw) == pytest.approx((rate[1:] + rate[:-1]) / 2.0 / F, abs=2.5e-4)
    # and the yaw is the smoothstep itself; the turn starts when the vehicle comes to rest, at
    # most one sample before the first sample at rest (so within one sample's worth of turn)
    t0 = tr.t_s[first]
    inside = (tr.t_s > t0) & (tr.t_s < t0 + dwell)
    x = (tr.t_s[inside] - t0) / dwell
    assert yaw[inside] == pytest.approx(d * (3 * x**2 - 2 * x**3), abs=rate_max / F + 1e-6)


def test_two_stops_each_turn_in_turn() -> None:
    path = _ned((0, 0, -10), (20, 0, -10), (20, 20, -10), (0, 20, -10))   # north, east, south
    tr = generate_feasible(path, V, A, J, stop_angle_deg=60.0)
    assert tr.info["stops"] == 2
    yaw = np.unwrap(tr.yaw_rad)
    assert yaw[0] == 0.0 and yaw[-1] == pytest.approx(math.pi)
    for vertex, before, after in ((path[1], 0.0, math.pi / 2), (path[2], math.pi / 2, math.pi)):
        idx = np.nonzero(_at_rest_on(tr, vertex))[0]
        assert yaw[idx[0]] == pytest.approx(before, abs=math.radians(60.0) / F)
        assert yaw[idx[-1]] == pytest.approx(after, abs=math.radians(60.0) / F)


def test_a_vertical_leg_turns_the_yaw_at_rest_at_its_top_without_a_jump() -> None:
    # north 10 m, climb 5 m, east 10 m: 90 deg corners, blends by default (120 deg), but the
    # climb has no heading, so both corners are stops and the turn to east happens at the top
    path = _ned((0, 0, -10), (10, 0, -10), (10, 0, -15), (10, 10, -15))
    tr = generate_feasible(path, V, A, J)
    rate_max = math.radians(60.0)
    yaw = np.unwrap(tr.yaw_rad)
    assert np.max(np.abs(np.diff(yaw))) <= rate_max / F * (1 + 1e-6)
    assert np.diff(yaw) == pytest.approx((tr.yaw_rate_rad_s[1:] + tr.yaw_rate_rad_s[:-1]) / 2.0 / F, abs=2.5e-4)
    assert tr.info["stops"] == 2
    bottom, top = _at_rest_on(tr, path[1]), _at_rest_on(tr, path[2])
    assert np.all(yaw[bottom] == 0.0)                                 # no turn at the bottom
    assert abs(yaw[top][0]) < rate_max / F and yaw[top][-1] == pytest.approx(math.pi / 2, abs=rate_max / F)
    # with a constant yaw the corners stay blends (nothing to turn)
    const = generate_feasible(path, V, A, J, yaw_mode="constant")
    assert const.info["stops"] == 0 and const.info["blends"] == 2


def test_a_path_that_starts_with_a_climb_faces_its_first_heading_throughout_the_climb() -> None:
    path = _ned((0, 0, 0), (0, 0, -10), (10, 10, -10))
    tr = generate_feasible(path, V, A, J)
    assert tr.yaw_rad == pytest.approx(np.full(len(tr), math.pi / 4))
    assert np.all(tr.yaw_rate_rad_s == 0.0)


def _tangent_length(theta: float, L: float) -> float:
    k1 = 4.0 * theta / L**2

    def phi(s: float) -> float:
        return 0.5 * k1 * s * s if s <= L / 2 else theta - 0.5 * k1 * (L - s) ** 2

    return quad(lambda s: math.sin(phi(s)), 0.0, L, points=[L / 2])[0] / math.sin(theta)


@pytest.mark.parametrize("j_max, limited_by", [(4.0, "acc"), (0.5, "jerk")])
def test_a_blend_is_sized_to_be_flown_at_v_max(j_max: float, limited_by: str) -> None:
    theta = math.radians(60.0)
    by_acc = 2.0 * theta * V**2 / A
    by_jerk = math.sqrt(4.0 * V**3 * theta * math.sqrt(1.0 + theta**2) / j_max)
    assert (by_acc > by_jerk) == (limited_by == "acc")
    L = 1.01 * max(by_acc, by_jerk)
    t_b = _tangent_length(theta, L)
    leg = 60.0
    path = _ned((0, 0, -10), (leg, 0, -10), (leg + leg * math.cos(theta), leg * math.sin(theta), -10))
    tr = generate_feasible(path, V, A, j_max)
    assert tr.info["blends"] == 1 and tr.info["stops"] == 0
    # the blend is flown at v_max (within the caps' margin)
    speed = np.linalg.norm(tr.vel_ned, axis=1)
    mid = np.argmin(np.linalg.norm(tr.pos_ned - path[1], axis=1))
    assert speed[mid] == pytest.approx(V, rel=1e-6)
    # it leaves the incoming line (east exactly 0 on it) t_b before the vertex
    off = np.nonzero(tr.pos_ned[:, 1] > 0.0)[0][0]
    assert leg - tr.pos_ned[off, 0] == pytest.approx(t_b, abs=V / F + 1e-3)
    # and the lateral acceleration and jerk stay within the limits
    assert tr.max_acc_m_s2 <= A * (1 + 1e-6) and tr.max_jerk_m_s3 <= j_max * (1 + 1e-6)


def test_in_travel_mode_a_blend_is_slowed_to_the_yaw_rate_limit() -> None:
    theta = math.radians(60.0)
    L = 1.01 * 2.0 * theta * V**2 / A
    rate_max = 0.2
    v_yaw = rate_max / (2.0 * theta / L)                    # kappa_max = 2 theta / L
    assert v_yaw < V
    leg = 60.0
    path = _ned((0, 0, -10), (leg, 0, -10), (leg + leg * math.cos(theta), leg * math.sin(theta), -10))
    tr = generate_feasible(path, V, A, J, yaw_rate_max_rad_s=rate_max)
    mid = np.argmin(np.linalg.norm(tr.pos_ned - path[1], axis=1))
    assert np.linalg.norm(tr.vel_ned[mid]) == pytest.approx(v_yaw, rel=1e-6)
    assert np.max(np.abs(tr.yaw_rate_rad_s)) <= rate_max           # the cap sits a hair below
    const = generate_feasible(path, V, A, J, yaw_mode="constant", yaw_rate_max_rad_s=rate_max)
    mid = np.argmin(np.linalg.norm(const.pos_ned - path[1], axis=1))
    assert np.linalg.norm(const.vel_ned[mid]) == pytest.approx(V, rel=1e-6)


def test_jerk_is_the_derivative_of_the_acceleration_through_a_blend() -> None:
    theta = math.radians(60.0)
    path = _ned((0, 0, -10), (30, 0, -10), (30 + 30 * math.cos(theta), 30 * math.sin(theta), -10))
    tr = generate_feasible(path, V, A, J, rate_hz=500.0)
    dj = np.diff(tr.acc_ned, axis=0) * 500.0
    mean_jerk = (tr.jerk_ned[1:] + tr.jerk_ned[:-1]) / 2.0
    # away from the jumps of the piecewise-constant jerk: the bulk agrees to 1e-3 m/s^3
    err = np.linalg.norm(dj - mean_jerk, axis=1)
    assert np.quantile(err, 0.95) < 1e-3
    assert tr.max_jerk_m_s3 > 0.5 * J


def test_defaults() -> None:
    # a corner turning by 120.5 deg is a stop by default (120), one of 119.5 deg a blend
    for turn_deg, stops in ((120.5, 1), (119.5, 0)):
        th = math.radians(turn_deg)
        path = _ned((0, 0, -10), (20, 0, -10), (20 + 20 * math.cos(th), 20 * math.sin(th), -10))
        tr = generate_feasible(path, V, A, J)
        assert tr.info["stops"] == stops, turn_deg
    # no drag compensation and yaw 0 in constant mode unless asked
    tr = generate_feasible(NORTH_THEN_EAST, V, A, J, yaw_mode="constant")
    assert np.array_equal(tr.acc_ff_ned, tr.acc_ned) and tr.info["drag_coeff_per_s"] == 0.0
    assert np.all(tr.yaw_rad == 0.0) and np.all(tr.yaw_rate_rad_s == 0.0)
    assert tr.rate_hz == 50.0


@pytest.mark.parametrize("angle, ok", [(0.5, True), (180.0, True), (0.0, False), (180.5, False), (math.nan, False)])
def test_stop_angle_range(angle: float, ok: bool) -> None:
    if ok:
        assert len(generate_feasible(NORTH_THEN_EAST, V, A, J, stop_angle_deg=angle)) > 0
        return
    with pytest.raises(TrajectoryInputError, match="stop_angle_deg"):
        generate_feasible(NORTH_THEN_EAST, V, A, J, stop_angle_deg=angle)


@pytest.mark.parametrize("rate", [0.0, -1.0, math.inf])
def test_the_yaw_rate_limit_must_be_positive_and_is_named(rate: float) -> None:
    with pytest.raises(TrajectoryInputError, match="^yaw_rate_max_rad_s="):
        generate_feasible(NORTH_THEN_EAST, V, A, J, yaw_rate_max_rad_s=rate)


@pytest.mark.parametrize("turn_deg", [30.0, 45.0])
def test_small_turns_at_stops_are_turned_at_rest_too(turn_deg: float) -> None:
    # turns below one radian, with dwells below one second at 60 deg/s (30 deg: 0.75 s)
    th = math.radians(turn_deg)
    path = _ned((0, 0, -10), (20, 0, -10), (20 + 20 * math.cos(th), 20 * math.sin(th), -10))
    tr = generate_feasible(path, V, A, J, stop_angle_deg=turn_deg - 10.0)
    rate_max = math.radians(60.0)
    assert tr.info["stops"] == 1
    yaw = np.unwrap(tr.yaw_rad)
    assert np.max(np.abs(np.diff(yaw))) <= rate_max / F * (1 + 1e-6)
    assert yaw[-1] == pytest.approx(th)
    assert np.max(tr.yaw_rate_rad_s) == pytest.approx(rate_max, rel=5e-3)


def test_after_a_blend_and_a_climb_the_turn_starts_from_the_blends_outgoing_heading() -> None:
    # north, a 45 deg blend to north-east, a climb, then east: the turn at the top of the climb
    # goes from north-east (held through the climb), not from north (the blend's entry)
    path = _ned((0, 0, -10), (20, 0, -10), (40, 20, -10), (40, 20, -15), (40, 40, -15))
    tr = generate_feasible(path, V, A, J)
    yaw = np.unwrap(tr.yaw_rad)
    assert np.max(np.abs(np.diff(yaw))) <= math.radians(60.0) / F * (1 + 1e-6)
    top = _at_rest_on(tr, path[3])
    assert yaw[top][0] == pytest.approx(math.pi / 4, abs=math.radians(60.0) / F)
    assert yaw[-1] == pytest.approx(math.pi / 2)


def test_the_speed_never_exceeds_v_max_not_even_by_rounding() -> None:
    theta = math.radians(60.0)
    path = _ned((0, 0, -10), (60, 0, -10), (60 + 60 * math.cos(theta), 60 * math.sin(theta), -10))
    tr = generate_feasible(path, V, A, J)
    assert tr.max_speed_m_s <= V                       # caps sit a hair below the limits


def test_a_sharp_jerk_limited_blend_is_sized_by_its_jerk_term() -> None:
    # 100 deg: sqrt(1 + theta^2) = 2.01 (theta^3 would give 2.51): the blend length and so
    # the point where the path leaves the incoming line depend on it
    theta = math.radians(100.0)
    j_max = 0.5
    L = 1.01 * max(2.0 * theta * V**2 / A, math.sqrt(4.0 * V**3 * theta * math.sqrt(1.0 + theta**2) / j_max))
    assert L == pytest.approx(1.01 * math.sqrt(4.0 * V**3 * theta * math.sqrt(1.0 + theta**2) / j_max))
    leg = 80.0
    path = _ned((0, 0, -10), (leg, 0, -10), (leg + leg * math.cos(theta), leg * math.sin(theta), -10))
    tr = generate_feasible(path, V, A, j_max)
    assert tr.info["blends"] == 1
    off = np.nonzero(tr.pos_ned[:, 1] > 0.0)[0][0]
    assert leg - tr.pos_ned[off, 0] == pytest.approx(_tangent_length(theta, L), abs=V / F + 1e-3)


def test_a_corner_of_exactly_the_stop_angle_is_a_stop() -> None:
    # north then east: the dot product is exactly 0, acos gives exactly radians(90)
    tr = generate_feasible(NORTH_THEN_EAST, V, A, J, stop_angle_deg=90.0)
    assert tr.info["stops"] == 1 and tr.info["blends"] == 0


def test_generation_raises_no_numpy_warnings() -> None:
    import warnings

    path = _ned((0, 0, -10), (20, 0, -10), (20, 20, -10), (0, 20, -10), (0, 20, -15), (5, 25, -15))
    with warnings.catch_warnings():
        warnings.simplefilter("error")    # a masked-out division must not warn either
        for mode in ("travel", "constant"):
            generate_feasible(path, V, A, J, stop_angle_deg=100.0, yaw_mode=mode)  # type: ignore[arg-type]


def test_tiny_blends_keep_the_lateral_acceleration_within_the_limit() -> None:
    # legs of 1.5 m: blends far shorter than 1 m, curvature above 1/m
    path = _ned((0, 0, -10), (1.5, 0, -10), (1.5, 1.5, -10), (3, 1.5, -10))
    tr = generate_feasible(path, V, A, J)
    assert tr.info["blends"] == 2
    assert tr.max_acc_m_s2 <= A and tr.max_jerk_m_s3 <= J * (1 + 1e-6)


def test_a_path_that_doubles_back_on_itself_stops_and_turns_round() -> None:
    # out north-east and straight back: the unit directions' dot product rounds to
    # -1.0000000000000002, below acos's domain unless clipped
    path = _ned((0, 0, -10), (9, 9, -10), (0, 0, -10))
    tr = generate_feasible(path, V, A, J)
    assert tr.info["stops"] == 1
    assert tr.pos_ned[-1] == pytest.approx(path[-1]) and np.linalg.norm(tr.vel_ned[-1]) == 0.0
    assert abs(np.unwrap(tr.yaw_rad)[-1] - math.pi / 4) == pytest.approx(math.pi)
