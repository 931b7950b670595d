"""MissionController's planning, trajectory, orthophoto arrival and failsafe, in one process.

* return_leg(): the knee low_leg_m before home, at the returning altitude, checked against
  hand-computed points (and the cases where the leg is a single point);
* _plan(): the camera the trigger asks for (footprint_min_m = the footprint's smaller side,
  the 45:37 shape of the default camera), lanes at the scanning altitude about
  GPS_GLOBAL_ORIGIN, the configured turn and field file; a bad field cancels with RTL;
* _trajectory(): from the vehicle's position through every lane point to home at the returning
  altitude (home offset from the origin by a known NED vector), level over the last
  low_return_leg_m, within speed / acceleration / jerk limits, drag feed-forward added,
  streamed by the flight controller;
* _at_ortho_point(): at rest within 1 m of the orthophoto point (and only in AUTO.MISSION);
* the failsafe states (McConfig and enter_failsafe's docstring): hold, then RTL, RTL refused
  or too long -> LAND, LAND insisted on, disarm on the ground, INIT once disarmed, and a
  fault inside the failsafe -> LAND.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from bambi_fw.companion.flight_controller import FcState
from bambi_fw.companion.mission_controller import McConfig, McState, MissionController, decode_companion_mode, \
    return_leg
from bambi_fw.companion.trigger import MissionTrigger
from bambi_fw.geo import LocalTangentPlane
from bambi_fw.mavlink import px4_modes as pm
from bambi_fw.mavlink.dialect import dialect
from bambi_fw.sim import VehicleParams
from tests.unit.test_companion_state_machines import FakeLink

M = dialect()
#: the GPS_GLOBAL_ORIGIN of these tests: the sample field's SITL home
ORIGIN = (46.452895, 11.490920, 500.0)
CMD_ARM_DISARM = 400
SEV_CRITICAL = 2


@dataclass
class Link(FakeLink):
    """FakeLink that also keeps each STATUSTEXT's severity."""

    severities: list[tuple[int, str]] = field(default_factory=list)

    def statustext(self, severity: int, text: str) -> None:
        super().statustext(severity, text)
        self.severities.append((int(severity), text))


def _lla(ned: tuple[float, float, float]) -> tuple[float, float, float]:
    lat, lon, alt = LocalTangentPlane(*ORIGIN).from_ned(np.array(ned, float))
    return float(lat[0]), float(lon[0]), float(alt[0])


def _trigger(takeoff: float = 10.0, scan: float = 15.0, foot: float = 0.0,
             ortho_ned: tuple[float, float, float] = (30.0, -20.0, -15.0)) -> MissionTrigger:
    lat, lon, alt = _lla(ortho_ned)
    return MissionTrigger(True, takeoff, lat, lon, alt, scan, foot)


def _flying(cfg: McConfig | None = None, state: McState = McState.COVERAGE_PATH_PLANNING,
            trig: MissionTrigger | None = None) -> tuple[MissionController, Link]:
    link = Link()
    st = link.state
    st.heartbeat_wall, st.landed_state, st.armed = 0.0, 2, True  # in air
    st.home = st.origin = ORIGIN
    st.lat_deg, st.lon_deg, st.alt_amsl_m = ORIGIN
    st.pos_ned, st.vel_ned, st.mode, st.t_s = np.array([5.0, 3.0, -10.0]), np.zeros(3), pm.MISSION, 100.0
    mc = MissionController(link, cfg or McConfig())  # type: ignore[arg-type]
    mc.trigger = trig or _trigger()
    mc.state = state
    return mc, link


def _tick(mc: MissionController, link: Link, dt: float = 0.25, n: int = 1) -> None:
    for _ in range(n):
        link.state.t_s += dt
        mc.tick()


# ---- return_leg ---------------------------------------------------------------------------------

@pytest.mark.parametrize("last, home, low, expected", [
    # north-south: the knee 60 m north of home, at home's (returning) altitude
    ((100.0, 0.0, -30.0), (0.0, 0.0, -10.0), 60.0, [(60.0, 0.0, -10.0), (0.0, 0.0, -10.0)]),
    # a 3-4-5 diagonal through the origin: 100 m long, the knee 50 m before home = (0, 0)
    ((30.0, 40.0, -25.0), (-30.0, -40.0, -10.0), 50.0, [(0.0, 0.0, -10.0), (-30.0, -40.0, -10.0)]),
    # climbing back (home higher up than the lanes is allowed too)
    ((0.0, -80.0, -5.0), (0.0, 20.0, -12.0), 25.0, [(0.0, -5.0, -12.0), (0.0, 20.0, -12.0)]),
    # just longer than low_leg_m + 1: still a knee, 38.9 m before home
    ((40.0, 0.0, -30.0), (0.0, 0.0, -10.0), 38.9, [(38.9, 0.0, -10.0), (0.0, 0.0, -10.0)]),
    ((40.0, 0.0, -30.0), (0.0, 0.0, -10.0), 38.0, [(38.0, 0.0, -10.0), (0.0, 0.0, -10.0)]),
    # an altitude change of exactly 5 cm is not level
    ((100.0, 0.0, 0.05), (0.0, 0.0, 0.0), 60.0, [(60.0, 0.0, 0.0), (0.0, 0.0, 0.0)]),
    ((100.0, 0.0, -10.5), (0.0, 0.0, -10.0), 60.0, [(60.0, 0.0, -10.0), (0.0, 0.0, -10.0)]),
])
def test_return_leg_has_its_knee_low_leg_m_before_home(last: Any, home: Any, low: float, expected: Any) -> None:
    got = return_leg(np.array(last), np.array(home), low)
    np.testing.assert_allclose(got, np.array(expected), atol=1e-9)


