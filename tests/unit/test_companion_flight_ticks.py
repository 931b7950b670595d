"""FlightController tick by tick on a fake vehicle clock (the module docstring is the spec).

* lag_m(): the along-track part of (setpoint - position) where the trajectory moves faster
  than 0.3 m/s, else (or beyond max_offset_m) the 3-D distance;
* _fly(): the trajectory clock runs while lag <= max_lag_m, pauses beyond it (paused_s counts
  the paused time), resumes once within resume_lag_m, FAILED after max_pause_s in one pause;
  the last row sent -> REACHED_HOME, which keeps sending the last row;
* hovering: hover() holds position and yaw (position + yaw mask, v = a = 0) and waits for
  resume(); after an OFFBOARD loss OFFBOARD is re-requested every mode_change_timeout_s;
* status(): the counters and the trajectory length.

Every trajectory here is hand-made: 1 m/s north sampled at 4 Hz, so row k is at k/4 m, and
the clock steps 0.25 s, so every comparison is exact in binary floating point.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from bambi_fw.companion.flight_controller import FcConfig, FcState, FlightController
from bambi_fw.mavlink import px4_modes as pm
from bambi_fw.trajectory import Trajectory
from tests.unit.test_companion_state_machines import FakeLink

#: SET_POSITION_TARGET_LOCAL_NED type_mask (common.xml POSITION_TARGET_TYPEMASK): ignore
#: velocity (8|16|32), acceleration (64|128|256) and yaw rate (2048)
MASK_POS_YAW = 8 | 16 | 32 | 64 | 128 | 256 | 2048
MASK_PVA_YAW = 2048
DT = 0.25


def _traj(n: int = 41, speed: float = 1.0, rate_hz: float = 4.0) -> Trajectory:
    t = np.arange(n) / rate_hz
    z = np.zeros((n, 3))
    return Trajectory(t_s=t, pos_ned=np.column_stack([speed * t, np.zeros(n), np.full(n, -10.0)]),
                      vel_ned=np.tile([speed, 0.0, 0.0], (n, 1)), acc_ned=z, yaw_rad=np.full(n, 0.5),
                      yaw_rate_rad_s=np.zeros(n), rate_hz=rate_hz, jerk_ned=z, acc_ff_ned=z)


def _flying(cfg: FcConfig | None = None, traj: Trajectory | None = None) -> tuple[FlightController, FakeLink]:
    """A flight controller in FLYING at row 0 (t = 100 s), the vehicle on row 0."""
    link = FakeLink()
    st = link.state
    st.t_s, st.pos_ned, st.vel_ned, st.mode, st.yaw_rad = 100.0, np.array([0.0, 0.0, -10.0]), np.zeros(3), \
        pm.LOITER, 0.5
    fc = FlightController(link, cfg or FcConfig(first_points_s=DT, mode_change_timeout_s=1.0))  # type: ignore[arg-type]
    assert fc.start(traj or _traj())
    _step(fc, link)  # first points: OFFBOARD requested
    link.state.mode = pm.OFFBOARD
    _step(fc, link)  # in OFFBOARD: FLYING, row 0 sent
    assert fc.state is FcState.FLYING and fc.index == 0
    link.sent_setpoints.clear()
    return fc, link


def _step(fc: FlightController, link: FakeLink, n: int = 1) -> None:
    for _ in range(n):
        link.state.t_s += DT
        fc.tick()


def _offboard_requests(link: FakeLink) -> int:
    return sum(1 for m in link.modes_requested() if m == pm.OFFBOARD)


# ---- lag_m -------------------------------------------------------------------------------------------

@pytest.mark.parametrize("vel, offset, expected", [
    ((2.0, 0.0, 0.0), (-2.0, 1.5, 0.0), 2.0),     # 2 m behind, 1.5 m aside: only the 2 m count
    ((2.0, 0.0, 0.0), (0.0, 4.0, 0.0), 0.0),      # beside the setpoint: no lag
    ((2.0, 0.0, 0.0), (1.5, 0.0, 0.0), -1.5),     # ahead: negative
    ((0.0, -3.0, 0.0), (0.0, 2.5, 0.5), 2.5),     # moving west, vehicle east of the setpoint: behind
    ((0.6, 0.8, 0.0), (-3.0, -4.0, 0.0), 5.0),    # diagonal, 5 m behind along track
    ((1.0, 0.0, 0.0), (0.0, 2.0, 0.0), 0.0),      # 1 m/s moves (> 0.3 m/s)
    ((0.3, 0.0, 0.0), (0.0, 2.0, 0.0), 0.0),      # 0.3 m/s still moves
    ((0.2, 0.0, 0.0), (0.0, 2.0, 0.0), 2.0),      # slower: the 3-D distance
    ((0.0, 0.0, 0.0), (1.0, -2.0, 2.0), 3.0),     # at rest: the 3-D distance
    ((2.0, 0.0, 0.0), (0.0, 10.0, 0.0), 0.0),     # 10 m aside is within max_offset_m
    ((2.0, 0.0, 0.0), (0.0, 12.0, 0.0), 12.0),    # beyond: all of it is lag
    ((2.0, 0.0, 0.0), (3.0, 0.0, 12.0), 12.369316876852982),  # beyond, even ahead: sqrt(153)
])
def test_lag_is_along_track_where_the_trajectory_moves(vel: Any, offset: Any, expected: float) -> None:
    link = FakeLink()
    n = 5
    z = np.zeros((n, 3))
    pos = np.tile([10.0, 20.0, -10.0], (n, 1))
    traj = Trajectory(t_s=np.arange(n) / 4.0, pos_ned=pos, vel_ned=np.tile(vel, (n, 1)), acc_ned=z,
                      yaw_rad=np.zeros(n), yaw_rate_rad_s=np.zeros(n), rate_hz=4.0, jerk_ned=z, acc_ff_ned=z)
    fc = FlightController(link, FcConfig(max_offset_m=10.0))  # type: ignore[arg-type]
    fc.traj, fc.index = traj, 2
    # offset = position - setpoint
    link.state.pos_ned = pos[2] + np.array(offset, float)
    assert fc.lag_m() == pytest.approx(expected, abs=1e-12)


# ---- _fly: the trajectory clock ------------------------------------------------------------------------

def test_perfect_tracking_sends_one_row_per_step_to_reached_home() -> None:
    fc, link = _flying()
    rows = []
    for _ in range(60):
        _step(fc, link)
        mask, pos, vel, acc, yaw = link.sent_setpoints[-1]
        rows.append(int(round(pos[0] * 4)))
        link.state.pos_ned = np.asarray(pos, float).copy()
        if fc.state is FcState.REACHED_HOME:
            break
    # 4 Hz rows, 0.25 s steps: rows 1, 2, ..., 40, and REACHED_HOME with the last one
    assert rows == list(range(1, 41))
    assert fc.state is FcState.REACHED_HOME and fc.index == 40
    assert all(sp[0] == MASK_PVA_YAW for sp in link.sent_setpoints)
    # REACHED_HOME keeps the last row
    link.sent_setpoints.clear()
    _step(fc, link, 3)
    assert [sp[1][0] for sp in link.sent_setpoints] == [10.0] * 3
    assert fc.status()["sent"] == 40 + 1 + 3  # row 0 on entering FLYING, 40 rows, 3 at home


def test_the_clock_pauses_beyond_max_lag_and_counts_the_paused_time() -> None:
    # GIVEN a vehicle that stays at row 0
    fc, link = _flying(FcConfig(first_points_s=DT, mode_change_timeout_s=1.0, max_lag_m=3.0, resume_lag_m=1.0,
                                max_pause_s=600.0))
    # WHEN time runs on THEN the setpoint runs ahead to 3 m (lag 3.0 is not beyond 3.0), one
    # step more (3.25 m), and there it stays
    _step(fc, link, 12)
    assert fc.index == 12 and fc.paused_s == 0.0
    _step(fc, link)
    assert fc.index == 13 and fc.paused_s == 0.0
    _step(fc, link, 8)
    assert fc.index == 13 and fc.paused_s == 8 * DT
    assert all(sp[1][0] == 3.25 for sp in link.sent_setpoints[-8:])
    assert fc.state is FcState.FLYING


def test_a_pause_is_held_until_within_resume_lag() -> None:
    fc, link = _flying(FcConfig(first_points_s=DT, mode_change_timeout_s=1.0, max_lag_m=3.0, resume_lag_m=1.0,
                                max_pause_s=600.0))
    _step(fc, link, 14)
    assert fc.index == 13 and fc.paused_s == DT
    # 1.25 m behind: still paused (the hysteresis) ...
    link.state.pos_ned = np.array([2.0, 0.0, -10.0])
    _step(fc, link, 2)
    assert fc.index == 13 and fc.paused_s == 3 * DT
    # ... 1.0 m behind: resumes
    link.state.pos_ned = np.array([2.25, 0.0, -10.0])
    _step(fc, link)
    assert fc.index == 14 and fc.paused_s == 3 * DT
    # then flies on with a lag between resume_lag_m and max_lag_m
    for _ in range(6):
        link.state.pos_ned = np.array([fc.index / 4.0 - 2.0, 0.0, -10.0])
        _step(fc, link)
    assert fc.index == 20 and fc.paused_s == 3 * DT


def test_a_lag_below_max_lag_never_pauses() -> None:
    fc, link = _flying()
    for _ in range(20):
        link.state.pos_ned = np.array([fc.index / 4.0 - 2.5, 0.0, -10.0])  # 2.5 m behind
        _step(fc, link)
    assert fc.index == 20 and fc.paused_s == 0.0


def test_a_pause_longer_than_max_pause_fails() -> None:
    fc, link = _flying(FcConfig(first_points_s=DT, mode_change_timeout_s=1.0, max_lag_m=3.0, resume_lag_m=1.0,
                                max_pause_s=2.0))
    _step(fc, link, 14)  # paused from the 14th step on
    t_pause = link.state.t_s
    assert fc.paused_s == DT
    _step(fc, link, 8)  # 2.0 s in the pause: not longer than max_pause_s
    assert link.state.t_s - t_pause == 2.0 and fc.state is FcState.FLYING
    _step(fc, link)
    assert fc.state is FcState.FAILED
    assert fc.events[-1][1] == "FAILED"
    n = len(link.sent_setpoints)
    _step(fc, link, 3)
    assert len(link.sent_setpoints) == n  # nothing sent once FAILED


def test_a_second_pause_is_timed_from_its_own_start() -> None:
    fc, link = _flying(FcConfig(first_points_s=DT, mode_change_timeout_s=1.0, max_lag_m=3.0, resume_lag_m=1.0,
                                max_pause_s=2.0))
    _step(fc, link, 14)   # paused (1 step)
    _step(fc, link, 6)    # 1.75 s into the pause
    link.state.pos_ned = np.array([3.0, 0.0, -10.0])
    _step(fc, link)       # resumed
    assert fc.paused_s == 7 * DT and fc.state is FcState.FLYING
    # stuck again: the setpoint runs 3 m ahead, then a new pause starts
    while fc.paused_s == 7 * DT:
        _step(fc, link)
    t_pause = link.state.t_s
    _step(fc, link, 8)
    assert link.state.t_s - t_pause == 2.0 and fc.state is FcState.FLYING
    _step(fc, link)
    assert fc.state is FcState.FAILED


# ---- hovering --------------------------------------------------------------------------------------------

def test_hover_holds_position_and_yaw_with_zero_velocity_and_acceleration() -> None:
    fc, link = _flying()
    _step(fc, link, 4)
    link.state.pos_ned, link.state.yaw_rad = np.array([1.0, -2.0, -9.5]), -0.25
    fc.hover()
    assert fc.state is FcState.HOVERING
    link.sent_setpoints.clear()
    _step(fc, link, 12)
    assert len(link.sent_setpoints) == 12
    for mask, pos, vel, acc, yaw in link.sent_setpoints:
        assert mask == MASK_POS_YAW
        np.testing.assert_array_equal(pos, [1.0, -2.0, -9.5])
        assert tuple(vel) == (0, 0, 0) and tuple(acc) == (0, 0, 0)
        assert yaw == -0.25
    # hover() waits for resume(): no flying on, no OFFBOARD request although in OFFBOARD
    assert fc.state is FcState.HOVERING and _offboard_requests(link) == 1 and fc.offboard_requests == 1
    index = fc.index
    fc.resume()
    assert fc.state is FcState.FLYING
    _step(fc, link)
    assert fc.index >= index


@pytest.mark.parametrize("state", [FcState.READY, FcState.PUBLISHING_FIRST_POINTS])
def test_hover_before_flying_does_nothing(state: FcState) -> None:
    link = FakeLink()
    link.state.pos_ned = np.zeros(3)
    fc = FlightController(link, FcConfig())  # type: ignore[arg-type]
    if state is FcState.PUBLISHING_FIRST_POINTS:
        fc.start(_traj())
    fc.hover()
    assert fc.state is state


def test_hover_at_home_holds_there() -> None:
    fc, link = _flying()
    fc.state = FcState.REACHED_HOME
    fc.hover()
    assert fc.state is FcState.HOVERING


def test_resume_needs_hovering_and_offboard() -> None:
    fc, link = _flying()
    fc.hover()
    link.state.mode = pm.LOITER
    fc.resume()
    assert fc.state is FcState.HOVERING
    link.state.mode = pm.OFFBOARD
    fc.resume()
    assert fc.state is FcState.FLYING
    assert fc.events[-1][1] == "FLYING"
    # resume() in another state changes nothing
    fc.state = FcState.REACHED_HOME
    fc.resume()
    assert fc.state is FcState.REACHED_HOME


def test_after_an_offboard_loss_offboard_is_asked_for_every_mode_change_timeout() -> None:
    fc, link = _flying(FcConfig(first_points_s=DT, mode_change_timeout_s=1.0, max_offboard_tries=3))
    assert fc.offboard_requests == 1 == _offboard_requests(link)
    link.state.mode = pm.LOITER
    _step(fc, link)  # the loss: HOVERING
    assert fc.state is FcState.HOVERING and fc.offboard_losses == 1
    _step(fc, link, 3)  # 0.75 s
    assert _offboard_requests(link) == 1
    _step(fc, link)  # 1.0 s
    assert _offboard_requests(link) == 2 and fc.offboard_requests == 2
    _step(fc, link, 3)
    assert _offboard_requests(link) == 2
    _step(fc, link)  # 2.0 s
    assert _offboard_requests(link) == 3 and fc.offboard_requests == 3
    # the hover setpoints meanwhile: where the vehicle was, at rest
    for mask, pos, vel, acc, yaw in link.sent_setpoints:
        assert mask == MASK_POS_YAW and tuple(vel) == (0, 0, 0) and tuple(acc) == (0, 0, 0)
        np.testing.assert_array_equal(pos, [0.0, 0.0, -10.0])
    link.state.mode = pm.OFFBOARD
    _step(fc, link)
    assert fc.state is FcState.FLYING


def test_offboard_requests_count_one_per_request() -> None:
    link = FakeLink()
    link.state.pos_ned, link.state.mode = np.zeros(3), pm.LOITER
    fc = FlightController(link, FcConfig(first_points_s=DT, mode_change_timeout_s=DT, max_offboard_tries=4))  # type: ignore[arg-type]
    fc.start(_traj())
    _step(fc, link, 20)
    assert fc.state is FcState.FAILED
    assert fc.offboard_requests == 4 == _offboard_requests(link)
    assert fc.status()["offboard_requests"] == 4


# ---- status -------------------------------------------------------------------------------------------------

def test_status_before_and_during_a_flight() -> None:
    link = FakeLink()
    fc = FlightController(link, FcConfig())  # type: ignore[arg-type]
    assert fc.status() == {"state": "READY", "index": 0, "n": 0, "sent": 0, "offboard_losses": 0,
                           "offboard_requests": 0, "paused_s": 0.0}
    fc, link = _flying(traj=_traj(n=17))
    _step(fc, link, 3)
    s = fc.status()
    assert (s["state"], s["n"], s["index"], s["sent"], s["offboard_requests"]) == ("FLYING", 17, 3, 4, 1)


def test_a_long_step_near_the_end_sends_the_last_row_and_reaches_home() -> None:
    fc, link = _flying()
    for _ in range(38):
        _step(fc, link)
        link.state.pos_ned = np.asarray(link.sent_setpoints[-1][1], float).copy()
    assert fc.index == 38 and fc.state is FcState.FLYING
    # WHEN one autopilot step of 1 s comes (4 rows, 2 more than are left)
    link.state.t_s += 1.0
    fc.tick()
    # THEN the last row (40 = 10 m) is sent and the flight is home
    assert fc.index == 40 and fc.state is FcState.REACHED_HOME
    assert link.sent_setpoints[-1][1][0] == 10.0


def _second_flight_short_of_its_start(fc: FlightController, link: FakeLink) -> FlightController:
    """Start a flight on ``fc`` 100 s later with the vehicle 1.5 m short of row 0 (between
    resume_lag and max_lag) and tick it into OFFBOARD."""
    link.state.t_s += 100.0
    link.state.mode = pm.LOITER
    assert fc.start(_traj())
    link.state.pos_ned = np.array([-1.5, 0.0, -10.0])
    _step(fc, link)
    link.state.mode = pm.OFFBOARD
    _step(fc, link, 2)
    return fc


def test_a_flight_stopped_in_a_pause_leaves_no_pause_to_the_next_flight() -> None:
    cfg = FcConfig(first_points_s=DT, mode_change_timeout_s=1.0, max_pause_s=2.0)
    fc, link = _flying(cfg)
    _step(fc, link, 14)  # the vehicle stays on row 0: lag beyond max_lag, paused
    assert fc._paused_now
    fc.stop()  # the mission is aborted mid-pause
    reused = _second_flight_short_of_its_start(fc, link)
    # the same start on a fresh controller: the reference
    fresh_link = FakeLink()
    fresh_link.state.t_s, fresh_link.state.vel_ned, fresh_link.state.yaw_rad = link.state.t_s - 3 * DT, np.zeros(3), 0.5
    fresh = _second_flight_short_of_its_start(FlightController(fresh_link, cfg), fresh_link)  # type: ignore[arg-type]
    assert fresh.state is FcState.FLYING
    assert reused.state is FcState.FLYING and not reused._paused_now
    assert reused.index == fresh.index


def test_a_hover_after_stop_has_no_trajectory_to_send() -> None:
    """stop() drops the trajectory: a hover asked for afterwards (the mission controller's
    hold) sends nothing and raises nothing; status reports no samples."""
    fc, link = _flying()
    fc.stop()
    assert fc.traj is None and fc.status()["n"] == 0
    fc.hover()
    n = len(link.sent_setpoints)
    _step(fc, link, 3)
    assert len(link.sent_setpoints) == n


def test_the_start_setpoint_streams_first_points_s_before_offboard_is_asked_whatever_the_clock() -> None:
    # GIVEN a flight controller started at autopilot time 100 s (not 0)
    link = FakeLink()
    link.state.t_s, link.state.pos_ned, link.state.mode = 100.0, np.array([0.0, 0.0, -10.0]), pm.LOITER
    fc = FlightController(link, FcConfig(first_points_s=1.0, mode_change_timeout_s=1.0))  # type: ignore[arg-type]
    fc.tick()
    assert fc.start(_traj())
    # THEN the start setpoint streams for first_points_s, and only then is OFFBOARD asked
    _step(fc, link, n=3)
    assert fc.state is FcState.PUBLISHING_FIRST_POINTS and _offboard_requests(link) == 0
    assert len(link.sent_setpoints) == 3
    _step(fc, link)
    assert fc.state is FcState.WAITING_FOR_MODE_CHANGE and _offboard_requests(link) == 1


def test_every_offboard_loss_is_counted() -> None:
    fc, link = _flying()
    for k in (1, 2, 3):
        link.state.mode = pm.LOITER
        _step(fc, link)
        assert fc.offboard_losses == k and fc.state is FcState.HOVERING
        link.state.mode = pm.OFFBOARD
        _step(fc, link)
        assert fc.state is FcState.FLYING
    assert fc.status()["offboard_losses"] == 3
