"""The companion's state machines against a fake vehicle: abort, DENIED, TEMPORARILY_REJECTED
and the bounded retries (arming, OFFBOARD), GIVEN/WHEN/THEN, counted on what was sent.

The fake records every command, ACK and STATUSTEXT the controllers send and answers nothing
by itself: each test decides what the autopilot did, so each count is exact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pytest

from bambi_fw.companion.flight_controller import FcConfig, FcState, FlightController
from bambi_fw.companion.mission_controller import McConfig, McState, MissionController
from bambi_fw.companion.vehicle import Command, VehicleState
from bambi_fw.mavlink import px4_modes as pm
from bambi_fw.mavlink.dialect import dialect
from bambi_fw.trajectory import Trajectory

M = dialect()
HOME = (46.45, 11.49, 500.0)


@dataclass
class Trigger:
    """A 2720 COMMAND_LONG as pymavlink hands it over."""

    param1: float
    param2: float = 10.0
    param3: float = HOME[0]
    param4: float = HOME[1] + 0.0003
    param5: float = HOME[2] + 10.0
    param6: float = 10.0
    param7: float = 0.0
    command: int = int(M.MAV_CMD_BAMBI_START_STOP_MISSION)
    confirmation: int = 0  #: 0 for a first transmission, the retry count after
    src_system: int = 255

    def get_srcSystem(self) -> int:
        return self.src_system

    def get_srcComponent(self) -> int:
        return 190


@dataclass
class FakeLink:
    """The VehicleLink surface the controllers use; nothing is sent anywhere."""

    state: VehicleState = field(default_factory=VehicleState)
    inbox: list[Any] = field(default_factory=list)
    commands: list[Command] = field(default_factory=list)
    acks: list[tuple[int, int]] = field(default_factory=list)  #: (result, result_param2)
    texts: list[str] = field(default_factory=list)
    setpoints: int = 0
    heartbeat_custom_mode: int = 0
    acks_sent: int = 0
    upload_result: int | None = None
    uploads: list[Any] = field(default_factory=list)
    sent_setpoints: list[tuple[Any, ...]] = field(default_factory=list)  #: (mask, pos, vel, acc, yaw)
    acked: list[Any] = field(default_factory=list)  #: the message each COMMAND_ACK answers
    said: list[tuple[int, str]] = field(default_factory=list)  #: (severity, text) of each STATUSTEXT

    # -- what the controllers call --------------------------------------------------------
    def command(self, command: int, *params: float, tries: int = 3) -> Command:
        c = Command(int(command), tuple(float(p) for p in params), tries=tries)
        self.commands.append(c)
        return c

    def arm(self) -> Command:
        return self.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1.0, tries=1)

    def takeoff(self, alt_amsl_m: float) -> Command:
        return self.command(M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, math.nan, math.nan, math.nan, alt_amsl_m)

    def set_mode(self, mode: pm.Px4Mode) -> Command:
        return self.command(M.MAV_CMD_DO_SET_MODE, *pm.set_mode_params(mode))

    def upload_waypoints(self, wps: list[tuple[float, float, float]]) -> None:
        self.uploads.append(wps)

    def send_setpoint(self, *args: Any) -> None:
        self.setpoints += 1
        self.sent_setpoints.append(args)

    def statustext(self, severity: int, text: str) -> None:
        self.texts.append(text)
        self.said.append((int(severity), text))

    def ack(self, msg: Any, result: int, result_param2: int = 0) -> None:
        self.acks_sent += 1
        self.acks.append((int(result), int(result_param2)))
        self.acked.append(msg)

    def heartbeat_now(self) -> None:
        pass

    def drop_exchanges(self) -> None:
        self.commands.clear()

    # -- test side ------------------------------------------------------------------------
    def answer_last(self, result: int) -> Command:
        c = self.commands[-1]
        c.sent, c.result = max(c.sent, 1), int(result)
        return c

    def modes_requested(self) -> list[pm.Px4Mode]:
        # DO_SET_MODE: param2 = PX4 main mode, param3 = AUTO sub-mode (PX4's commander)
        return [pm.Px4Mode(pm.MainMode(int(c.params[1])), pm.AutoSubMode(int(c.params[2])))
                for c in self.commands if c.command == M.MAV_CMD_DO_SET_MODE]


def _on_ground(link: FakeLink) -> None:
    st = link.state
    st.heartbeat_wall = 0.0
    st.landed_state = 1  # MAV_LANDED_STATE_ON_GROUND
    st.lat_deg, st.lon_deg, st.alt_amsl_m, st.rel_alt_m = HOME[0], HOME[1], HOME[2], 0.0
    st.home = st.origin = HOME
    st.mode = pm.LOITER


def _ready(cfg: McConfig | None = None) -> tuple[MissionController, FakeLink]:
    link = FakeLink()
    _on_ground(link)
    mc = MissionController(link, cfg or McConfig())  # type: ignore[arg-type]
    mc.tick()
    assert mc.state is McState.READY
    return mc, link


def _send(mc: MissionController, link: FakeLink, trig: Trigger) -> tuple[int, int]:
    link.inbox.append(trig)
    n = len(link.acks)
    mc.tick()
    assert len(link.acks) == n + 1, "every trigger gets exactly one COMMAND_ACK"
    assert link.acked[-1] is trig, "the ACK answers this trigger (its sender and command)"
    return link.acks[-1]


def _step(mc: MissionController, link: FakeLink, dt: float = 0.02, n: int = 1) -> None:
    for _ in range(n):
        link.state.t_s = round(link.state.t_s + dt, 9)
        mc.tick()


# ---- the trigger's answers -----------------------------------------------------------------

@pytest.mark.parametrize("p1", [2.0, 0.5, -1.0, math.nan, math.inf])
def test_start_flag_other_than_0_or_1_is_denied_naming_param1(p1: float) -> None:
    # GIVEN a ready companion WHEN param1 is neither 0 (stop) nor 1 (start)
    mc, link = _ready()
    result, index = _send(mc, link, Trigger(p1))
    # THEN DENIED, result_param2 = 1, a STATUSTEXT naming "start", nothing started
    assert (result, index) == (M.MAV_RESULT_DENIED, 1)
    assert "start" in link.texts[-1] and link.texts[-1].startswith("BB denied")
    assert mc.state is McState.READY and mc.denied == 1 and link.commands == []


def test_second_start_while_busy_is_temporarily_rejected() -> None:
    # GIVEN a companion that accepted a start and is arming
    mc, link = _ready()
    assert _send(mc, link, Trigger(1.0)) == (M.MAV_RESULT_ACCEPTED, 0)
    assert mc.state is McState.ARMING
    arms = len(link.commands)
    # WHEN a second start arrives
    result, _ = _send(mc, link, Trigger(1.0))
    # THEN it is TEMPORARILY_REJECTED and the running mission is untouched
    assert result == M.MAV_RESULT_TEMPORARILY_REJECTED
    assert mc.state is McState.ARMING and mc.aborts == 0 and len(link.commands) == arms


def test_a_retry_of_the_accepted_start_is_accepted_again_and_starts_nothing() -> None:
    # GIVEN a companion that accepted a start (its ACCEPTED lost on the way back) and is arming
    mc, link = _ready()
    first = Trigger(1.0)
    assert _send(mc, link, first) == (M.MAV_RESULT_ACCEPTED, 0)
    arms = len(link.commands)
    # WHEN the ground station retries that request (confirmation 1, same parameters)
    # THEN it gets ACCEPTED again, and the running mission is untouched
    assert _send(mc, link, Trigger(1.0, confirmation=1)) == (M.MAV_RESULT_ACCEPTED, 0)
    assert mc.state is McState.ARMING and len(link.commands) == arms and mc.trigger is not None
    # WHEN a retry differs in a parameter, or comes from another ground station THEN it is
    # another request, and the companion is busy
    other_alt = Trigger(1.0, param2=first.param2 + 5.0, confirmation=2)
    assert _send(mc, link, other_alt)[0] == M.MAV_RESULT_TEMPORARILY_REJECTED
    assert _send(mc, link, Trigger(1.0, confirmation=2, src_system=254))[0] == M.MAV_RESULT_TEMPORARILY_REJECTED
    assert mc.state is McState.ARMING and len(link.commands) == arms


def test_start_before_home_is_known_is_temporarily_rejected() -> None:
    # GIVEN a companion whose vehicle has not sent HOME_POSITION yet
    link = FakeLink()
    _on_ground(link)
    link.state.home = None
    mc = MissionController(link, McConfig())  # type: ignore[arg-type]
    mc.tick()
    # WHEN a (valid) start arrives THEN it is TEMPORARILY_REJECTED, nothing is commanded
    result, _ = _send(mc, link, Trigger(1.0))
    assert result == M.MAV_RESULT_TEMPORARILY_REJECTED
    assert link.commands == [] and mc.state is not McState.ARMING


# ---- abort (param1 = 0) from each kind of state ----------------------------------------------

def test_abort_while_arming_returns_to_ready_without_a_mode_change() -> None:
    mc, link = _ready()
    _send(mc, link, Trigger(1.0))
    # WHEN a stop arrives while arming THEN ACCEPTED, READY again, no mode requested
    assert _send(mc, link, Trigger(0.0, *(math.nan,) * 6)) == (M.MAV_RESULT_ACCEPTED, 0)
    assert mc.state is McState.READY and mc.aborts == 1
    assert link.modes_requested() == []


def test_abort_during_take_off_lands() -> None:
    mc, link = _ready()
    _send(mc, link, Trigger(1.0))
    link.answer_last(M.MAV_RESULT_ACCEPTED)
    link.state.armed = True
    _step(mc, link)
    assert mc.state is McState.TAKING_OFF
    # WHEN a stop arrives on the way up THEN ACCEPTED, AUTO.LAND requested, LANDING
    assert _send(mc, link, Trigger(0.0))[0] == M.MAV_RESULT_ACCEPTED
    assert mc.state is McState.LANDING and link.modes_requested()[-1] == pm.LAND


@pytest.mark.parametrize("state", [McState.REACHING_MISSION_START_POINT, McState.COVERAGE_FLIGHT])
def test_abort_in_the_air_returns_home(state: McState) -> None:
    # GIVEN a companion in the air in a mission state, the flight controller streaming
    mc, link = _ready()
    mc.state = state
    link.state.armed, link.state.landed_state = True, 2
    # WHEN a stop arrives
    assert _send(mc, link, Trigger(0.0))[0] == M.MAV_RESULT_ACCEPTED
    # THEN AUTO.RTL is requested, the flight controller is reset, and once on the ground and
    # disarmed the companion is READY, with no mission counted as completed
    assert mc.state is McState.MISSION_CANCELLING_RTL and link.modes_requested() == [pm.RTL]
    assert mc.fc.state is FcState.READY
    link.state.armed, link.state.landed_state = False, 1
    _step(mc, link)
    assert mc.state is McState.READY and mc.missions_completed == 0


def _lose_last(link: FakeLink) -> None:
    """Every try of the last command went unanswered (lost on the way or its ACKs lost)."""
    c = link.commands[-1]
    c.sent = c.tries


@pytest.mark.parametrize("left_in", [pm.OFFBOARD, pm.LOITER])
def test_lost_land_request_is_made_again_while_the_vehicle_is_left_in_the_air(left_in: pm.Px4Mode) -> None:
    # GIVEN a companion LANDING after an abort on the way up, whose AUTO.LAND request was lost:
    # the vehicle is still in the mode it was left in, in the air
    mc, link = _ready(McConfig(failsafe_mode_timeout_s=5.0))
    _send(mc, link, Trigger(1.0))
    link.answer_last(M.MAV_RESULT_ACCEPTED)
    link.state.armed, link.state.landed_state = True, 2
    _step(mc, link)
    _send(mc, link, Trigger(0.0))
    assert mc.state is McState.LANDING and link.modes_requested() == [pm.LAND]
    _lose_last(link)
    link.state.mode = left_in
    # WHEN less than failsafe_mode_timeout_s has passed THEN no new request
    _step(mc, link, dt=0.5, n=9)
    assert link.modes_requested() == [pm.LAND]
    # WHEN it has passed THEN AUTO.LAND once more, and a warning says why
    _step(mc, link, dt=0.5, n=2)
    assert link.modes_requested() == [pm.LAND, pm.LAND] and mc.mode_rerequests == 1
    assert "LAND again" in link.texts[-1]
    # WHEN the vehicle is in AUTO.LAND THEN nothing more is asked; landed and disarmed: READY
    link.answer_last(M.MAV_RESULT_ACCEPTED)
    link.state.mode = pm.LAND
    _step(mc, link, dt=0.5, n=30)
    assert link.modes_requested() == [pm.LAND, pm.LAND]
    link.state.armed, link.state.landed_state = False, 1
    _step(mc, link)
    assert mc.state is McState.READY


def test_lost_rtl_request_is_made_again_but_a_pilots_mode_is_left_alone() -> None:
    # GIVEN a companion returning home after an abort in the air, the AUTO.RTL request lost
    mc, link = _ready(McConfig(failsafe_mode_timeout_s=2.0))
    mc.state = McState.COVERAGE_FLIGHT
    link.state.armed, link.state.landed_state, link.state.mode = True, 2, pm.OFFBOARD
    _send(mc, link, Trigger(0.0))
    assert mc.state is McState.MISSION_CANCELLING_RTL and link.modes_requested() == [pm.RTL]
    _lose_last(link)
    # WHEN 3 s pass with the vehicle held in AUTO.LOITER THEN AUTO.RTL once more
    link.state.mode = pm.LOITER
    _step(mc, link, dt=0.5, n=6)
    assert link.modes_requested() == [pm.RTL, pm.RTL]
    # WHEN that one is lost too but the pilot has taken the vehicle (Position mode) THEN the
    # companion does not fight the pilot
    _lose_last(link)
    link.state.mode = pm.POSCTL
    _step(mc, link, dt=0.5, n=20)
    assert link.modes_requested() == [pm.RTL, pm.RTL] and mc.mode_rerequests == 1


def test_stop_is_accepted_whatever_the_other_parameters_hold() -> None:
    mc, link = _ready()
    _send(mc, link, Trigger(1.0))
    bad = Trigger(0.0, math.nan, 1e30, -1e30, math.inf, -5.0, math.nan)
    assert _send(mc, link, bad) == (M.MAV_RESULT_ACCEPTED, 0)
    assert mc.state is McState.READY


# ---- bounded retries -------------------------------------------------------------------------

def test_arming_is_tried_max_arming_tries_times_then_given_up() -> None:
    # GIVEN an autopilot that refuses every ARM, 3 tries allowed, 2 s apart
    mc, link = _ready(McConfig(max_arming_tries=3, arm_interval_s=2.0))
    _send(mc, link, Trigger(1.0))
    arms = lambda: [c for c in link.commands if c.command == M.MAV_CMD_COMPONENT_ARM_DISARM]  # noqa: E731
    assert len(arms()) == 1
    link.answer_last(M.MAV_RESULT_TEMPORARILY_REJECTED)
    # WHEN less than the interval has passed THEN no new try
    _step(mc, link, dt=0.5, n=3)
    assert len(arms()) == 1
    # WHEN each try is refused and the interval passes THEN exactly 3 tries, then READY
    for k in (2, 3):
        _step(mc, link, dt=0.5, n=1)
        assert len(arms()) == k
        link.answer_last(M.MAV_RESULT_TEMPORARILY_REJECTED)
        _step(mc, link, dt=0.5, n=3)
    _step(mc, link, dt=0.5, n=2)
    assert len(arms()) == 3 and mc.state is McState.READY
    assert "arming failed" in link.texts[-1]


def _trajectory(n: int = 200) -> Trajectory:
    t = np.arange(n) / 50.0
    pos = np.column_stack([t, np.zeros(n), np.full(n, -10.0)])
    z = np.zeros((n, 3))
    vel = np.tile([1.0, 0.0, 0.0], (n, 1))
    return Trajectory(t_s=t, pos_ned=pos, vel_ned=vel, acc_ned=z, yaw_rad=np.zeros(n),
                      yaw_rate_rad_s=np.zeros(n), rate_hz=50.0, jerk_ned=z, acc_ff_ned=z)


def _fc(cfg: FcConfig) -> tuple[FlightController, FakeLink]:
    link = FakeLink()
    link.state.pos_ned = np.array([0.0, 0.0, -10.0])
    link.state.vel_ned = np.zeros(3)
    link.state.mode = pm.LOITER
    fc = FlightController(link, cfg)  # type: ignore[arg-type]
    assert fc.start(_trajectory())
    return fc, link


def _fc_step(fc: FlightController, link: FakeLink, n: int, dt: float = 0.1) -> None:
    for _ in range(n):
        link.state.t_s = round(link.state.t_s + dt, 9)
        fc.tick()


def test_offboard_is_requested_max_offboard_tries_times_then_failed() -> None:
    # GIVEN an autopilot that never enters OFFBOARD; 4 tries, 1 s each, 0.5 s of first points
    fc, link = _fc(FcConfig(first_points_s=0.5, mode_change_timeout_s=1.0, max_offboard_tries=4))
    # WHEN time runs on for 10 s
    _fc_step(fc, link, 100)
    # THEN exactly 4 OFFBOARD requests, 1 s apart, then FAILED; the start setpoint streamed
    # all along (PX4 needs it before and during the switch)
    assert link.modes_requested() == [pm.OFFBOARD] * 4
    assert fc.state is FcState.FAILED
    assert [round(t, 6) for t, s in fc.events if s == "WAITING_FOR_MODE_CHANGE"] == [0.5, 1.5, 2.5, 3.5]
    assert link.setpoints == 45  # 0.1 .. 4.5 s: the failure comes at 4.5 s (no setpoint after)


def test_offboard_loss_hovers_re_requests_and_resumes_within_the_bound() -> None:
    # GIVEN a flight in OFFBOARD
    fc, link = _fc(FcConfig(first_points_s=0.2, mode_change_timeout_s=1.0, max_offboard_tries=3))
    _fc_step(fc, link, 3)
    link.state.mode = pm.OFFBOARD
    _fc_step(fc, link, 2)
    assert fc.state is FcState.FLYING
    before = len(link.modes_requested())
    # WHEN the autopilot leaves OFFBOARD (its failsafe) for 2.5 s
    link.state.mode = pm.LOITER
    _fc_step(fc, link, 25)
    # THEN HOVERING, with one re-request per second: 2 in 2.5 s
    assert fc.state is FcState.HOVERING and fc.offboard_losses == 1
    assert len(link.modes_requested()) - before == 2
    # WHEN OFFBOARD is back THEN it flies on
    link.state.mode = pm.OFFBOARD
    _fc_step(fc, link, 1)
    assert fc.state is FcState.FLYING


def test_offboard_loss_that_lasts_ends_failed_after_the_bounded_re_requests() -> None:
    fc, link = _fc(FcConfig(first_points_s=0.2, mode_change_timeout_s=1.0, max_offboard_tries=3))
    _fc_step(fc, link, 3)
    link.state.mode = pm.OFFBOARD
    _fc_step(fc, link, 2)
    before = len(link.modes_requested())
    link.state.mode = pm.LOITER
    _fc_step(fc, link, 100)
    # 3 re-requests after the loss (the tries start again from 0 on entering HOVERING), then FAILED
    assert len(link.modes_requested()) - before == 3 and fc.state is FcState.FAILED


def test_failed_orthophoto_upload_is_retried_three_times_then_returns_home() -> None:
    # GIVEN a companion that has just reached take-off altitude (trigger: 10 m)
    mc, link = _ready()
    _send(mc, link, Trigger(1.0))
    link.answer_last(M.MAV_RESULT_ACCEPTED)
    link.state.armed = True
    _step(mc, link)
    assert mc.state is McState.TAKING_OFF
    link.state.rel_alt_m = 10.0
    _step(mc, link)
    assert mc.state is McState.CHANGING_TO_AUTO_MODE and len(link.uploads) == 1
    # WHEN the upload ends in an error ack (e.g. one drawn by a duplicated item) THEN it is
    # uploaded again, the same waypoint, and the mission is not cancelled
    link.upload_result = int(M.MAV_MISSION_ERROR)
    _step(mc, link)
    assert mc.state is McState.CHANGING_TO_AUTO_MODE and len(link.uploads) == 2
    assert link.uploads[1] == link.uploads[0]
    link.upload_result = None  # the new upload is under way
    _step(mc, link, n=3)
    assert len(link.uploads) == 2
    link.upload_result = int(M.MAV_MISSION_ERROR)
    _step(mc, link)
    assert len(link.uploads) == 3 and mc.state is McState.CHANGING_TO_AUTO_MODE
    # WHEN the third upload fails too THEN no fourth: AUTO.RTL, MISSION_CANCELLING_RTL
    _step(mc, link)
    assert len(link.uploads) == 3
    assert mc.state is McState.MISSION_CANCELLING_RTL and link.modes_requested()[-1] == pm.RTL


def test_upload_accepted_on_the_second_try_goes_on_to_the_mission() -> None:
    mc, link = _ready(McConfig(auto_mode_delay_s=0.0))
    _send(mc, link, Trigger(1.0))
    link.answer_last(M.MAV_RESULT_ACCEPTED)
    link.state.armed = True
    _step(mc, link)
    link.state.rel_alt_m = 10.0
    _step(mc, link)
    link.upload_result = int(M.MAV_MISSION_INVALID_SEQUENCE)
    _step(mc, link)
    link.upload_result = int(M.MAV_MISSION_ACCEPTED)
    _step(mc, link)
    assert len(link.uploads) == 2
    assert mc.state is McState.STARTING_PHOTO_MISSION and link.modes_requested()[-1] == pm.MISSION


# PX4 SET_POSITION_TARGET_LOCAL_NED type_mask bits (MAVLink common.xml POSITION_TARGET_TYPEMASK)
IGNORE_VEL = 8 | 16 | 32
IGNORE_ACC = 64 | 128 | 256
IGNORE_YAW_RATE = 2048


def test_flight_controller_streams_the_trajectory_row_by_row_with_px4_masks() -> None:
    # GIVEN a trajectory at 50 Hz north at 1 m/s with a feed-forward acceleration and a turning
    # yaw (every column distinct, so a setpoint names its row)
    n = 60
    t = np.arange(n) / 50.0
    z = np.zeros((n, 3))
    traj = Trajectory(t_s=t, pos_ned=np.column_stack([t, np.zeros(n), np.full(n, -10.0)]),
                      vel_ned=np.tile([1.0, 0.0, 0.0], (n, 1)), acc_ned=z, yaw_rad=0.1 * t,
                      yaw_rate_rad_s=np.full(n, 0.1), rate_hz=50.0, jerk_ned=z,
                      acc_ff_ned=np.tile([0.3, 0.0, 0.0], (n, 1)))
    link = FakeLink()
    link.state.pos_ned, link.state.vel_ned, link.state.mode = np.array([0.0, 0.0, -10.0]), np.zeros(3), pm.LOITER
    fc = FlightController(link, FcConfig(first_points_s=0.2, mode_change_timeout_s=1.0, max_offboard_tries=3))  # type: ignore[arg-type]
    # WHEN started THEN a second start is refused while busy
    assert fc.start(traj) is True and fc.start(traj) is False
    assert (fc.index, fc.sent) == (0, 0)
    _fc_step(fc, link, 3)
    # THEN before OFFBOARD: the first row's position and yaw only, at rest
    assert link.sent_setpoints
    for mask, pos, vel, acc, yaw in link.sent_setpoints:
        assert mask == IGNORE_VEL | IGNORE_ACC | IGNORE_YAW_RATE
        np.testing.assert_array_equal(pos, traj.pos_ned[0])
        assert tuple(vel) == (0, 0, 0) and tuple(acc) == (0, 0, 0) and yaw == traj.yaw_rad[0]
    # WHEN OFFBOARD is entered and the vehicle tracks perfectly, one 20 ms step per row
    link.state.mode = pm.OFFBOARD
    link.sent_setpoints.clear()
    for _ in range(20):
        _fc_step(fc, link, 1, dt=0.02)
        if link.sent_setpoints:
            link.state.pos_ned = np.asarray(link.sent_setpoints[-1][1], dtype=float).copy()
    flown = [sp for sp in link.sent_setpoints if sp[0] == IGNORE_YAW_RATE]
    # THEN every setpoint is one trajectory row, position, velocity, feed-forward and yaw, and
    # the rows follow one per 20 ms from row 0
    rows = []
    for mask, pos, vel, acc, yaw in flown:
        k = int(np.argmin(np.abs(traj.pos_ned[:, 0] - pos[0])))
        np.testing.assert_array_equal(pos, traj.pos_ned[k])
        np.testing.assert_array_equal(vel, traj.vel_ned[k])
        np.testing.assert_array_equal(acc, traj.acc_ff_ned[k])
        assert yaw == pytest.approx(traj.yaw_rad[k])
        rows.append(k)
    assert rows[:5] == [0, 1, 2, 3, 4] and rows == sorted(rows) and len(rows) >= 15
    assert fc.sent == len(flown)


def test_hover_after_an_offboard_loss_holds_where_and_how_the_vehicle_was() -> None:
    fc, link = _fc(FcConfig(first_points_s=0.2, mode_change_timeout_s=1.0, max_offboard_tries=3))
    _fc_step(fc, link, 3)
    link.state.mode = pm.OFFBOARD
    _fc_step(fc, link, 2)
    # GIVEN the vehicle at a known point and heading WHEN OFFBOARD is lost
    link.state.pos_ned, link.state.yaw_rad = np.array([3.0, -2.0, -9.0]), 0.7
    link.state.mode = pm.LOITER
    link.sent_setpoints.clear()
    _fc_step(fc, link, 3)
    # THEN the hover setpoints hold that point and that yaw
    assert fc.state is FcState.HOVERING and link.sent_setpoints
    for _mask, pos, _vel, _acc, yaw in link.sent_setpoints:
        np.testing.assert_allclose(pos, [3.0, -2.0, -9.0])
        assert yaw == pytest.approx(0.7)


# ---- abort: every branch, its STATUSTEXT and what it leaves alone -------------------------------
def _stop(mc: MissionController, link: FakeLink) -> None:
    assert _send(mc, link, Trigger(0.0))[0] == M.MAV_RESULT_ACCEPTED


def test_abort_says_why_in_the_state_text() -> None:
    mc, link = _ready()
    _send(mc, link, Trigger(1.0))
    _stop(mc, link)
    assert link.texts[-1] == f"BB_{McState.READY.value}-aborted"
    _send(mc, link, Trigger(1.0))
    link.answer_last(M.MAV_RESULT_ACCEPTED)
    link.state.armed = True
    _step(mc, link)
    assert mc.state is McState.TAKING_OFF
    _stop(mc, link)
    assert link.texts[-1] == f"BB_{McState.LANDING.value}-aborted"
    assert mc.aborts == 2


def test_abort_in_the_air_names_the_stop_trigger() -> None:
    mc, link = _ready()
    mc.state = McState.COVERAGE_FLIGHT
    link.state.armed, link.state.landed_state = True, 2
    _stop(mc, link)
    assert link.texts[-1] == f"BB_{McState.MISSION_CANCELLING_RTL.value}-stop trigger"


def test_abort_while_holding_in_failsafe_returns_home_as_a_failsafe() -> None:
    mc, link = _ready()
    mc.state = McState.FAILSAFE_HOLD
    link.state.armed, link.state.landed_state = True, 2
    _stop(mc, link)
    assert mc.state is McState.FAILSAFE_RTL and link.modes_requested() == [pm.RTL]
    assert link.texts[-1] == f"BB_{McState.FAILSAFE_RTL.value}-stop trigger"


@pytest.mark.parametrize("landed, state, modes", [(1, McState.READY, []),
                                                  (2, McState.MISSION_CANCELLING_RTL, [pm.RTL])])
def test_abort_while_waiting_for_reset(landed: int, state: McState, modes: list[pm.Px4Mode]) -> None:
    """The stop that resets a companion waiting after a mission: on the ground it is READY at
    once; still in the air (landed_state 2) it brings the vehicle home first."""
    mc, link = _ready()
    mc.state = McState.WAITING_FOR_RESET
    link.state.landed_state = landed
    link.state.armed = landed != 1
    _stop(mc, link)
    assert mc.state is state and link.modes_requested() == modes
    assert link.texts[-1] == f"BB_{state.value}-reset"


@pytest.mark.parametrize("state", [McState.READY, McState.LANDING, McState.FAILSAFE_RTL, McState.FAILSAFE_LAND,
                                   McState.MISSION_CANCELLING_RTL])
def test_abort_where_nothing_is_left_to_stop_changes_no_state_and_no_mode(state: McState) -> None:
    mc, link = _ready()
    mc.state = state
    link.state.armed, link.state.landed_state = state is not McState.READY, 1 if state is McState.READY else 2
    n_texts = len(link.texts)
    _stop(mc, link)
    assert mc.state is state and link.modes_requested() == [] and mc.aborts == 1
    assert not [t for t in link.texts[n_texts:] if t.startswith("BB_")]


# ---- arming, by hand -------------------------------------------------------------------------------
def _arm_commands(link: FakeLink) -> list[Command]:
    return [c for c in link.commands if c.command == M.MAV_CMD_COMPONENT_ARM_DISARM]


def test_take_off_waits_for_the_vehicle_to_report_armed_and_climbs_above_home() -> None:
    mc, link = _ready()
    link.state.t_s = 100.0
    link.state.alt_amsl_m = HOME[2] + 3.0  # the vehicle's own altitude reads 3 m above home
    _send(mc, link, Trigger(1.0, param2=12.0))
    link.answer_last(M.MAV_RESULT_ACCEPTED)
    _step(mc, link)  # accepted, not yet armed in the HEARTBEAT: still arming, no take-off yet
    assert mc.state is McState.ARMING
    assert [c.command for c in link.commands] == [M.MAV_CMD_COMPONENT_ARM_DISARM]
    link.state.armed = True
    _step(mc, link)
    assert mc.state is McState.TAKING_OFF and mc.home == HOME
    takeoff = link.commands[-1]
    assert takeoff.command == M.MAV_CMD_NAV_TAKEOFF and takeoff.params[6] == pytest.approx(HOME[2] + 12.0)
    _step(mc, link)
    assert [c.command for c in link.commands].count(M.MAV_CMD_NAV_TAKEOFF) == 1


def test_take_off_altitude_without_home_is_above_the_vehicle() -> None:
    mc, link = _ready()
    _send(mc, link, Trigger(1.0, param2=12.0))
    link.state.home = None  # home lost while arming
    link.state.alt_amsl_m = HOME[2] + 3.0
    link.answer_last(M.MAV_RESULT_ACCEPTED)
    link.state.armed = True
    _step(mc, link)
    assert mc.state is McState.TAKING_OFF and mc.faults == 0
    assert link.commands[-1].params[6] == pytest.approx(HOME[2] + 3.0 + 12.0)


def test_a_refused_arm_is_tried_again_only_after_arm_interval_s() -> None:
    cfg = McConfig(arm_interval_s=2.0)
    mc, link = _ready(cfg)
    link.state.t_s = 100.0
    _send(mc, link, Trigger(1.0))
    link.answer_last(M.MAV_RESULT_TEMPORARILY_REJECTED)
    _step(mc, link, dt=0.5, n=3)  # 1.5 s later: not yet
    assert len(_arm_commands(link)) == 1
    _step(mc, link, dt=0.5, n=1)  # 2.0 s: again
    assert len(_arm_commands(link)) == 2 and mc.state is McState.ARMING


# ---- faults and entering the safe state: counters, texts, the log --------------------------------
class SeverityLink(FakeLink):
    """FakeLink that also keeps each STATUSTEXT's severity."""

    def __init__(self) -> None:
        super().__init__()
        self.severities: list[int] = []

    def statustext(self, severity: int, text: str) -> None:
        self.severities.append(int(severity))
        super().statustext(severity, text)


