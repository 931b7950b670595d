"""The companion's first ticks and its fault injection, against the fake vehicle of
test_companion_state_machines: what a (re)started companion does with a vehicle it finds
armed or in the air, the notice a restarted one sends, and McConfig.inject_fault (the hook
the multi-process fault tests drive), GIVEN/WHEN/THEN, counted on what was sent.
"""

from __future__ import annotations

import math

import pytest

from bambi_fw.companion.flight_controller import FcState
from bambi_fw.companion.mission_controller import InjectedFault, McConfig, McState, MissionController
from bambi_fw.mavlink import px4_modes as pm
from bambi_fw.mavlink.dialect import dialect

from .test_companion_state_machines import FakeLink, Trigger, _on_ground, _send, _step

M = dialect()


def _companion(cfg: McConfig | None = None, restarted: str | None = None) -> tuple[MissionController, FakeLink]:
    link = FakeLink()
    _on_ground(link)
    mc = MissionController(link, cfg or McConfig())  # type: ignore[arg-type]
    mc.restart_reason = restarted
    return mc, link


def _in_air(link: FakeLink, mode: pm.Px4Mode) -> None:
    link.state.armed, link.state.landed_state, link.state.mode = True, 2, mode


# ---- the first ticks: a vehicle found armed or in the air ---------------------------------------

def test_a_restarted_companion_finding_the_vehicle_in_the_air_holds_it_at_once() -> None:
    # GIVEN a companion restarted by its supervisor, the vehicle in the air in OFFBOARD (the
    # previous companion was its controller) and neither home nor origin known yet
    mc, link = _companion(restarted="killed by SIGKILL (1)")
    _in_air(link, pm.OFFBOARD)
    link.state.home = link.state.origin = None
    # WHEN it ticks once
    mc.tick()
    # THEN it says why, asks AUTO.LOITER and holds (FAILSAFE_HOLD), without waiting for home
    assert (M.MAV_SEVERITY_CRITICAL, "BB vehicle armed/in air at start: failsafe") in link.said
    assert mc.state is McState.FAILSAFE_HOLD and mc.failsafes == 1
    assert link.modes_requested() == [pm.LOITER]
    assert link.texts[-1] == "BB_FAILSAFE_HOLD-restart in air"


def test_a_first_start_finding_the_vehicle_in_offboard_in_the_air_holds_it() -> None:
    # GIVEN a first start (not restarted) and a vehicle in the air in OFFBOARD: nobody streams
    # its setpoints, so it is without a controller
    mc, link = _companion()
    _in_air(link, pm.OFFBOARD)
    mc.tick()
    # THEN the companion holds it and names the cause
    assert mc.state is McState.FAILSAFE_HOLD
    assert link.texts[-1] == "BB_FAILSAFE_HOLD-no controller"
    assert link.modes_requested() == [pm.LOITER]


def test_a_restarted_companion_finding_the_vehicle_armed_on_the_ground_disarms_it() -> None:
    mc, link = _companion(restarted="exit 1 (1)")
    link.state.armed = True  # landed_state stays ON_GROUND
    mc.tick()
    # THEN a disarm is requested and the companion waits for it in FAILSAFE_HOLD
    assert mc.state is McState.FAILSAFE_HOLD
    disarms = [c for c in link.commands if c.command == M.MAV_CMD_COMPONENT_ARM_DISARM]
    assert len(disarms) == 1 and disarms[0].params[0] == 0.0
    assert link.texts[-1].startswith("BB_FAILSAFE_HOLD-on ground, disarming: restart")  # cut at 50


@pytest.mark.parametrize("armed_on_ground", [False, True])
def test_a_first_start_leaves_a_vehicle_flown_by_the_pilot_alone_and_says_so_once(armed_on_ground: bool) -> None:
    # GIVEN a first start and a vehicle a pilot flies (in the air in POSCTL) or has armed on
    # the ground (AUTO.LOITER)
    mc, link = _companion()
    if armed_on_ground:
        link.state.armed = True
    else:
        _in_air(link, pm.POSCTL)
    # WHEN the companion ticks for a while
    _step(mc, link, n=10)
    # THEN it commands nothing, stays in INIT and warns the ground station exactly once
    assert mc.state is McState.INIT and link.commands == [] and mc.failsafes == 0
    assert link.texts == ["BB waiting: vehicle armed or in air"]
    assert [sev for sev, _ in link.said] == [M.MAV_SEVERITY_WARNING]
    # WHEN the pilot lands and disarms THEN it is READY
    link.state.armed, link.state.landed_state = False, 1
    _step(mc, link)
    assert mc.state is McState.READY


