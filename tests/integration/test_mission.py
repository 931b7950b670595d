"""The whole mission through MAVLink: SITL, companion and ground station as separate processes.

GIVEN a small field (40 m x 30 m, 25 m east of home) and the SITL on an OS-assigned port, in
lockstep with the companion (at most 10x)
WHEN the ground station sends MAV_CMD_BAMBI_START_STOP_MISSION (2720) to the companion
THEN it is ACKed, the companion walks the mission states to the landing, the vehicle ends
landed and disarmed, tracking over the coverage flight is recorded, and the SITL's ULog is
readable by pyulog with the four required topics.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from bambi_fw.coverage import Field
from bambi_fw.gcs import TriggerParams
from bambi_fw.gcs.mission import MissionConfig, fly_mission
from bambi_fw.geo import LocalTangentPlane
from bambi_fw.mavlink.sitl import DEFAULT_HOME


EXPECTED = ["READY", "ARMING", "TAKING_OFF", "CHANGING_TO_AUTO_MODE", "STARTING_PHOTO_MISSION",
            "REACHING_MISSION_START_POINT", "TAKING_ORTHO_PHOTO", "GENERATING_BOUNDARY",
            "COVERAGE_PATH_PLANNING", "GENERATING_TRAJECTORY", "COVERAGE_FLIGHT", "LANDING", "READY"]


def small_field(path: Path) -> Path:
    ltp = LocalTangentPlane(*DEFAULT_HOME)
    en = np.array([[25, -20], [55, -20], [55, 20], [25, 20], [25, -20]], float)
    lat, lon, _ = ltp.from_enu(np.column_stack([en, np.zeros(len(en))]))
    path.write_text(json.dumps(Field.from_lonlat(np.column_stack([lon, lat])).to_geojson()))
    return path


@pytest.fixture(scope="module")
def mission(tmp_path_factory: pytest.TempPathFactory) -> dict:
    d = tmp_path_factory.mktemp("mission")
    cfg = MissionConfig(out=d, speed=10.0, world="house", field_path=small_field(d / "field.geojson"),
                        trigger=TriggerParams(takeoff_alt_m=10.0, ortho_lat_deg=46.452895,
                                              ortho_lon_deg=11.4912, ortho_alt_amsl_m=1455.0, scan_alt_m=10.0),
                        timeout_s=400.0, lockstep=True)
    s = fly_mission(cfg)
    s["_dir"] = d
    return s


def test_mission_completes_and_lands(mission: dict) -> None:
    assert mission["ack_result"] == 0  # MAV_RESULT_ACCEPTED
    assert [st for _, st in mission["states"]] == EXPECTED
    assert mission["completed"] and mission["landed_disarmed"]
    modes = [m for _, m in mission["modes"]]
    for m in ("AUTO.TAKEOFF", "AUTO.MISSION", "OFFBOARD", "AUTO.LAND"):
        assert m in modes
    # in lockstep a scheduling stall of the companion stops simulated time instead of starving
    # the setpoint stream: COM_OF_LOSS_T never trips, and the companion saw no loss
    assert mission["sitl"]["offboard_failsafes"] == 0 == mission["companion"]["fc"]["offboard_losses"]
    assert mission["sitl"]["lockstep_steps"] > 1000 and mission["sitl"]["lockstep_dropped"] == 0


def test_mission_tracking_recorded(mission: dict) -> None:
    tw, tl = mission["tracking_wire"], mission["tracking_sitl_log"]
    assert tw["n"] > 1000 and tl["n"] > 1000
    # loose sanity bounds only (the flight itself is the result): no divergence
    assert tw["max_m"] < 3.0 and tl["max_m"] < 3.0
    assert mission["obstacle_messages"] > 100


def test_mission_logs(mission: dict) -> None:
    pyulog = pytest.importorskip("pyulog")
    d: Path = mission["_dir"]
    u = pyulog.ULog(str(d / "sitl.ulg"))
    names = {x.name for x in u.data_list}
    for t in ("vehicle_local_position", "vehicle_local_position_setpoint", "obstacle_distance",
              "vehicle_collision_avoidance_thrust"):
        assert t in names
    lp = u.get_dataset("vehicle_local_position").data
    assert np.min(lp["z"]) < -9.0  # flew at the scanning altitude (NED, up is negative)
    assert u.initial_parameters["COM_OF_LOSS_T"] == pytest.approx(1.0)
    assert any("Landing detected" in m.message for m in u.logged_messages)
    assert (d / "sitl.csv").stat().st_size > 0
    from pymavlink import mavutil

    tlog = mavutil.mavlink_connection(str(d / "sitl.tlog"))
    # the tlog holds what the SITL received too (the companion's and the ground station's
    # heartbeats): take the autopilot's own, system 1 component 1
    m = tlog.recv_match(type="HEARTBEAT")
    while m is not None and (m.get_srcSystem(), m.get_srcComponent()) != (1, 1):
        m = tlog.recv_match(type="HEARTBEAT")
    assert m is not None and m.autopilot == 12  # MAV_AUTOPILOT_PX4
    assert (d / "report.md").exists()
