"""The mission state machine from take-off to the end of a mission, against the fake vehicle
of test_companion_state_machines, GIVEN/WHEN/THEN: take-off refused or reached, the orthophoto
upload retried a bounded number of times, AUTO.MISSION refused or left, the photo states in
order, the flight controller home (LAND) or failed (RTL), and which landings count as a
completed mission. Each step is what the autopilot did, set by the test.
"""

from __future__ import annotations

import pytest

from bambi_fw.companion.flight_controller import FcState
from bambi_fw.companion.mission_controller import MAX_UPLOAD_TRIES, McConfig, McState, MissionController
from bambi_fw.mavlink import px4_modes as pm
from bambi_fw.mavlink.dialect import dialect

from .test_companion_state_machines import FakeLink, Trigger, _on_ground, _send, _step

M = dialect()
TAKEOFF_M = 10.0  #: Trigger()'s param2


def _taking_off(cfg: McConfig | None = None) -> tuple[MissionController, FakeLink]:
    """A companion whose start was accepted and whose vehicle armed: TAKING_OFF, the take-off
    command the last one sent."""
    link = FakeLink()
    _on_ground(link)
    mc = MissionController(link, cfg or McConfig(auto_mode_delay_s=1.0))  # type: ignore[arg-type]
    mc.tick()
    assert _send(mc, link, Trigger(1.0)) == (M.MAV_RESULT_ACCEPTED, 0)
    link.answer_last(M.MAV_RESULT_ACCEPTED)
    link.state.armed = True
    _step(mc, link)
    assert mc.state is McState.TAKING_OFF
    assert link.commands[-1].command == M.MAV_CMD_NAV_TAKEOFF
    return mc, link


def _climbed(mc: MissionController, link: FakeLink) -> None:
    link.state.landed_state, link.state.rel_alt_m = 2, TAKEOFF_M
    _step(mc, link)
    assert mc.state is McState.CHANGING_TO_AUTO_MODE


def _states(mc: MissionController) -> list[str]:
    return [s for _, s in mc.history]


# ---- take-off ---------------------------------------------------------------------------------------

def test_take_off_refused_is_said_and_the_companion_is_ready_again() -> None:
    mc, link = _taking_off()
    link.answer_last(M.MAV_RESULT_DENIED)
    _step(mc, link)
    assert (M.MAV_SEVERITY_ERROR, "BB takeoff refused") in link.said
    assert mc.state is McState.READY and link.texts[-1] == "BB_READY-takeoff refused"


def test_take_off_not_yet_answered_keeps_climbing() -> None:
    mc, link = _taking_off()
    _step(mc, link, n=5)
    assert mc.state is McState.TAKING_OFF and link.uploads == []


def test_take_off_ends_30_cm_below_its_altitude_and_uploads_the_orthophoto_point() -> None:
    mc, link = _taking_off()
    link.answer_last(M.MAV_RESULT_ACCEPTED)
    link.state.landed_state = 2
    # WHEN the vehicle is still 30 cm or more below the take-off altitude THEN it climbs on
    for alt in (0.0, TAKEOFF_M - 1.0, TAKEOFF_M - 0.5, TAKEOFF_M - 0.3):
        link.state.rel_alt_m = alt
        _step(mc, link)
        assert mc.state is McState.TAKING_OFF, alt
    # WHEN it is higher THEN the orthophoto point (the trigger's param3-5) is uploaded as a
    # one-item mission and the companion waits for AUTO.MISSION
    link.state.rel_alt_m = TAKEOFF_M - 0.29
    _step(mc, link)
    trig = Trigger(1.0)
    assert link.uploads == [[(trig.param3, trig.param4, trig.param5)]]
    assert mc.state is McState.CHANGING_TO_AUTO_MODE and mc._cmd is None


# ---- the orthophoto mission -----------------------------------------------------------------------

