"""MAVSDK (the native binding, in-process) flies our SITL: arm, take off, offboard square, land.

GIVEN a SITL bound to 127.0.0.1 on an OS-assigned port, at 5x real time
WHEN MAVSDK connects, arms, takes off, starts OFFBOARD and flies a 6 m square, then lands
THEN each corner is reached, the flight mode reads OFFBOARD then LAND, and it ends disarmed on the ground.
"""

from __future__ import annotations

import math
import time
from typing import Any, Callable

import pytest

mavsdk = pytest.importorskip("mavsdk", reason="MAVSDK (pip install mavsdk) is needed for this test")

from mavsdk import ComponentType, Configuration, Mavsdk  # noqa: E402
from mavsdk.plugins.action import Action  # noqa: E402
from mavsdk.plugins.offboard import Offboard, PositionNedYaw  # noqa: E402
from mavsdk.plugins.telemetry import FlightMode, LandedState, Telemetry  # noqa: E402

from bambi_fw.sitl import Px4Params, Sitl, SitlConfig  # noqa: E402

# mavsdk_server is a real-time process (its offboard stream is 20 Hz of wall time) that does not
# answer lockstep steps, so these runs are paced by the wall clock. Nothing here is timed in
# simulated time (the OFFBOARD loss timing is test_sitl_faults.py's, in lockstep); what a
# stall could do is starve the setpoint stream, so the loss timeout is 10 s of simulated time
# (2 s of wall time at 5x) and the waits bound a hang only.


SPEED = 5.0


#: the waits below are the wall time each step takes unloaded; they bound a hang, so a loaded
#: machine gets this many times as long
WAIT_SCALE = 3.0


def wait_for(pred: Callable[[], Any], timeout_s: float, what: str) -> Any:
    timeout_s *= WAIT_SCALE
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        v = pred()
        if v:
            return v
        time.sleep(0.02)
    raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")


@pytest.fixture
def sitl(tmp_path: Any) -> Any:
    s = Sitl(SitlConfig(connect="udpin:127.0.0.1:0", speed=SPEED, world="empty", max_wall_s=180,
                        out_dir=tmp_path, params=Px4Params(COM_OF_LOSS_T=10.0)))
    s.start()
    yield s
    s.stop()


def test_mavsdk_offboard_square(sitl: Sitl) -> None:
    m = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    try:
        m.add_any_connection(f"udpout://127.0.0.1:{sitl.port}")
        system = m.first_autopilot(10.0)
        assert system is not None, "MAVSDK found no autopilot"
        action, offboard, telem = Action(system), Offboard(system), Telemetry(system)

        wait_for(lambda: telem.landed_state() == LandedState.ON_GROUND, 10, "landed state ON_GROUND")
        action.arm()
        wait_for(telem.armed, 5, "armed")
        action.takeoff()
        wait_for(lambda: -telem.position_velocity_ned().position.down_m > 2.0, 20, "take-off above 2 m")
        wait_for(lambda: telem.flight_mode() == FlightMode.HOLD, 20, "HOLD after take-off")

        z = -3.0
        offboard.set_position_ned(PositionNedYaw(0.0, 0.0, z, 0.0))
        offboard.start()
        wait_for(lambda: telem.flight_mode() == FlightMode.OFFBOARD, 5, "flight mode OFFBOARD")
        corners = [(6.0, 0.0), (6.0, 6.0), (0.0, 6.0), (0.0, 0.0)]
        reached = []
        for n, e in corners:
            offboard.set_position_ned(PositionNedYaw(n, e, z, 0.0))

            def near(n: float = n, e: float = e) -> bool:
                p = telem.position_velocity_ned().position
                return math.hypot(p.north_m - n, p.east_m - e) < 0.3 and abs(p.down_m - z) < 0.3

            wait_for(near, 20, f"corner ({n}, {e})")
            reached.append((n, e))
        assert reached == corners
        assert sitl.stats.setpoints_accepted > 20
        assert sitl.stats.offboard_failsafes == 0

        action.land()
        wait_for(lambda: telem.flight_mode() == FlightMode.LAND, 5, "flight mode LAND")
        wait_for(lambda: telem.landed_state() == LandedState.ON_GROUND, 30, "touchdown")
        wait_for(lambda: not telem.armed(), 10, "auto-disarm")
        assert sitl.stats.exit == "RUNNING"
    finally:
        m.destroy()


def test_mavsdk_canonical_mission_from_the_ground(tmp_path: Any) -> None:
    """MAVSDK's mission example: upload waypoints (speed, gimbal, a photo, return after the
    mission), arm() and start_mission() on the ground: PX4 takes off and flies it; so must we.

    GIVEN the SITL on the ground, WHEN MAVSDK uploads and starts the mission, THEN every item is
    flown (progress reaches the total), the gimbal and camera items are executed, the vehicle
    returns, lands and disarms."""
    from bambi_fw.geo import LocalTangentPlane
    from mavsdk.plugins.mission import Mission, MissionItem, MissionPlan

    cfg = SitlConfig(connect="udpin:127.0.0.1:0", speed=SPEED, world="empty", max_wall_s=180,
                     params=Px4Params(RTL_RETURN_ALT=8.0, MPC_LAND_SPEED=2.0, COM_DISARM_LAND=1.0))
    sitl = Sitl(cfg)
    sitl.start()
    m = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    try:
        m.add_any_connection(f"udpout://127.0.0.1:{sitl.port}")
        system = m.first_autopilot(10.0)
        assert system is not None
        action, mission, telem = Action(system), Mission(system), Telemetry(system)
        wait_for(lambda: telem.landed_state() == LandedState.ON_GROUND, 10, "on the ground")
        ltp = LocalTangentPlane(*cfg.home)

        def item(n: float, e: float, photo: bool) -> MissionItem:
            lat, lon, _ = ltp.from_ned([n, e, 0.0])
            return MissionItem(float(lat[0]), float(lon[0]), 8.0, 5.0, True, -45.0, 30.0,
                               MissionItem.CameraAction.TAKE_PHOTO if photo else MissionItem.CameraAction.NONE,
                               float("nan"), float("nan"), 1.0, float("nan"), float("nan"),
                               MissionItem.VehicleAction.NONE)

        plan = MissionPlan([item(10.0, 0.0, False), item(10.0, 10.0, True), item(0.0, 10.0, False)])
        mission.set_return_to_launch_after_mission(True)
        mission.upload_mission(plan)
        action.arm()
        wait_for(telem.armed, 5, "armed")
        mission.start_mission()
        wait_for(telem.in_air, 20, "in the air")

        def finished() -> bool:
            p = mission.mission_progress()
            return p.total > 0 and p.current == p.total

        wait_for(finished, 60, "mission progress at its total")
        wait_for(lambda: telem.landed_state() == LandedState.ON_GROUND, 60, "landed after the return")
        wait_for(lambda: not telem.armed(), 10, "auto-disarm")
        pl = sitl.mission.payload
        assert pl.gimbal_commands >= 1 and pl.captures_started >= 1
        assert sitl.stats.exit == "RUNNING" and sitl.stats.commands.get("MAV_CMD_DO_SET_MODE", 0) >= 1
    finally:
        m.destroy()
        sitl.stop()