@pytest.mark.parametrize("last, home, low", [
    ((40.0, 0.0, -30.0), (0.0, 0.0, -10.0), 39.0),     # 40 m = low_leg_m + 1: no room for a knee
    ((10.0, 10.0, -30.0), (0.0, 0.0, -10.0), 60.0),    # shorter than low_leg_m
    ((100.0, 0.0, -10.04), (0.0, 0.0, -10.0), 60.0),   # level (< 5 cm): nothing to descend
    ((300.0, -200.0, -10.0), (0.0, 0.0, -10.0), 60.0),
])
def test_return_leg_is_home_alone_when_short_or_level(last: Any, home: Any, low: float) -> None:
    got = return_leg(np.array(last), np.array(home), low)
    np.testing.assert_allclose(got, np.array([home]), atol=1e-12)


def test_return_leg_takes_lists() -> None:
    np.testing.assert_allclose(return_leg([100.0, 0.0, -30.0], [0.0, 0.0, -10.0], 60.0),
                               [(60.0, 0.0, -10.0), (0.0, 0.0, -10.0)])


# ---- _plan -------------------------------------------------------------------------------------------

def _square_field(tmp_path: Path, north: tuple[float, float], east: tuple[float, float]) -> Path:
    corners = [(north[0], east[0]), (north[0], east[1]), (north[1], east[1]), (north[1], east[0]),
               (north[0], east[0])]
    ring = []
    for n, e in corners:
        lat, lon, _ = _lla((n, e, 0.0))
        ring.append([lon, lat])
    p = tmp_path / "field.geojson"
    p.write_text(json.dumps({"type": "Polygon", "coordinates": [ring]}))
    return p


def _lanes(mc: MissionController) -> np.ndarray:
    path = mc.path
    on = np.zeros(len(path.waypoints_ned), bool)
    on[:-1] |= path.segment_is_lane
    on[1:] |= path.segment_is_lane
    return np.asarray(path.waypoints_ned)[on]


@pytest.mark.parametrize("turn", ["arc", "corner"])
@pytest.mark.parametrize("scan", [12.0, 20.0])
def test_plan_with_the_default_camera_flies_lanes_at_scanning_altitude(turn: str, scan: float) -> None:
    mc, link = _flying(McConfig(turn=turn), trig=_trigger(scan=scan, foot=0.0))
    mc.tick()
    assert mc.state is McState.GENERATING_TRAJECTORY
    p = mc.path
    # default camera 45 x 37 deg: footprint 2 h tan(fov / 2), 20 % side overlap
    assert p.swath_width_m == pytest.approx(2 * scan * math.tan(math.radians(22.5)))
    assert p.footprint_length_m == pytest.approx(2 * scan * math.tan(math.radians(18.5)))
    assert p.lane_spacing_m == pytest.approx(0.8 * 2 * scan * math.tan(math.radians(22.5)))
    assert p.turn == turn
    # the frame is the local tangent plane about GPS_GLOBAL_ORIGIN: flat ground at the origin
    assert p.origin.origin == pytest.approx(ORIGIN)
    np.testing.assert_allclose(_lanes(mc)[:, 2], -scan)
    assert link.texts[-1] == f"BB_GENERATING_TRAJECTORY-{p.n_lanes} lanes"


@pytest.mark.parametrize("foot, scan", [(8.0, 10.0), (20.0, 15.0), (1.0, 4.0)])
def test_plan_footprint_min_is_the_smaller_footprint_side(tmp_path: Path, foot: float, scan: float) -> None:
    fld = _square_field(tmp_path, (20.0, 60.0), (-30.0, 10.0))
    mc, _link = _flying(McConfig(field_path=fld), trig=_trigger(scan=scan, foot=foot))
    mc.tick()
    assert mc.state is McState.GENERATING_TRAJECTORY
    p = mc.path
    vfov = 2 * math.atan(foot / (2 * scan))          # along track: exactly the asked footprint
    hfov = vfov * 45.0 / 37.0                         # the default camera's shape
    assert p.footprint_length_m == pytest.approx(foot)
    assert p.swath_width_m == pytest.approx(2 * scan * math.tan(hfov / 2))
    np.testing.assert_allclose(_lanes(mc)[:, 2], -scan)