def test_an_upload_refused_is_made_again_max_upload_tries_in_all_then_the_mission_is_cancelled() -> None:
    mc, link = _taking_off()
    _climbed(mc, link)
    link.upload_result = M.MAV_MISSION_ERROR
    for n in range(2, MAX_UPLOAD_TRIES + 1):
        _step(mc, link)
        assert len(link.uploads) == n and mc.state is McState.CHANGING_TO_AUTO_MODE
    _step(mc, link)
    assert len(link.uploads) == MAX_UPLOAD_TRIES
    assert (M.MAV_SEVERITY_ERROR, "BB mission upload failed") in link.said
    assert mc.state is McState.MISSION_CANCELLING_RTL and link.modes_requested()[-1] == pm.RTL


def test_auto_mission_is_asked_auto_mode_delay_s_after_the_upload_is_accepted() -> None:
    mc, link = _taking_off(McConfig(auto_mode_delay_s=1.0))
    _climbed(mc, link)
    t0 = link.state.t_s
    link.upload_result = M.MAV_MISSION_ACCEPTED
    link.state.mission_reached = 0  # a stale MISSION_ITEM_REACHED of an earlier mission
    while link.state.t_s - t0 < 1.0 - 1e-6:
        assert pm.MISSION not in link.modes_requested()
        _step(mc, link)
    assert mc.state is McState.STARTING_PHOTO_MISSION and link.modes_requested() == [pm.MISSION]
    assert link.state.t_s - t0 == pytest.approx(1.0)
    assert link.state.mission_reached == -1, "the stale MISSION_ITEM_REACHED is forgotten"


def _starting_photo(mc: MissionController, link: FakeLink) -> None:
    _climbed(mc, link)
    link.upload_result = M.MAV_MISSION_ACCEPTED
    _step(mc, link, dt=1.0, n=2)
    assert mc.state is McState.STARTING_PHOTO_MISSION


def test_auto_mission_refused_cancels_the_mission_with_rtl() -> None:
    mc, link = _taking_off()
    _starting_photo(mc, link)
    link.answer_last(M.MAV_RESULT_DENIED)
    _step(mc, link)
    assert (M.MAV_SEVERITY_ERROR, "BB AUTO.MISSION refused") in link.said
    assert mc.state is McState.MISSION_CANCELLING_RTL and link.modes_requested()[-1] == pm.RTL
    assert mc.fc.state is FcState.READY


def test_auto_mission_unanswered_waits() -> None:
    mc, link = _taking_off()
    _starting_photo(mc, link)
    _step(mc, link, n=5)
    assert mc.state is McState.STARTING_PHOTO_MISSION


def test_the_photo_states_follow_in_order_once_the_point_is_reached() -> None:
    mc, link = _taking_off()
    _starting_photo(mc, link)
    link.state.mode = pm.MISSION
    _step(mc, link)
    assert mc.state is McState.REACHING_MISSION_START_POINT
    _step(mc, link, n=3)  # not there yet (no MISSION_ITEM_REACHED, no position)
    assert mc.state is McState.REACHING_MISSION_START_POINT
    link.state.mission_reached = 0
    _step(mc, link)
    assert link.texts[-1] == "BB_TAKING_ORTHO_PHOTO-stub: boundary from file"
    _step(mc, link)
    assert mc.state is McState.GENERATING_BOUNDARY
    _step(mc, link)
    assert mc.state is McState.COVERAGE_PATH_PLANNING
    assert _states(mc)[-4:] == ["REACHING_MISSION_START_POINT", "TAKING_ORTHO_PHOTO", "GENERATING_BOUNDARY",
                                "COVERAGE_PATH_PLANNING"]


@pytest.mark.parametrize("mode, name", [(pm.POSCTL, "POSCTL"), (pm.RTL, "AUTO.RTL")])
def test_leaving_auto_mission_on_the_way_cancels_naming_the_mode(mode: pm.Px4Mode, name: str) -> None:
    mc, link = _taking_off()
    _starting_photo(mc, link)
    link.state.mode = pm.MISSION
    _step(mc, link)
    # WHEN the pilot (or the autopilot) takes another mode on the way to the point
    link.state.mode = mode
    _step(mc, link)
    assert (M.MAV_SEVERITY_ERROR, f"BB left AUTO.MISSION ({name})") in link.said
    assert mc.state is McState.MISSION_CANCELLING_RTL