@pytest.mark.parametrize("what", ["no heartbeat", "landed state unknown", "no position", "no origin", "no home"])
def test_init_waits_for_every_piece_of_telemetry(what: str) -> None:
    # GIVEN a vehicle on the ground that has not yet sent one of the things READY needs
    mc, link = _companion()
    st = link.state
    if what == "no heartbeat":
        st.heartbeat_wall = math.nan
    elif what == "landed state unknown":
        st.landed_state = 0
    elif what == "no position":
        st.lat_deg = math.nan
    elif what == "no origin":
        st.origin = None
    else:
        st.home = None
    # WHEN it ticks THEN it stays in INIT, silent
    _step(mc, link, n=5)
    assert mc.state is McState.INIT and link.texts == [] and link.commands == []
    # WHEN the missing piece arrives THEN READY
    _on_ground(link)
    _step(mc, link)
    assert mc.state is McState.READY


def test_landed_state_unknown_and_armed_is_not_taken_for_in_the_air() -> None:
    # GIVEN a restarted companion, a vehicle armed but with no EXTENDED_SYS_STATE yet
    mc, link = _companion(restarted="exit 1 (1)")
    link.state.armed, link.state.landed_state = True, 0
    _step(mc, link, n=3)
    # THEN it waits for the landed state before deciding anything
    assert mc.state is McState.INIT and mc.failsafes == 0 and link.commands == []


def test_a_restarted_companion_tells_why_once_the_vehicle_is_heard() -> None:
    # GIVEN a restarted companion whose vehicle has not been heard yet
    mc, link = _companion(restarted="exit 9 (2)")
    link.state.heartbeat_wall = math.nan
    _step(mc, link, n=3)
    assert link.texts == []
    # WHEN the first HEARTBEAT arrives THEN one CRITICAL notice naming the cause, then READY
    link.state.heartbeat_wall = 0.0
    _step(mc, link, n=5)
    notices = [(s, t) for s, t in link.said if "restarted" in t]
    assert notices == [(M.MAV_SEVERITY_CRITICAL, "BB companion restarted: exit 9 (2)")]
    assert mc.state is McState.READY and mc.status()["restarted"] == "exit 9 (2)"


def test_a_first_start_sends_no_restart_notice() -> None:
    mc, link = _companion()
    _step(mc, link, n=5)
    assert not any("restarted" in t for t in link.texts) and mc.status()["restarted"] is None


# ---- fault injection (McConfig.inject_fault) -----------------------------------------------------

def test_raise_on_entering_a_state_is_one_fault_and_the_vehicle_is_made_safe() -> None:
    # GIVEN a companion told to raise on entering READY
    mc, link = _companion(McConfig(inject_fault="raise:READY"))
    # WHEN INIT moves to READY
    mc.tick()
    # THEN one fault, logged in READY with its cause; on the ground and disarmed the safe
    # state is INIT again, which then reaches READY without a second fault
    assert mc.faults == 1 and mc.failsafes == 1
    t, state, what = mc.fault_log[0]
    assert state == "READY" and what == "tick: InjectedFault: injected fault in READY"
    assert "BB fault in READY: InjectedFault" in link.texts
    assert mc.state is McState.INIT
    _step(mc, link, n=3)
    assert mc.state is McState.READY and mc.faults == 1


def test_raise_at_the_first_tick_in_init() -> None:
    # INIT is never entered: its injection fires at the first tick in it
    mc, link = _companion(McConfig(inject_fault="raise:INIT"))
    mc.tick()
    assert mc.faults == 1 and mc.fault_log[0][1] == "INIT"
    assert mc.fault_log[0][2] == "tick: InjectedFault: injected fault in INIT"
    _step(mc, link, n=3)
    assert mc.state is McState.READY and mc.faults == 1


def test_raise_on_entering_arming_is_answered_once_and_fires_once() -> None:
    # GIVEN a ready companion told to raise on entering ARMING
    mc, link = _companion(McConfig(inject_fault="raise:ARMING"))
    _step(mc, link)
    assert mc.state is McState.READY
    # WHEN a start arrives THEN its single ACK is the ACCEPTED sent before the fault, which is
    # counted as a fault of the trigger; the vehicle (on the ground, disarmed) goes back to
    # INIT, and the same tick's telemetry check makes it READY again
    assert _send(mc, link, Trigger(1.0)) == (M.MAV_RESULT_ACCEPTED, 0)
    assert mc.faults == 1 and mc.fault_log[0][2].startswith("trigger: InjectedFault")
    assert [s for _, s in mc.history][-3:] == ["ARMING", "INIT", "READY"]
    assert mc.state is McState.READY
    # WHEN the next start arrives THEN it arms: the injection fires only once
    _step(mc, link)
    assert _send(mc, link, Trigger(1.0)) == (M.MAV_RESULT_ACCEPTED, 0)
    assert mc.state is McState.ARMING and mc.faults == 1