def _ready_sev() -> tuple[MissionController, SeverityLink]:
    link = SeverityLink()
    _on_ground(link)
    mc = MissionController(link, McConfig())  # type: ignore[arg-type]
    mc.tick()
    assert mc.state is McState.READY
    return mc, link


def _in_air(mc: MissionController, link: FakeLink, state: McState, mode: pm.Px4Mode = pm.OFFBOARD) -> None:
    mc.state = state
    link.state.armed, link.state.landed_state, link.state.mode = True, 2, mode


def test_a_fault_is_counted_logged_printed_and_told_as_critical(capsys: pytest.CaptureFixture[str]) -> None:
    mc, link = _ready_sev()
    _in_air(mc, link, McState.COVERAGE_FLIGHT)
    link.state.t_s = 42.5
    long = "x" * 300
    try:
        raise ValueError(long)
    except ValueError as exc:  # raised, so that it carries a traceback
        mc.fault(exc, "tick")
    assert mc.faults == 1 and mc.failsafes == 1
    t, state, text = mc.fault_log[-1]
    assert (t, state) == (42.5, McState.COVERAGE_FLIGHT.value)
    assert text == f"tick: ValueError: {long}"[:200] and len(text) == 200
    err = capsys.readouterr().err
    assert err.startswith(f"companion fault in {McState.COVERAGE_FLIGHT.value} (tick): ValueError: xxx")
    assert "Traceback (most recent call last)" in err and "test_companion_state_machines.py" in err
    assert err.rstrip().splitlines()[-1].startswith("ValueError: xxx")  # the exception printed with its type
    k = link.texts.index(f"BB fault in {McState.COVERAGE_FLIGHT.value}: ValueError")
    assert link.severities[k] == M.MAV_SEVERITY_CRITICAL
    assert mc.state is McState.FAILSAFE_HOLD and link.texts[-1] == f"BB_{McState.FAILSAFE_HOLD.value}-fault ValueError"
    mc.state = McState.COVERAGE_FLIGHT
    mc.fault(KeyError("k"), "link")
    assert mc.faults == 2 and mc.failsafes == 2


