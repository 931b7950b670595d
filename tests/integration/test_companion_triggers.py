"""The 2720 trigger's answers over the real link: DENIED, TEMPORARILY_REJECTED, a stop, and an
abort by the ground station at a given state.

GIVEN the SITL (in this process) in lockstep with this test's client and the real companion
process (``bambi-fw companion --lockstep``)
WHEN the client sends a start with param1 = 2, a start, a second start while the companion is
taking off, a retry of the first start (confirmation 1), and a stop
THEN the companion answers DENIED, ACCEPTED, TEMPORARILY_REJECTED, ACCEPTED and ACCEPTED (the
answers the trigger protocol defines), the stop lands the vehicle (AUTO.LAND, not RTL: it is still taking
off) and it ends landed, disarmed and READY with no mission counted;
AND a ground station that aborts at COVERAGE_FLIGHT (run_ground_station(abort_at_state=...))
gets the vehicle back by AUTO.RTL, landed and disarmed, the mission not completed.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from bambi_fw.companion.mission_controller import decode_companion_mode
from bambi_fw.companion.vehicle import COMPANION_COMPONENT_ID
from bambi_fw.gcs import TriggerParams
from bambi_fw.gcs.mission import MissionConfig, fly_mission
from bambi_fw.gcs.station import connect
from bambi_fw.mavlink import px4_modes as pm
from bambi_fw.mavlink.dialect import dialect
from bambi_fw.sitl import Sitl, SitlConfig
from bambi_fw.sitl.pacing import answer_steps

from ..lockstep import FAST_PARAMS, GOOD, small_field

M = dialect()
WAIT_S = 120.0  # wall bound of each wait (a hang), not a timing


def _read_until(c: Any, pred: Any, seen: list[Any], timeout_s: float = WAIT_S) -> Any:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        m = c.recv_match(blocking=True, timeout=0.05)
        if m is None:
            continue
        seen.append(m)
        if pred(m):
            return m
    return None


def _companion_state(m: Any) -> str | None:
    if m.get_type() == "HEARTBEAT" and (m.get_srcSystem(), m.get_srcComponent()) == (1, COMPANION_COMPONENT_ID):
        st, _ = decode_companion_mode(m.custom_mode)
        return st.value if st is not None else None
    return None


def test_denied_rejected_and_stop_on_the_real_link(tmp_path: Path) -> None:
    field = small_field(tmp_path / "field.geojson")
    sitl = Sitl(SitlConfig(connect="udpin:127.0.0.1:0", speed=8.0, world="empty", params=FAST_PARAMS,
                           max_wall_s=600, lockstep=True))
    sitl.start()
    comp = subprocess.Popen([sys.executable, "-m", "bambi_fw", "companion", "--connect", sitl.url, "--field",
                             str(field), "--max-wall-s", "500", "--json", "--lockstep", "--no-supervise"],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    c = connect(sitl.url)
    answer_steps(c)
    seen: list[Any] = []

    def trigger(params: list[float], confirmation: int = 0) -> int:
        c.mav.command_long_send(1, COMPANION_COMPONENT_ID, M.MAV_CMD_BAMBI_START_STOP_MISSION, confirmation,
                                *params)
        ack = _read_until(c, lambda m: m.get_type() == "COMMAND_ACK"
                          and m.command == M.MAV_CMD_BAMBI_START_STOP_MISSION, seen)
        assert ack is not None, "no COMMAND_ACK for the trigger"
        return int(ack.result)

    try:
        c.mav.heartbeat_send(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        assert _read_until(c, lambda m: _companion_state(m) == "READY", seen), "companion never READY"
        bad = GOOD.params(True)
        bad[0] = 2.0
        assert trigger(bad) == M.MAV_RESULT_DENIED
        assert trigger(GOOD.params(True)) == M.MAV_RESULT_ACCEPTED
        assert _read_until(c, lambda m: _companion_state(m) == "TAKING_OFF", seen), "never TAKING_OFF"
        assert trigger(GOOD.params(True)) == M.MAV_RESULT_TEMPORARILY_REJECTED
        # a retry of the accepted start (its ACK lost, say) is answered as the start was
        assert trigger(GOOD.params(True), confirmation=1) == M.MAV_RESULT_ACCEPTED
        assert trigger(GOOD.params(False)) == M.MAV_RESULT_ACCEPTED
        assert _read_until(c, lambda m: _companion_state(m) == "LANDING", seen), "the stop did not land"
        assert _read_until(c, lambda m: _companion_state(m) == "READY" and not sitl.armed, seen), "not back to READY"
        modes = [pm.Px4Mode.from_custom_mode(m.custom_mode) for m in seen if m.get_type() == "HEARTBEAT"
                 and (m.get_srcSystem(), m.get_srcComponent()) == (1, 1)]
        assert pm.LAND in modes and pm.RTL not in modes
        assert sitl.sim is None and not sitl.armed
    finally:
        c.close()
        if comp.poll() is None:
            comp.terminate()
        out, _ = comp.communicate(timeout=30)
        sitl.stop()
    status = json.loads(out.strip().splitlines()[-1])
    assert status["missions_completed"] == 0 and status["aborts"] == 1 and status["state"] == "READY"


def test_ground_station_abort_at_coverage_flight_returns_home(tmp_path: Path) -> None:
    cfg = MissionConfig(out=tmp_path, speed=10.0, world="empty", field_path=small_field(tmp_path / "field.geojson"),
                        trigger=TriggerParams(takeoff_alt_m=10.0, ortho_lat_deg=GOOD.ortho_lat_deg,
                                              ortho_lon_deg=GOOD.ortho_lon_deg, ortho_alt_amsl_m=GOOD.ortho_alt_amsl_m,
                                              scan_alt_m=10.0),
                        timeout_s=400.0, abort_at_state="COVERAGE_FLIGHT", lockstep=True)
    s = fly_mission(cfg)
    states = [st for _, st in s["states"]]
    assert "COVERAGE_FLIGHT" in states and states[-2:] == ["MISSION_CANCELLING_RTL", "READY"]
    assert not s["completed"] and s["landed_disarmed"]
    assert "AUTO.RTL" in [m for _, m in s["modes"]]
    assert s["companion"]["aborts"] == 1 and s["companion"]["missions_completed"] == 0