def test_kill_calls_the_kill_hook_once() -> None:
    # GIVEN "kill:READY" with the SIGKILL replaced by a recorder (in a real process the kill
    # does not return; here the fault that follows it is handled like any other)
    mc, link = _companion(McConfig(inject_fault="kill:READY"))
    kills: list[float] = []
    mc.kill_hook = lambda: kills.append(link.state.t_s)
    _step(mc, link, n=5)
    assert kills == [pytest.approx(0.02)]
    assert mc.faults == 1 and mc.state is McState.READY


def test_an_injection_elsewhere_never_fires() -> None:
    mc, link = _companion(McConfig(inject_fault="raise:LANDING"))
    kills: list[float] = []
    mc.kill_hook = lambda: kills.append(0.0)
    _step(mc, link, n=5)
    assert _send(mc, link, Trigger(1.0))[0] == M.MAV_RESULT_ACCEPTED
    assert mc.state is McState.ARMING and mc.faults == 0 and kills == []


def test_a_flight_controller_state_is_named_with_fc_prefix() -> None:
    # GIVEN "raise:FC_FLYING": the flight controller's entry hook carries the injection, and
    # a same-named mission state does not fire it
    mc, _ = _companion(McConfig(inject_fault="raise:FC_FLYING"))
    mc.fc.on_enter(FcState.HOVERING)
    with pytest.raises(InjectedFault, match="injected fault in FC_FLYING"):
        mc.fc.on_enter(FcState.FLYING)
    # the flight controller that replaces it after the fault has the hook too, spent
    mc.fault(InjectedFault("x"), "test")
    assert mc.fc.on_enter is not None
    mc.fc.on_enter(FcState.FLYING)