def test_plan_covers_the_field_of_the_file(tmp_path: Path) -> None:
    fld = _square_field(tmp_path, (20.0, 60.0), (-30.0, 10.0))
    mc, _link = _flying(McConfig(field_path=fld), trig=_trigger(scan=10.0))
    mc.tick()
    assert mc.state is McState.GENERATING_TRAJECTORY
    assert mc.path.field_en.area == pytest.approx(40.0 * 40.0, rel=0.01)
    lanes = _lanes(mc)
    assert lanes[:, 0].min() > 20.0 - 5 and lanes[:, 0].max() < 60.0 + 5
    assert lanes[:, 1].min() > -30.0 - 5 and lanes[:, 1].max() < 10.0 + 5


def test_plan_of_an_unreadable_field_cancels_with_rtl(tmp_path: Path) -> None:
    mc, link = _flying(McConfig(field_path=tmp_path / "missing.geojson"))
    mc.tick()
    assert mc.state is McState.MISSION_CANCELLING_RTL and mc.faults == 0
    assert link.modes_requested() == [pm.RTL]
    refusal = [t for t in link.texts if t.startswith("BB planning failed: ")]
    assert len(refusal) == 1 and "NoneType" not in refusal[0] and len(refusal[0]) > len("BB planning failed: ")


def test_plan_without_a_gps_origin_is_a_fault_not_a_plan() -> None:
    mc, link = _flying()
    link.state.origin = None
    mc.tick()
    assert mc.faults == 1 and mc.path is None
    assert mc.state is McState.FAILSAFE_HOLD


# ---- _trajectory -------------------------------------------------------------------------------------

#: lane points, each turn a reversal (flown as a stop, so the trajectory passes through them);
#: the first and last waypoints of a plan are its transit points, far away here
BODY = np.array([[-20.0, 2.0, -15.0], [50.0, 5.0, -15.0], [10.0, 10.0, -15.0], [11.0, 10.0, -15.0],
                 [-30.0, 10.0, -15.0]])
FAR = np.array([[900.0, 900.0, -15.0]])
HOME_NED = (70.0, 14.0, -2.0)  #: home about the origin (NED m); the return leg reverses too


def _traj_mc(cfg: McConfig, home: tuple[float, float, float] | None, pos: Any = (5.0, 3.0, -10.0),
             takeoff: float = 8.0) -> tuple[MissionController, Link]:
    mc, link = _flying(cfg, McState.GENERATING_TRAJECTORY, _trigger(takeoff=takeoff))
    link.state.home = home
    link.state.pos_ned = np.array(pos, float)
    mc.path = SimpleNamespace(waypoints_ned=np.vstack([FAR, BODY, FAR]).tolist())
    return mc, link


def _min_dist(traj: Any, p: Any) -> float:
    return float(np.min(np.linalg.norm(traj.pos_ned - np.asarray(p, float), axis=1)))


@pytest.mark.parametrize("home_known", [True, False])
def test_trajectory_goes_from_the_vehicle_through_the_lanes_to_home_at_return_altitude(home_known: bool) -> None:
    cfg = McConfig(speed_m_s=3.0, a_max_m_s2=2.0, j_max_m_s3=3.0, rate_hz=25.0, low_return_leg_m=20.0)
    home = _lla(HOME_NED) if home_known else None
    mc, link = _traj_mc(cfg, home, takeoff=8.0)
    mc.tick()
    assert mc.state is McState.COVERAGE_FLIGHT
    tr = mc.trajectory
    home_ned = np.array(HOME_NED) if home_known else np.zeros(3)  # no home: the origin
    ret = home_ned - np.array([0.0, 0.0, 8.0])  # returning altitude = take-off altitude above home
    np.testing.assert_allclose(tr.pos_ned[0], [5.0, 3.0, -10.0], atol=1e-6)
    np.testing.assert_allclose(tr.pos_ned[-1], ret, atol=1e-6)
    for p in BODY:
        assert _min_dist(tr, p) < 1e-3
    # never out to the plan's transit points
    assert np.max(np.linalg.norm(tr.pos_ned[:, :2], axis=1)) < 120.0
    # the return leg: on the straight line from the last lane end to home, level and at the
    # returning altitude over its last low_return_leg_m
    last = BODY[-1]
    k0 = int(np.argmin(np.linalg.norm(tr.pos_ned - last, axis=1)))
    leg = tr.pos_ned[k0:]
    d = ret[:2] - last[:2]
    u = d / np.linalg.norm(d)
    rel = leg[:, :2] - last[:2]
    cross = np.abs(rel[:, 0] * u[1] - rel[:, 1] * u[0])
    assert cross.max() < 0.05
    to_home = np.linalg.norm(leg[:, :2] - ret[:2], axis=1)
    low = leg[to_home < 20.0 - 5.0]
    assert len(low) > 0
    np.testing.assert_allclose(low[:, 2], ret[2], atol=0.05)
    high = leg[to_home > 20.0 + 5.0]
    assert np.all(np.diff(high[:, 2]) * np.sign(ret[2] - last[2]) >= -1e-9)  # monotonic towards it