def test_no_mode_known_on_the_way_is_not_leaving() -> None:
    mc, link = _taking_off()
    _starting_photo(mc, link)
    link.state.mode = pm.MISSION
    _step(mc, link)
    link.state.mode = None
    _step(mc, link, n=3)
    assert mc.state is McState.REACHING_MISSION_START_POINT


# ---- the coverage flight and its end -----------------------------------------------------------------

def _covering() -> tuple[MissionController, FakeLink]:
    """In COVERAGE_FLIGHT (entered through its transition, so the history holds it)."""
    mc, link = _taking_off()
    link.state.landed_state, link.state.rel_alt_m = 2, TAKEOFF_M
    mc._go(McState.COVERAGE_FLIGHT)
    link.commands.clear()
    return mc, link


def _landed(link: FakeLink) -> None:
    link.state.landed_state, link.state.armed = 1, False


def test_the_flight_controller_home_lands_and_the_landing_completes_the_mission() -> None:
    mc, link = _covering()
    mc.fc.state = FcState.REACHED_HOME
    _step(mc, link)
    assert mc.state is McState.LANDING and link.modes_requested() == [pm.LAND]
    assert mc.fc.state is FcState.READY, "the flight controller stops streaming"
    _step(mc, link, n=3)  # in the air: still landing
    assert mc.state is McState.LANDING and mc.missions_completed == 0
    _landed(link)
    _step(mc, link)
    assert mc.state is McState.READY and mc.missions_completed == 1
    assert link.texts[-1] == "BB_READY-mission complete"


def test_a_flight_controller_that_failed_returns_home_and_completes_nothing() -> None:
    mc, link = _covering()
    mc.fc.state = FcState.FAILED
    _step(mc, link)
    assert (M.MAV_SEVERITY_ERROR, "BB flight controller failed: RTL") in link.said
    assert mc.state is McState.MISSION_CANCELLING_RTL and link.modes_requested() == [pm.RTL]
    assert mc.aborts == 1 and link.texts[-1] == "BB_MISSION_CANCELLING_RTL-offboard lost"
    _landed(link)
    _step(mc, link)
    assert mc.state is McState.READY and mc.missions_completed == 0
    assert link.texts[-1] == "BB_READY-on ground"


def test_a_flight_controller_still_flying_keeps_the_coverage_flight() -> None:
    mc, link = _covering()
    _step(mc, link, n=3)
    assert mc.state is McState.COVERAGE_FLIGHT and link.commands == []


def test_a_landing_after_an_aborted_take_off_is_not_a_completed_mission() -> None:
    # GIVEN one completed mission, then a second one aborted on the way up
    mc, link = _covering()
    mc.fc.state = FcState.REACHED_HOME
    _step(mc, link)
    _landed(link)
    _step(mc, link)
    assert mc.missions_completed == 1
    assert _send(mc, link, Trigger(1.0))[0] == M.MAV_RESULT_ACCEPTED
    link.answer_last(M.MAV_RESULT_ACCEPTED)
    link.state.armed = True
    _step(mc, link)
    assert mc.state is McState.TAKING_OFF
    assert _send(mc, link, Trigger(0.0))[0] == M.MAV_RESULT_ACCEPTED
    assert mc.state is McState.LANDING
    # WHEN it is down THEN READY "on ground", and still one mission completed
    _landed(link)
    _step(mc, link)
    assert mc.state is McState.READY and mc.missions_completed == 1
    assert link.texts[-1] == "BB_READY-on ground"


def test_completed_missions_add_up() -> None:
    mc, link = _covering()
    for k in (1, 2, 3):
        mc.fc.state = FcState.REACHED_HOME
        _step(mc, link)
        _landed(link)
        _step(mc, link)
        assert mc.state is McState.READY and mc.missions_completed == k
        # the next mission, straight to its coverage flight
        link.state.landed_state, link.state.armed = 2, True
        mc._go(McState.COVERAGE_FLIGHT)