def test_after_20_faults_the_next_one_lands() -> None:
    mc, link = _ready()
    _in_air(mc, link, McState.COVERAGE_FLIGHT)
    for k in range(20):
        mc.state = McState.COVERAGE_FLIGHT
        mc.fault(RuntimeError(str(k)), "tick")
        assert mc.state is McState.FAILSAFE_HOLD, k  # the 20th still holds
    mc.state = McState.COVERAGE_FLIGHT
    mc.fault(RuntimeError("21st"), "tick")
    assert mc.faults == 21 and mc.state is McState.FAILSAFE_LAND


@pytest.mark.parametrize("mode, state", [(pm.LAND, McState.FAILSAFE_LAND), (pm.RTL, McState.FAILSAFE_RTL),
                                         (pm.OFFBOARD, McState.FAILSAFE_HOLD)])
def test_entering_the_failsafe_in_the_air_keeps_land_or_rtl_and_says_why(mode: pm.Px4Mode, state: McState) -> None:
    mc, link = _ready()
    _in_air(mc, link, McState.COVERAGE_FLIGHT, mode)
    mc.enter_failsafe("link lost")
    assert mc.state is state and mc.failsafes == 1
    assert link.texts[-1] == f"BB_{state.value}-link lost"
    assert link.modes_requested() == ([pm.LOITER] if state is McState.FAILSAFE_HOLD else [])