def test_trajectory_respects_the_configured_limits_rate_and_drag() -> None:
    cfg = McConfig(speed_m_s=3.0, a_max_m_s2=2.0, j_max_m_s3=3.0, rate_hz=25.0)
    mc, _link = _traj_mc(cfg, _lla(HOME_NED))
    mc.tick()
    tr = mc.trajectory
    np.testing.assert_allclose(np.diff(tr.t_s), 1 / 25.0, atol=1e-9)
    assert tr.rate_hz == 25.0
    speed = np.linalg.norm(tr.vel_ned, axis=1)
    acc = np.linalg.norm(tr.acc_ned, axis=1)
    assert speed.max() <= 3.0 + 1e-6 and speed.max() > 0.95 * 3.0  # 40 m legs reach the speed
    assert acc.max() <= 2.0 * 1.001 and acc.max() > 0.9 * 2.0
    assert np.linalg.norm(tr.jerk_ned, axis=1).max() <= 3.0 * 1.01
    c = VehicleParams().drag_per_s_at_hover
    assert c > 0.1
    np.testing.assert_allclose(tr.acc_ff_ned, tr.acc_ned + c * tr.vel_ned, atol=1e-9)


def test_trajectory_is_handed_to_the_flight_controller_and_reported() -> None:
    mc, link = _traj_mc(McConfig(), _lla(HOME_NED))
    mc.tick()
    assert mc.fc.traj is mc.trajectory and mc.fc.state is FcState.PUBLISHING_FIRST_POINTS
    assert link.texts[-1] == f"BB_COVERAGE_FLIGHT-{round(mc.trajectory.t_s[-1])} s"


def test_trajectory_skips_a_start_on_the_first_lane_point() -> None:
    # GIVEN the vehicle 2 cm from the first lane point THEN it flies from there, no 2 cm leg
    mc, _link = _traj_mc(McConfig(), _lla(HOME_NED), pos=BODY[0] + np.array([0.02, 0.0, 0.0]))
    mc.tick()
    assert mc.state is McState.COVERAGE_FLIGHT
    tr = mc.trajectory
    np.testing.assert_allclose(tr.pos_ned[0], BODY[0] + [0.02, 0.0, 0.0], atol=1e-6)
    for p in BODY[1:]:
        assert _min_dist(tr, p) < 1e-3
    # straight on to the second lane point (north): never the 2 cm back south to the first
    k1 = int(np.argmin(np.linalg.norm(tr.pos_ned - BODY[1], axis=1)))
    assert np.all(tr.pos_ned[:k1, 0] >= BODY[0][0] + 0.02 - 1e-9)


def test_a_trajectory_that_cannot_be_generated_cancels_with_rtl() -> None:
    mc, link = _traj_mc(McConfig(), _lla(HOME_NED), pos=(math.nan, 0.0, -10.0))
    mc.tick()
    assert mc.state is McState.MISSION_CANCELLING_RTL and mc.faults == 0
    assert link.modes_requested() == [pm.RTL]
    refusal = [t for t in link.texts if t.startswith("BB trajectory failed: ")]
    assert len(refusal) == 1 and "NoneType" not in refusal[0]
    assert mc.fc.state is FcState.READY


# ---- _at_ortho_point -----------------------------------------------------------------------------

ORTHO = (30.0, -20.0, -15.0)


def _reaching(offset: Any, vel: Any, mode: pm.Px4Mode | None = pm.MISSION,
              origin: bool = True) -> tuple[MissionController, Link]:
    mc, link = _flying(state=McState.REACHING_MISSION_START_POINT, trig=_trigger(ortho_ned=ORTHO))
    st = link.state
    st.mission_reached = -1
    st.obstacle_t_s = math.inf
    st.pos_ned = np.array(ORTHO) + np.asarray(offset, float)
    st.vel_ned = np.asarray(vel, float)
    st.mode = mode
    if not origin:
        st.origin = None
    return mc, link


@pytest.mark.parametrize("offset, vel", [((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)), ((0.6, -0.5, 0.3), (0.1, 0.1, 0.1)),
                                         ((0.0, 0.0, -0.95), (0.0, 0.0, 0.28))])