def test_the_default_kill_hook_sigkills_its_own_process() -> None:
    # what "kill:STATE" does outside the tests: SIGKILL, which no handler can catch (the
    # supervisor then sees "killed by SIGKILL" and restarts the companion)
    import os
    import signal
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    code = ("from bambi_fw.companion.mission_controller import MissionController\n"
            "from tests.unit.test_companion_state_machines import FakeLink\n"
            "MissionController(FakeLink()).kill_hook()\n"
            "print('alive')\n")
    env = dict(os.environ, PYTHONPATH=str(root) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    r = subprocess.run([sys.executable, "-c", code], cwd=root, env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == -signal.SIGKILL, r.stderr
    assert "alive" not in r.stdout


# ---- obstacle data watched while flying -----------------------------------------------------------

@pytest.mark.parametrize("state", [McState.COVERAGE_FLIGHT, McState.REACHING_MISSION_START_POINT])
def test_obstacle_data_older_than_obstacle_stale_s_in_flight_is_one_warning_per_outage(state: McState) -> None:
    # GIVEN a companion flying (the flight controller idle, so nothing else happens)
    mc, link = _companion(McConfig(obstacle_stale_s=0.5))
    mc.state = state
    _in_air(link, pm.MISSION)
    st = link.state

    def at(t: float, last_obstacle: float) -> None:
        st.t_s, st.obstacle_t_s = t, last_obstacle
        mc.tick()

    # WHEN the last OBSTACLE_DISTANCE is exactly obstacle_stale_s old THEN it is not stale
    at(10.0, 9.5)
    assert mc.stale_obstacle_events == 0 and link.texts == []
    # WHEN it is older THEN one WARNING, counted once however long the outage lasts
    at(10.01, 9.5)
    at(10.5, 9.5)
    at(11.0, 9.5)
    assert mc.stale_obstacle_events == 1
    assert link.said == [(M.MAV_SEVERITY_WARNING, "BB obstacle data stale > 0.5 s")]
    # WHEN data comes back THEN "back" (INFO); a second outage is a second event
    at(11.02, 11.0)
    assert link.texts[-1] == "BB obstacle data back" and link.said[-1][0] == M.MAV_SEVERITY_INFO
    at(11.6, 11.0)
    assert mc.stale_obstacle_events == 2 and mc.status()["stale_obstacle_events"] == 2
    assert mc.state is state


def test_obstacle_data_is_not_watched_on_the_ground() -> None:
    mc, link = _companion(McConfig(obstacle_stale_s=0.5))
    _step(mc, link)
    assert mc.state is McState.READY
    link.state.obstacle_t_s = -100.0
    _step(mc, link, n=5)
    assert mc.stale_obstacle_events == 0 and not any("obstacle" in t for t in link.texts)


def test_data_back_after_landing_is_not_announced() -> None:
    # an outage that ends after the flight does not get a "back" from the ground
    mc, link = _companion(McConfig(obstacle_stale_s=0.5))
    mc.state = McState.COVERAGE_FLIGHT
    _in_air(link, pm.MISSION)
    link.state.t_s, link.state.obstacle_t_s = 10.0, 0.0
    mc.tick()
    assert mc.stale_obstacle_events == 1
    mc.state = McState.READY
    link.state.t_s, link.state.obstacle_t_s = 10.1, 10.1
    mc.tick()
    assert "BB obstacle data back" not in link.texts


def test_a_new_controller_is_a_first_start_with_nothing_counted() -> None:
    link = FakeLink()
    mc = MissionController(link)  # type: ignore[arg-type]
    assert mc.restart_reason is None and not mc.restarted
    status = mc.status()
    assert status["state"] == "INIT" and status["restarted"] is None and status["history"] == []
    assert all(status[k] == 0 for k in ("missions_completed", "aborts", "stale_obstacle_events", "denied",
                                        "faults", "failsafes", "mode_rerequests"))
    # a vehicle armed on the ground is a pilot's, not one to take over
    _on_ground(link)
    link.state.armed = True
    mc.tick()
    assert mc.state is McState.INIT and mc.failsafes == 0


def test_the_flight_controller_flies_the_configured_timings_also_after_a_fault() -> None:
    from bambi_fw.companion.flight_controller import FcConfig

    fc_cfg = FcConfig(first_points_s=0.75, mode_change_timeout_s=3.0)
    mc, _ = _companion(McConfig(fc=fc_cfg))
    assert mc.fc.cfg is fc_cfg
    mc.fault(RuntimeError("x"), "test")
    assert mc.fc.cfg is fc_cfg


def test_a_statustext_is_cut_at_50_characters() -> None:
    mc, link = _companion(restarted="killed by SIGKILL after a very long time in the air (3)")
    mc.tick()
    notice = next(t for t in link.texts if "restarted" in t)
    assert notice == "BB companion restarted: killed by SIGKILL after a "
    assert len(notice) == 50


def test_a_start_too_far_from_home_is_denied_with_a_warning() -> None:
    # GIVEN a ready companion with home known WHEN the orthophoto point is ~7.7 km east of home
    mc, link = _companion()
    _step(mc, link)
    link.inbox.append(Trigger(1.0, param4=Trigger(1.0).param4 + 0.1))
    mc.tick()
    # THEN DENIED naming the point (param3, its latitude, begins it), a WARNING, nothing started
    assert link.acks[-1] == (M.MAV_RESULT_DENIED, 3)
    assert link.said[-1][0] == M.MAV_SEVERITY_WARNING and link.texts[-1].startswith("BB denied")
    assert mc.state is McState.READY and mc.denied == 1


def test_a_fault_while_entering_the_failsafe_lands() -> None:
    mc, link = _companion()
    _in_air(link, pm.OFFBOARD)

    def broken(why: str) -> None:
        raise RuntimeError("failsafe broken")

    mc.enter_failsafe = broken  # type: ignore[method-assign]
    mc.fault(RuntimeError("first"), "test")
    assert mc.state is McState.FAILSAFE_LAND and link.modes_requested() == [pm.LAND]
    assert link.texts[-1] == "BB_FAILSAFE_LAND-fault entering failsafe"


def test_the_link_asks_for_a_large_receive_buffer() -> None:
    import socket as so

    from bambi_fw.companion.vehicle import VehicleLink
    from bambi_fw.mavlink.link import RCVBUF_BYTES

    s = so.socket(so.AF_INET, so.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    lk = VehicleLink(f"udpout:127.0.0.1:{s.getsockname()[1]}")
    try:
        plain = so.socket(so.AF_INET, so.SOCK_DGRAM)
        default = plain.getsockopt(so.SOL_SOCKET, so.SO_RCVBUF)
        plain.close()
        got = lk.conn.port.getsockopt(so.SOL_SOCKET, so.SO_RCVBUF)
        # Linux doubles the request and caps it at rmem_max
        cap = 2 * int(open("/proc/sys/net/core/rmem_max").read())
        if cap <= default:
            pytest.skip("net.core.rmem_max leaves no room above the default receive buffer")
        assert got == min(2 * RCVBUF_BYTES, cap) > default
    finally:
        lk.close()
        s.close()
