"""MAVSDK 4.1 (the native binding, in process) against the patched PX4 SITL.

arm -> takeoff -> HOLD -> OFFBOARD square (6 m) -> mission upload (4 items) and start ->
mission finished -> RTL -> touchdown and auto-disarm. Each step records its wall time and the
vehicle's state, and the flight fails at the first step that does not happen in time.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any, Callable

from bambi_fw.px4.launcher import Px4Sitl


def _wait(pred: Callable[[], Any], timeout_s: float, what: str) -> Any:
    deadline = time.monotonic() + timeout_s
    last_exc: Exception | None = None
    while time.monotonic() < deadline:
        try:
            v = pred()
            if v:
                return v
        except Exception as exc:  # telemetry not yet received
            last_exc = exc
        time.sleep(0.05)
    raise TimeoutError(f"timed out after {timeout_s:.0f} s waiting for {what}"
                       + (f" (last error {last_exc!r})" if last_exc else ""))


def fly(out: Path, speed: float = 4.0, square_m: float = 6.0, alt_m: float = 5.0) -> dict[str, Any]:
    from mavsdk import ComponentType, Configuration, Mavsdk
    from mavsdk.plugins.action import Action
    from mavsdk.plugins.mission import Mission, MissionItem, MissionPlan
    from mavsdk.plugins.offboard import Offboard, PositionNedYaw
    from mavsdk.plugins.telemetry import FlightMode, LandedState, Telemetry

    out = Path(out)
    steps: list[dict[str, Any]] = []
    res: dict[str, Any] = {"ok": False, "mavsdk": __import__("mavsdk").__version__, "steps": steps}
    tw = lambda s: max(5.0, s / speed + 10.0)  # noqa: E731  PX4 seconds -> a wall-clock bound
    px4 = Px4Sitl(workdir=out / "px4", speed=speed, params={"BF_EN": 1})
    px4.start()
    m = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    t0 = time.monotonic()

    def step(name: str, **kw: Any) -> None:
        steps.append({"step": name, "wall_s": round(time.monotonic() - t0, 2), **kw})

    try:
        m.add_any_connection(px4.ports.mavsdk_url)
        system = m.first_autopilot(20.0)
        if system is None:
            raise TimeoutError("MAVSDK found no autopilot")
        action, offboard, telem, mission = Action(system), Offboard(system), Telemetry(system), Mission(system)
        step("connected")
        _wait(lambda: telem.health_all_ok(), tw(60), "PX4 health all ok (estimator converged)")
        step("healthy")
        _wait(lambda: _try(action.arm), tw(20), "arm accepted")
        _wait(telem.armed, tw(5), "armed")
        step("armed")
        action.set_takeoff_altitude(alt_m)
        action.takeoff()
        _wait(lambda: -telem.position_velocity_ned().position.down_m > alt_m - 0.5, tw(40), f"take-off to {alt_m} m")
        step("takeoff", alt_m=round(-telem.position_velocity_ned().position.down_m, 2))
        _wait(lambda: telem.flight_mode() == FlightMode.HOLD, tw(20), "HOLD after take-off")
        p0 = telem.position_velocity_ned().position
        z = p0.down_m
        offboard.set_position_ned(PositionNedYaw(p0.north_m, p0.east_m, z, 0.0))
        offboard.start()
        _wait(lambda: telem.flight_mode() == FlightMode.OFFBOARD, tw(5), "OFFBOARD")
        step("offboard")
        corners = [(square_m, 0.0), (square_m, square_m), (0.0, square_m), (0.0, 0.0)]
        worst = 0.0
        for n, e in corners:
            n1, e1 = p0.north_m + n, p0.east_m + e
            offboard.set_position_ned(PositionNedYaw(n1, e1, z, 0.0))

            def near(n1: float = n1, e1: float = e1) -> bool:
                p = telem.position_velocity_ned().position
                return math.hypot(p.north_m - n1, p.east_m - e1) < 0.3 and abs(p.down_m - z) < 0.3

            _wait(near, tw(30), f"corner ({n}, {e})")
            p = telem.position_velocity_ned().position
            worst = max(worst, math.hypot(p.north_m - n1, p.east_m - e1))
        step("offboard_square", corners=len(corners), worst_corner_error_m=round(worst, 3))
        action.hold()
        _wait(lambda: telem.flight_mode() == FlightMode.HOLD, tw(5), "HOLD before the mission")
        offboard.stop()
        home = telem.position()
        dlat = 15.0 / 111_320.0
        dlon = 15.0 / (111_320.0 * math.cos(math.radians(home.latitude_deg)))
        pts = [(dlat, 0.0), (dlat, dlon), (0.0, dlon), (0.0, 0.0)]
        items = [MissionItem(latitude_deg=home.latitude_deg + a, longitude_deg=home.longitude_deg + b,
                             relative_altitude_m=alt_m + 2.0, speed_m_s=4.0, is_fly_through=True,
                             gimbal_pitch_deg=float("nan"), gimbal_yaw_deg=float("nan"),
                             camera_action=MissionItem.CameraAction.NONE, loiter_time_s=float("nan"),
                             camera_photo_interval_s=float("nan"), acceptance_radius_m=1.0, yaw_deg=float("nan"),
                             camera_photo_distance_m=float("nan"), vehicle_action=MissionItem.VehicleAction.NONE)
                 for a, b in pts]
        mission.upload_mission(MissionPlan(items))
        step("mission_uploaded", items=len(items))
        # PX4 checks the uploaded mission asynchronously: the mode switch is refused until it is valid

        def started() -> bool:
            if telem.flight_mode() == FlightMode.MISSION:
                return True
            _try(mission.start_mission)
            time.sleep(0.3)
            return telem.flight_mode() == FlightMode.MISSION

        _wait(started, tw(20), "MISSION mode")
        _wait(mission.is_mission_finished, tw(120), "mission finished")
        prog = mission.mission_progress()
        step("mission_finished", current=prog.current, total=prog.total)
        action.return_to_launch()
        _wait(lambda: telem.flight_mode() == FlightMode.RETURN_TO_LAUNCH, tw(5), "RTL mode")
        step("rtl")
        _wait(lambda: telem.landed_state() == LandedState.ON_GROUND, tw(120), "touchdown after RTL")
        _wait(lambda: not telem.armed(), tw(30), "auto-disarm")
        p = telem.position_velocity_ned().position
        step("landed_disarmed", dist_from_home_m=round(math.hypot(p.north_m, p.east_m), 2))
        res["ok"] = True
    except Exception as exc:
        res["error"] = f"{type(exc).__name__}: {exc}"
    finally:
        m.destroy()
        px4.stop()
    res["wall_s"] = round(time.monotonic() - t0, 1)
    res["ulog"] = [str(p) for p in px4.ulog_files()]
    out.mkdir(parents=True, exist_ok=True)
    (out / "mavsdk.json").write_text(json.dumps(res, indent=2, default=str))
    return res


def _try(f: Callable[[], Any]) -> bool:
    try:
        f()
        return True
    except Exception:
        time.sleep(0.5)
        return False