def test_at_rest_within_1_m_of_the_ortho_point_counts_as_reached(offset: Any, vel: Any) -> None:
    mc, _link = _reaching(offset, vel)
    _tick(mc, _link)
    assert mc.state is McState.TAKING_ORTHO_PHOTO


@pytest.mark.parametrize("offset, vel", [((1.05, 0.0, 0.0), (0.0, 0.0, 0.0)), ((0.0, 1.5, 0.0), (0.0, 0.0, 0.0)),
                                         ((0.0, 0.0, 0.0), (0.35, 0.0, 0.0)), ((0.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
                                         ((60.0, 40.0, 0.0), (0.0, 0.0, 0.0)), ((-60.0, 40.0, 30.0), (0, 0, 0)),
                                         ((-0.5, 0.0, 0.0), (0.0, -0.31, 0.0))])
def test_too_far_or_still_moving_is_not_the_ortho_point(offset: Any, vel: Any) -> None:
    mc, link = _reaching(offset, vel)
    _tick(mc, link, n=3)
    assert mc.state is McState.REACHING_MISSION_START_POINT and mc.faults == 0


def test_exactly_1_m_away_or_exactly_0_3_m_s_is_not_yet_at_the_ortho_point() -> None:
    for offset, vel in (((1.0, 0.0, 0.0), (0.0, 0.0, 0.0)), ((0.0, 0.0, 0.0), (0.3, 0.0, 0.0))):
        mc, link = _reaching((0.0, 0.0, 0.0), vel)
        tr = mc.trigger
        assert tr is not None
        goal = LocalTangentPlane(*ORIGIN).to_ned(tr.ortho_lat_deg, tr.ortho_lon_deg, tr.ortho_alt_amsl_m)[0]
        link.state.pos_ned = goal + np.array(offset)
        assert np.linalg.norm(link.state.pos_ned - goal) == np.linalg.norm(offset)  # exact in binary
        assert np.linalg.norm(link.state.vel_ned) == np.linalg.norm(vel)
        _tick(mc, link, n=2)
        assert mc.state is McState.REACHING_MISSION_START_POINT, (offset, vel)


def test_the_ortho_point_is_not_taken_without_origin_position_or_mission_mode() -> None:
    for kw in ({"mode": None}, {"origin": False}):
        mc, link = _reaching((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), **kw)  # type: ignore[arg-type]
        _tick(mc, link, n=3)
        assert mc.state is McState.REACHING_MISSION_START_POINT and mc.faults == 0, kw
    mc, link = _reaching((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    link.state.pos_ned = np.array([ORTHO[0], math.nan, ORTHO[2]])
    _tick(mc, link, n=3)
    assert mc.state is McState.REACHING_MISSION_START_POINT and mc.faults == 0


def test_mission_item_reached_counts_wherever_the_vehicle_is() -> None:
    mc, link = _reaching((60.0, 0.0, 0.0), (3.0, 0.0, 0.0))
    link.state.mission_reached = 0
    _tick(mc, link)
    assert mc.state is McState.TAKING_ORTHO_PHOTO


# ---- the failsafe states ------------------------------------------------------------------------------

def _failsafe(mode: pm.Px4Mode = pm.OFFBOARD, **cfg: Any) -> tuple[MissionController, Link]:
    mc, link = _flying(McConfig(**cfg), state=McState.COVERAGE_FLIGHT)
    link.state.mode = mode
    link.state.obstacle_t_s = math.inf
    mc.enter_failsafe("test")
    return mc, link


def _modes_since(link: Link, n: int) -> list[pm.Px4Mode]:
    return link.modes_requested()[n:]


def _disarms(link: Link) -> list[Any]:
    return [c for c in link.commands if c.command == CMD_ARM_DISARM]


def test_failsafe_holds_failsafe_hold_s_then_rtl() -> None:
    mc, link = _failsafe(failsafe_hold_s=2.0, failsafe_mode_timeout_s=5.0)
    assert mc.state is McState.FAILSAFE_HOLD and link.modes_requested() == [pm.LOITER]
    link.state.mode = pm.LOITER
    _tick(mc, link, n=7)  # 1.75 s
    assert mc.state is McState.FAILSAFE_HOLD and link.modes_requested() == [pm.LOITER]
    _tick(mc, link)  # 2.0 s: held long enough
    assert mc.state is McState.FAILSAFE_RTL and link.modes_requested() == [pm.LOITER, pm.RTL]
    assert link.texts[-1] == "BB_FAILSAFE_RTL-held 2 s"
    assert decode_companion_mode(link.heartbeat_custom_mode)[0] is McState.FAILSAFE_RTL
    # in RTL: nothing more is asked for
    link.state.mode = pm.RTL
    _tick(mc, link, n=40)
    assert mc.state is McState.FAILSAFE_RTL and len(link.modes_requested()) == 2 and mc.faults == 0


def test_failsafe_hold_asks_for_loiter_again_every_mode_timeout() -> None:
    mc, link = _failsafe(failsafe_hold_s=600.0, failsafe_mode_timeout_s=1.0)
    _tick(mc, link, n=3)   # 0.75 s: the first request is still being waited for
    assert link.modes_requested() == [pm.LOITER]
    _tick(mc, link)        # 1.0 s
    assert link.modes_requested() == [pm.LOITER] * 2
    _tick(mc, link, n=3)   # 1.75 s
    assert link.modes_requested() == [pm.LOITER] * 2
    _tick(mc, link, n=5)   # 3.0 s
    assert link.modes_requested() == [pm.LOITER] * 4
    link.state.mode = pm.LOITER
    _tick(mc, link, n=20)
    assert link.modes_requested() == [pm.LOITER] * 4 and mc.state is McState.FAILSAFE_HOLD


def test_failsafe_on_the_ground_armed_disarms_again_until_disarmed_then_init() -> None:
    mc, link = _flying(McConfig(failsafe_hold_s=1.0, failsafe_mode_timeout_s=1.0), state=McState.COVERAGE_FLIGHT)
    link.state.landed_state = 1  # on the ground, still armed
    mc.enter_failsafe("test")
    assert mc.state is McState.FAILSAFE_HOLD
    assert [c.params[0] for c in _disarms(link)] == [0.0]
    _tick(mc, link, n=3)
    assert len(_disarms(link)) == 1
    _tick(mc, link)  # 1.0 s
    assert [c.params[0] for c in _disarms(link)] == [0.0, 0.0]
    _tick(mc, link, n=4)  # 2.0 s; held > failsafe_hold_s, but no RTL on the ground
    assert len(_disarms(link)) == 3 and link.modes_requested() == []
    assert mc.state is McState.FAILSAFE_HOLD
    link.state.armed = False
    _tick(mc, link)
    assert mc.state is McState.INIT
    assert link.texts[-1] == "BB_INIT-on ground after failsafe"


@pytest.mark.parametrize("state_mode", [pm.LOITER, pm.RTL])
def test_failsafe_ends_in_init_once_on_the_ground_and_disarmed(state_mode: pm.Px4Mode) -> None:
    mc, link = _failsafe(state_mode)
    link.state.landed_state, link.state.armed = 1, False
    _tick(mc, link)
    assert mc.state is McState.INIT


def test_failsafe_rtl_refused_lands_at_once() -> None:
    mc, link = _failsafe(pm.RTL)
    assert mc.state is McState.FAILSAFE_RTL and link.modes_requested() == []
    mc._cmd = link.set_mode(pm.RTL)
    link.answer_last(M.MAV_RESULT_DENIED)
    n = len(link.modes_requested())
    _tick(mc, link)
    assert mc.state is McState.FAILSAFE_LAND and _modes_since(link, n) == [pm.LAND]
    assert link.texts[-1] == "BB_FAILSAFE_LAND-RTL failed"
    assert mc.faults == 0
    assert (SEV_CRITICAL, "BB failsafe: RTL failed, landing") in link.severities


@pytest.mark.parametrize("answered", [True, False])
def test_failsafe_rtl_accepted_or_pending_and_flown_is_not_a_refusal(answered: bool) -> None:
    mc, link = _failsafe(pm.RTL, failsafe_mode_timeout_s=1.0)
    mc._cmd = link.set_mode(pm.RTL)
    if answered:
        link.answer_last(M.MAV_RESULT_ACCEPTED)
    _tick(mc, link, n=12)
    assert mc.state is McState.FAILSAFE_RTL and mc.faults == 0
    assert link.modes_requested() == [pm.RTL]


def test_failsafe_rtl_with_no_request_of_its_own_is_not_a_refusal() -> None:
    # entered while the autopilot was already in RTL: no command of the companion to refuse
    mc, link = _failsafe(pm.RTL, failsafe_mode_timeout_s=1.0)
    assert mc._cmd is None
    _tick(mc, link, n=12)
    assert mc.state is McState.FAILSAFE_RTL and mc.faults == 0 and link.modes_requested() == []


def test_failsafe_rtl_not_in_effect_after_the_mode_timeout_lands() -> None:
    mc, link = _failsafe(failsafe_hold_s=0.0, failsafe_mode_timeout_s=1.0)
    link.state.mode = pm.LOITER
    _tick(mc, link)  # hold 0 s: RTL at once
    assert mc.state is McState.FAILSAFE_RTL
    n = len(link.modes_requested())
    _tick(mc, link, n=3)  # 0.75 s, still LOITER: waiting for the switch
    assert mc.state is McState.FAILSAFE_RTL
    _tick(mc, link)  # 1.0 s
    assert mc.state is McState.FAILSAFE_LAND and _modes_since(link, n) == [pm.LAND]
    # then LAND is insisted on every mode timeout from that request on
    _tick(mc, link, n=3)
    assert _modes_since(link, n) == [pm.LAND]
    _tick(mc, link)
    assert _modes_since(link, n) == [pm.LAND] * 2 and mc.faults == 0


def test_failsafe_rtl_that_takes_too_long_lands() -> None:
    mc, link = _failsafe(pm.RTL, failsafe_rtl_timeout_s=2.0, failsafe_mode_timeout_s=0.5)
    t0 = link.state.t_s
    _tick(mc, link, n=7)
    assert mc.state is McState.FAILSAFE_RTL
    _tick(mc, link)
    assert link.state.t_s - t0 == 2.0 and mc.state is McState.FAILSAFE_LAND
    assert link.modes_requested() == [pm.LAND]
    link.state.mode = pm.LOITER
    _tick(mc, link)  # 0.25 s after the LAND request: not yet asked again
    assert link.modes_requested() == [pm.LAND]
    _tick(mc, link)  # 0.5 s = the mode timeout
    assert link.modes_requested() == [pm.LAND] * 2 and mc.faults == 0


def test_failsafe_land_is_asked_for_again_while_not_in_land() -> None:
    mc, link = _failsafe(pm.LAND, failsafe_mode_timeout_s=1.0)
    assert mc.state is McState.FAILSAFE_LAND and link.modes_requested() == []
    _tick(mc, link, n=8)  # in LAND: nothing asked
    assert link.modes_requested() == []
    link.state.mode = pm.LOITER
    _tick(mc, link)  # 2.25 s since entering (the last request): asked at once, ...
    assert link.modes_requested() == [pm.LAND]
    _tick(mc, link, n=3)
    assert link.modes_requested() == [pm.LAND]
    _tick(mc, link)  # ... and again 1 s later
    assert link.modes_requested() == [pm.LAND] * 2
    _tick(mc, link, n=3)
    assert link.modes_requested() == [pm.LAND] * 2
    _tick(mc, link)
    assert link.modes_requested() == [pm.LAND] * 3
    assert mc.faults == 0 and mc.state is McState.FAILSAFE_LAND


def test_a_fault_in_the_failsafe_lands_with_a_fresh_flight_controller() -> None:
    mc, link = _failsafe(failsafe_mode_timeout_s=1.0)
    old_fc = mc.fc
    pending = link.set_mode(pm.LOITER)
    n = 0  # the pending exchanges are dropped: only the LAND request is left
    mc.fault(RuntimeError("boom"), "test")
    assert mc.state is McState.FAILSAFE_LAND
    assert decode_companion_mode(link.heartbeat_custom_mode)[0] is McState.FAILSAFE_LAND
    assert mc.fc is not old_fc and mc.fc.state is FcState.READY
    assert pending not in link.commands  # dropped
    assert _modes_since(link, n) == [pm.LAND]
    assert link.texts[-1] == "BB_FAILSAFE_LAND-fault in failsafe"
    assert mc._cmd is link.commands[-1]
    # LAND asked again 1 s after the fault if the vehicle is not landing
    link.state.mode = pm.LOITER
    _tick(mc, link, n=3)
    assert _modes_since(link, n) == [pm.LAND]
    _tick(mc, link)
    assert _modes_since(link, n) == [pm.LAND] * 2
    assert mc.state is McState.FAILSAFE_LAND


# ---- refusals, retransmitted starts, insisting on a mode ------------------------------------------------

SEV_ERROR, SEV_WARNING = 3, 4


def test_a_refusal_is_an_error_text_and_the_cancel_state_names_why(tmp_path: Path) -> None:
    mc, link = _flying(McConfig(field_path=tmp_path / "missing.geojson"))
    mc.tick()
    errors = [t for s, t in link.severities if s == SEV_ERROR]
    assert len(errors) == 1 and errors[0].startswith("BB planning failed: ")
    why = errors[0][len("BB "):]
    assert link.texts[-1] == f"BB_MISSION_CANCELLING_RTL-{why}"[:50]


class _BareStart:
    """A 2720 start as another client might hand it over: no ``confirmation`` attribute."""

    command = int(M.MAV_CMD_BAMBI_START_STOP_MISSION)

    def __init__(self, trig: Any) -> None:
        for k in range(1, 8):
            setattr(self, f"param{k}", getattr(trig, f"param{k}"))

    def get_srcSystem(self) -> int:
        return 255

    def get_srcComponent(self) -> int:
        return 190


def _started() -> tuple[MissionController, Link, Any]:
    from tests.unit.test_companion_state_machines import Trigger

    link = Link()
    st = link.state
    st.heartbeat_wall, st.landed_state = 0.0, 1
    st.lat_deg, st.lon_deg, st.alt_amsl_m, st.rel_alt_m = 46.45, 11.49, 500.0, 0.0
    st.home = st.origin = (46.45, 11.49, 500.0)
    st.mode = pm.LOITER
    mc = MissionController(link, McConfig())  # type: ignore[arg-type]
    mc.tick()
    first = Trigger(1.0)
    link.inbox.append(first)
    mc.tick()
    assert mc.state is McState.ARMING and link.acks[-1][0] == M.MAV_RESULT_ACCEPTED
    return mc, link, first


def test_a_second_start_without_a_confirmation_field_is_not_a_retransmission() -> None:
    mc, link, first = _started()
    link.inbox.append(_BareStart(first))
    mc.tick()
    assert link.acks[-1][0] == M.MAV_RESULT_TEMPORARILY_REJECTED
    assert mc.faults == 0 and mc.state is McState.ARMING


@pytest.mark.parametrize("confirmation", ["x", None])
def test_a_start_with_an_unreadable_confirmation_is_not_a_retransmission(confirmation: Any) -> None:
    from tests.unit.test_companion_state_machines import Trigger

    mc, link, _first = _started()
    link.inbox.append(Trigger(1.0, confirmation=confirmation))  # type: ignore[arg-type]
    mc.tick()
    assert link.acks[-1][0] == M.MAV_RESULT_TEMPORARILY_REJECTED
    assert mc.faults == 0 and mc.state is McState.ARMING


def test_landing_while_left_in_offboard_asks_for_land_again_every_mode_timeout() -> None:
    mc, link = _flying(McConfig(failsafe_mode_timeout_s=1.0), state=McState.COVERAGE_FLIGHT)
    link.state.mode = pm.OFFBOARD
    mc._go(McState.LANDING)
    mc._cmd = link.set_mode(pm.LAND)  # the request of the state change, pending (no ACK yet)
    n = len(link.modes_requested())
    _tick(mc, link, n=4)  # 1.0 s, the request still pending: nothing more
    assert len(link.modes_requested()) == n
    _tick(mc, link, n=2)  # 1.5 s
    assert len(link.modes_requested()) == n
    c = mc._cmd
    c.sent, c.t_sent = c.tries, -1e9  # all its tries went unanswered
    _tick(mc, link)  # 1.75 s
    assert _modes_since(link, n) == [pm.LAND] and mc.mode_rerequests == 1
    assert (SEV_WARNING, "BB still OFFBOARD: AUTO.LAND again") in link.severities
    c = mc._cmd
    c.sent, c.t_sent = c.tries, -1e9
    _tick(mc, link, n=3)  # 2.5 s: 0.75 s after the re-request
    assert _modes_since(link, n) == [pm.LAND]
    _tick(mc, link)  # 2.75 s: 1.0 s after it
    assert _modes_since(link, n) == [pm.LAND] * 2 and mc.mode_rerequests == 2
    assert mc.status()["mode_rerequests"] == 2


class _DeadLink(Link):
    """A link whose sends all fail (e.g. the socket is gone)."""

    def set_mode(self, mode: pm.Px4Mode) -> Any:
        raise OSError("network is unreachable")

    def statustext(self, severity: int, text: str) -> None:
        raise OSError("network is unreachable")


def test_a_fault_in_the_failsafe_with_a_dead_link_still_ends_in_failsafe_land() -> None:
    link = _DeadLink()
    st = link.state
    st.heartbeat_wall, st.landed_state, st.armed, st.mode, st.t_s = 0.0, 2, True, pm.LOITER, 100.0
    st.home = st.origin = ORIGIN
    mc = MissionController(link, McConfig())  # type: ignore[arg-type]
    mc.state = McState.FAILSAFE_HOLD
    mc.fault(RuntimeError("boom"), "test")
    assert mc.state is McState.FAILSAFE_LAND
    assert decode_companion_mode(link.heartbeat_custom_mode)[0] is McState.FAILSAFE_LAND


def test_a_path_without_lane_points_cancels_with_rtl_not_a_failsafe() -> None:
    # only the two transit points: a refusal like any trajectory that cannot be flown
    mc, link = _traj_mc(McConfig(), _lla(HOME_NED))
    mc.path = SimpleNamespace(waypoints_ned=np.vstack([FAR, FAR]).tolist())
    mc.tick()
    assert mc.state is McState.MISSION_CANCELLING_RTL and mc.faults == 0 and mc.failsafes == 0
    assert link.modes_requested() == [pm.RTL]
    assert [t for t in link.texts if t.startswith("BB trajectory failed: ")] == [
        "BB trajectory failed: no lane points"]
