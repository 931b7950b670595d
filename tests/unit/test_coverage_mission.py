"""Mission export: MISSION_ITEM_INT through pymavlink, the .plan schema, sorties, camera commands."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from shapely import Point, Polygon

from bambi_fw.coverage import Camera, CoverageInputError, load_sample_field, plan_coverage, sample_home_lat_lon_deg
from bambi_fw.coverage.mission import (
    MissionSettings,
    build_sorties,
    load_mission_items,
    plan_document,
    write_mission_json,
    write_plan,
)

HOME = (*sample_home_lat_lon_deg(), 1445.0)


@pytest.fixture(scope="module")
def path():  # type: ignore[no-untyped-def]
    return plan_coverage(load_sample_field(), Camera(40.0), origin=HOME, turn="corner")


def test_items_survive_a_pymavlink_round_trip(path, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from pymavlink.dialects.v20 import common as mavlink2

    (sortie,) = build_sorties(path, MissionSettings(speed_m_s=6.0))
    f = write_mission_json(sortie, path, tmp_path / "m.mission.json")
    items = load_mission_items(f)
    mav = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
    for it in items:
        msg = mavlink2.MAVLink_mission_item_int_message(1, 1, it.seq, it.frame, it.command, it.current,
                                                        it.autocontinue, it.param1, it.param2, it.param3,
                                                        it.param4, it.x, it.y, it.z, 0)
        back = mav.decode(bytearray(msg.pack(mav)))
        assert (back.seq, back.command, back.frame, back.x, back.y) == (it.seq, it.command, it.frame, it.x, it.y)
    cmds = [it.command for it in items]
    assert cmds[0] == mavlink2.MAV_CMD_NAV_TAKEOFF and cmds[1] == mavlink2.MAV_CMD_DO_CHANGE_SPEED
    assert cmds[-1] == mavlink2.MAV_CMD_NAV_RETURN_TO_LAUNCH
    assert items[1].param2 == 6.0
    trig = [it for it in items if it.command == mavlink2.MAV_CMD_DO_SET_CAM_TRIGG_DIST]
    # one "on" and one "off" per lane, the on carrying the trigger distance from the front overlap
    assert len(trig) == 2 * path.n_lanes
    assert trig[0].param1 == pytest.approx(Camera(40.0).footprint_length_m * 0.8)
    assert all(t.param3 == 1.0 for t in trig)  # trigger once at each lane end as well
    # every waypoint sits at the survey height relative to home
    wps = [it for it in items if it.command == mavlink2.MAV_CMD_NAV_WAYPOINT]
    assert all(w.frame == mavlink2.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT and w.z == pytest.approx(40.0) for w in wps)
    assert math.isnan(wps[0].param4)  # yaw: PX4 faces along the leg


def test_plan_file_has_the_qgc_schema_and_reads_back(path, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    (sortie,) = build_sorties(path)
    f = write_plan(sortie, path, tmp_path / "m.plan")
    doc = json.loads(f.read_text())
    assert doc["fileType"] == "Plan" and doc["version"] == 1
    m = doc["mission"]
    assert m["version"] == 2 and m["firmwareType"] == 12 and m["vehicleType"] == 2
    assert m["plannedHomePosition"] == [HOME[0], HOME[1], HOME[2]]
    for k, it in enumerate(m["items"]):
        assert it["type"] == "SimpleItem" and it["doJumpId"] == k + 1 and len(it["params"]) == 7
    assert doc["rallyPoints"]["points"][0][:2] == [HOME[0], HOME[1]]
    fence = doc["geoFence"]["polygons"][0]
    assert fence["inclusion"] is True
    poly = Polygon([(lon, lat) for lat, lon in fence["polygon"]])
    field = load_sample_field()
    assert poly.contains(Polygon(field.lonlat_deg[:, :2]))
    assert poly.contains(Point(HOME[1], HOME[0]))
    # the .plan and the MAVLink file give the same items
    a = load_mission_items(f)
    b = load_mission_items(write_mission_json(sortie, path, tmp_path / "m.mission.json"))
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert (x.command, x.frame, x.x, x.y) == (y.command, y.frame, y.x, y.y)
        assert x.z == pytest.approx(y.z) and (x.param1 == pytest.approx(y.param1) or (math.isnan(x.param1) and math.isnan(y.param1)))


def test_sorties_start_and_end_at_home_and_fly_every_lane_once(path) -> None:  # type: ignore[no-untyped-def]
    sorties = build_sorties(path, MissionSettings(speed_m_s=5.0, max_flight_min=4.0))
    assert len(sorties) >= 2
    lanes = []
    for s in sorties:
        assert s.est_duration_s <= 4.0 * 60.0
        assert s.items[0].command == 22 and s.items[-1].command == 20
        # the take-off is at home
        assert (s.items[0].x, s.items[0].y) == (round(HOME[0] * 1e7), round(HOME[1] * 1e7))
        lanes.extend(range(s.lanes[0], s.lanes[1] + 1))
    assert lanes == list(range(path.n_lanes))
    # an independent time estimate: path length at 5 m/s plus the climb and descent
    for s in sorties:
        assert s.est_duration_s >= s.length_m / 5.0 + 40.0 / 3.0 + 40.0 / 1.0
    with pytest.raises(CoverageInputError, match="max_flight_min"):
        build_sorties(path, MissionSettings(speed_m_s=5.0, max_flight_min=1.0))


def test_hover_trigger_stops_at_every_capture(tmp_path: Path) -> None:
    p = plan_coverage(load_sample_field(), Camera(60.0), origin=HOME, turn="corner", trigger="hover")
    (sortie,) = build_sorties(p)
    caps = [k for k, it in enumerate(sortie.items) if it.command == 2000]
    assert len(caps) == len(p.captures_en)
    for k in caps:  # each capture follows a waypoint with a hold, at a capture position
        wp = sortie.items[k - 1]
        assert wp.command == 16 and wp.param1 > 0
        lat, lon = wp.x * 1e-7, wp.y * 1e-7
        en = p.origin.to_enu(np.array([lat]), np.array([lon]), p.origin.origin_alt_m)[0, :2]
        assert np.min(np.linalg.norm(p.captures_en - en, axis=1)) < 0.05


def test_bad_mission_files_are_named(tmp_path: Path) -> None:
    bad = tmp_path / "x.plan"
    bad.write_text(json.dumps({"fileType": "Plan", "mission": {"items": [{"type": "ComplexItem"}]}}))
    with pytest.raises(CoverageInputError, match="SimpleItem"):
        load_mission_items(bad)
    bad.write_text("{")
    with pytest.raises(CoverageInputError, match="cannot read"):
        load_mission_items(bad)


def test_plan_document_lists_no_fly_polygons_as_exclusion_fences() -> None:
    field = load_sample_field()
    lat, lon = field.centroid_lat_lon_deg
    from bambi_fw.coverage import Field, PointObstacle

    d = 0.0002
    barn = Field.from_lonlat([[lon - d, lat - d], [lon + d, lat - d], [lon + d, lat + d], [lon - d, lat + d]])
    p = plan_coverage(field, Camera(40.0), origin=HOME, turn="corner", exclusions=[barn],
                      obstacles=[PointObstacle(lat + 0.0008, lon, 2.0)])
    (s,) = build_sorties(p)
    doc = plan_document(s, p)
    excl = [g for g in doc["geoFence"]["polygons"] if not g["inclusion"]]
    assert len(excl) >= 1