def test_entering_the_failsafe_on_the_ground_disarms_or_goes_back_to_init() -> None:
    why = "a reason long enough to be cut at forty characters"
    mc, link = _ready()
    link.state.armed = True  # on the ground, armed
    mc.enter_failsafe(why)
    assert mc.state is McState.FAILSAFE_HOLD
    # the note is cut at 40 characters, the STATUSTEXT at 50
    assert link.texts[-1] == (f"BB_{McState.FAILSAFE_HOLD.value}-" + f"on ground, disarming: {why}"[:40])[:50]
    assert [c.command for c in link.commands] == [M.MAV_CMD_COMPONENT_ARM_DISARM] and link.commands[-1].params[0] == 0.0
    mc2, link2 = _ready()
    mc2.enter_failsafe(why)  # on the ground, disarmed
    assert mc2.state is McState.INIT and link2.commands == []
    assert link2.texts[-1] == f"BB_{McState.INIT.value}-" + f"on ground after {why}"[:40]  # 48 characters
    mc2.enter_failsafe(why)
    assert mc2.failsafes == 2


# ---- answer(): exactly one COMMAND_ACK even when the handler fails ----------------------------------
def test_a_trigger_handler_that_fails_before_answering_is_answered_failed(monkeypatch: pytest.MonkeyPatch) -> None:
    mc, link = _ready()

    def boom(msg: Any) -> None:
        raise RuntimeError("handler failed")

    monkeypatch.setattr(mc, "on_trigger", boom)
    assert _send(mc, link, Trigger(1.0)) == (M.MAV_RESULT_FAILED, 0)
    assert mc.faults == 1 and mc.fault_log[-1][2] == "trigger: RuntimeError: handler failed"


def test_a_trigger_handler_that_fails_after_answering_is_not_answered_twice(monkeypatch: pytest.MonkeyPatch) -> None:
    mc, link = _ready()

    def ack_then_boom(msg: Any) -> None:
        link.ack(msg, M.MAV_RESULT_ACCEPTED)
        raise RuntimeError("after the ACK")

    monkeypatch.setattr(mc, "on_trigger", ack_then_boom)
    assert _send(mc, link, Trigger(1.0)) == (M.MAV_RESULT_ACCEPTED, 0)  # _send checks: one ACK only
    assert mc.faults == 1


@pytest.mark.parametrize("landed, armed, on_ground", [(1, False, True), (1, True, True), (0, False, True),
                                                      (0, True, False), (2, False, False), (2, True, False),
                                                      (3, False, False), (4, True, False)])
def test_on_the_ground_is_landed_or_unknown_and_disarmed(landed: int, armed: bool, on_ground: bool) -> None:
    """MAV_LANDED_STATE: 0 undefined, 1 on ground, 2 in air, 3 taking off, 4 landing. With no
    landed state reported, only a disarmed vehicle counts as on the ground."""
    mc, link = _ready()
    link.state.landed_state, link.state.armed = landed, armed
    assert mc._on_ground() is on_ground


def test_denials_and_starts_are_counted() -> None:
    mc, link = _ready()
    for _ in range(2):
        assert _send(mc, link, Trigger(7.0))[0] == M.MAV_RESULT_DENIED
    assert mc.denied == 2
    assert link.texts[-1].startswith("BB denied start=7")
    starts = mc.missions_started
    _send(mc, link, Trigger(1.0))
    _send(mc, link, Trigger(0.0))
    _send(mc, link, Trigger(1.0))
    assert mc.missions_started == starts + 2
