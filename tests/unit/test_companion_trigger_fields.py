"""MissionTrigger.from_command: the documented 2720 parameter layout, unchecked.

param1 start (1) / stop (anything else is not a start), param2 take-off altitude above home,
param3/param4 orthophoto latitude/longitude, param5 its altitude AMSL, param6 scanning
altitude above ground, param7 the smallest footprint side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from bambi_fw.companion.trigger import MissionTrigger


@dataclass
class Cmd:
    param1: float
    param2: float = 12.5
    param3: float = 46.4529
    param4: float = 11.4909
    param5: float = 1460.25
    param6: float = 18.0
    param7: float = 7.75


@pytest.mark.parametrize("p1, start", [(1.0, True), (0.0, False), (2.0, False), (-1.0, False), (0.5, False)])
def test_from_command_maps_each_parameter_to_its_field(p1: float, start: bool) -> None:
    t = MissionTrigger.from_command(Cmd(p1))
    assert t.start is start
    assert (t.takeoff_alt_m, t.ortho_lat_deg, t.ortho_lon_deg, t.ortho_alt_amsl_m, t.scan_alt_m,
            t.footprint_min_m) == (12.5, 46.4529, 11.4909, 1460.25, 18.0, 7.75)


def test_from_command_keeps_values_unchecked() -> None:
    t = MissionTrigger.from_command(Cmd(1.0, param2=-5.0, param3=123.0, param4=-999.0, param5=0.0, param6=1e9,
                                        param7=-1.0))
    assert t == MissionTrigger(True, -5.0, 123.0, -999.0, 0.0, 1e9, -1.0)


# ---- validate_trigger: each range at both ends, the error naming param and field ----------------
from types import SimpleNamespace  # noqa: E402

from bambi_fw.companion.trigger import TriggerError, TriggerLimits, validate_trigger  # noqa: E402

_OK = dict(param1=1.0, param2=10.0, param3=46.45, param4=11.49, param5=520.0, param6=15.0, param7=0.0)
#: (param index, field, lowest and highest accepted value) with TriggerLimits() and no home
_RANGES = [(2, "takeoff_alt_m", 1.0, 120.0), (3, "ortho_lat_deg", -90.0, 90.0), (4, "ortho_lon_deg", -180.0, 180.0),
           (5, "ortho_alt_amsl_m", -500.0, 9000.0), (6, "scan_alt_m", 1.0, 120.0), (7, "footprint_min_m", 0.0, 1000.0)]


def _msg(**kw: float) -> SimpleNamespace:
    return SimpleNamespace(**{**_OK, **kw})


@pytest.mark.parametrize("param, field, lo, hi", _RANGES)
def test_each_trigger_range_accepts_both_ends(param: int, field: str, lo: float, hi: float) -> None:
    for v in (lo, hi):
        trig = validate_trigger(_msg(**{f"param{param}": v}), TriggerLimits(), None)
        assert getattr(trig, field) == v


@pytest.mark.parametrize("param, field, lo, hi", _RANGES)
def test_just_outside_a_range_is_refused_naming_param_and_field(param: int, field: str, lo: float, hi: float) -> None:
    for v in (lo - 0.5, hi + 0.5):
        with pytest.raises(TriggerError) as ei:
            validate_trigger(_msg(**{f"param{param}": v}), TriggerLimits(), None)
        e = ei.value
        assert (e.param, e.field, e.value) == (param, field, v)
        assert e.why == f"not in [{lo:g},{hi:g}]"
        assert str(e) == f"param{param} {field}={v:.6g}: not in [{lo:g},{hi:g}]"
        assert e.statustext.startswith(f"BB denied {field}=") or e.statustext.startswith(f"BB denied p{param} ")


@pytest.mark.parametrize("param, field", [(1, "start"), (2, "takeoff_alt_m"), (3, "ortho_lat_deg"),
                                          (4, "ortho_lon_deg"), (5, "ortho_alt_amsl_m"), (6, "scan_alt_m"),
                                          (7, "footprint_min_m")])
def test_a_parameter_that_is_not_a_number_or_not_finite_is_named(param: int, field: str) -> None:
    import math

    with pytest.raises(TriggerError) as ei:
        validate_trigger(_msg(**{f"param{param}": "ten"}), TriggerLimits(), None)
    e = ei.value
    assert (e.param, e.field, e.why) == (param, field, "not a number") and math.isnan(e.value)
    assert str(e) == f"param{param} {field}=nan: not a number"
    with pytest.raises(TriggerError) as ei:
        validate_trigger(_msg(**{f"param{param}": math.inf}), TriggerLimits(), None)
    assert (ei.value.param, ei.value.field, ei.value.value, ei.value.why) == (param, field, math.inf, "not finite")


def test_start_other_than_0_or_1_and_the_stop_trigger() -> None:
    with pytest.raises(TriggerError) as ei:
        validate_trigger(_msg(param1=2.0), TriggerLimits(), None)
    assert (ei.value.param, ei.value.field, ei.value.why) == (1, "start", "must be 0 or 1")
    stop = validate_trigger(_msg(param1=0.0), TriggerLimits(), None)
    assert stop.start is False


HOME3 = (46.45, 11.49, 500.0)


def test_a_valid_start_carries_every_parameter() -> None:
    trig = validate_trigger(_msg(param5=HOME3[2] + 20.0), TriggerLimits(), HOME3)
    assert (trig.start, trig.takeoff_alt_m, trig.ortho_lat_deg, trig.ortho_lon_deg, trig.ortho_alt_amsl_m,
            trig.scan_alt_m, trig.footprint_min_m) == (True, 10.0, 46.45, 11.49, HOME3[2] + 20.0, 15.0, 0.0)


@pytest.mark.parametrize("agl, ok", [(1.0, True), (0.5, False), (120.0, True), (120.5, False)])
def test_the_orthophoto_altitude_above_home_is_checked_at_both_ends(agl: float, ok: bool) -> None:
    msg = _msg(param5=HOME3[2] + agl)
    if ok:
        assert validate_trigger(msg, TriggerLimits(), HOME3).ortho_alt_amsl_m == HOME3[2] + agl
        return
    with pytest.raises(TriggerError) as ei:
        validate_trigger(msg, TriggerLimits(), HOME3)
    assert (ei.value.param, ei.value.field, ei.value.value, ei.value.why) == \
        (5, "ortho_alt_amsl_m", HOME3[2] + agl, f"is {agl:.4g} m AGL")


@pytest.mark.parametrize("azimuth_deg", [0.0, 90.0])
@pytest.mark.parametrize("dist_m, ok", [(4990.0, True), (5057.0, False)])
def test_the_orthophoto_point_is_at_most_max_range_m_from_home(azimuth_deg: float, dist_m: float, ok: bool) -> None:
    """Points 4.99 and 5.057 km north and east of home (pyproj's geodesic; within centimetres of
    the tangent-plane distance the check uses)."""
    import pyproj

    lon, lat, _ = pyproj.Geod(ellps="WGS84").fwd(HOME3[1], HOME3[0], azimuth_deg, dist_m)
    msg = _msg(param3=lat, param4=lon, param5=HOME3[2] + 20.0)
    if ok:
        trig = validate_trigger(msg, TriggerLimits(), HOME3)
        assert (trig.ortho_lat_deg, trig.ortho_lon_deg) == (lat, lon)
        return
    with pytest.raises(TriggerError) as ei:
        validate_trigger(msg, TriggerLimits(), HOME3)
    assert (ei.value.param, ei.value.field, ei.value.value, ei.value.why) == (3, "ortho_lat_deg", lat, "5.06 km from home")


def _horizontal_from_home_m(home: tuple[float, float, float], lat: float, lon: float, alt: float) -> float:
    """Horizontal distance in home's tangent plane, from pyproj's ECEF and the ENU rotation
    written out here (independent of bambi_fw.geo)."""
    import numpy as np
    import pyproj

    to_ecef = pyproj.Transformer.from_crs("EPSG:4979", "EPSG:4978", always_xy=True)
    p = np.array(to_ecef.transform(lon, lat, alt))
    o = np.array(to_ecef.transform(home[1], home[0], home[2]))
    la, lo = np.radians(home[0]), np.radians(home[1])
    east = np.array([-np.sin(lo), np.cos(lo), 0.0])
    north = np.array([-np.sin(la) * np.cos(lo), -np.sin(la) * np.sin(lo), np.cos(la)])
    return float(np.hypot(east @ (p - o), north @ (p - o)))


def test_a_point_exactly_max_range_m_from_home_is_accepted() -> None:
    from bambi_fw.geo import LocalTangentPlane
    import pyproj

    lon, lat, _ = pyproj.Geod(ellps="WGS84").fwd(HOME3[1], HOME3[0], 37.0, 3210.0)
    alt = HOME3[2] + 20.0
    ned = LocalTangentPlane(*HOME3).to_ned(lat, lon, alt)[0]
    dist = math.hypot(float(ned[0]), float(ned[1]))  # as the check computes it
    assert dist == pytest.approx(_horizontal_from_home_m(HOME3, lat, lon, alt), abs=0.01)
    msg = _msg(param3=lat, param4=lon, param5=alt)
    assert validate_trigger(msg, TriggerLimits(max_range_m=dist), HOME3).ortho_lat_deg == lat
    with pytest.raises(TriggerError):
        validate_trigger(msg, TriggerLimits(max_range_m=float(np.nextafter(dist, 0.0))), HOME3)


def test_the_range_is_measured_at_the_points_own_altitude() -> None:
    """Seen from home, a point's local vertical is tilted by its distance over the earth's
    radius, so at 1.5 km above the ellipsoid the same latitude/longitude 4 km away lies about
    1.5 km * 4 km / 6371 km = 0.94 m farther out than at sea level: a limit between the two
    refuses the point."""
    import pyproj

    home = (46.45, 11.49, 1480.0)
    lon, lat, _ = pyproj.Geod(ellps="WGS84").fwd(home[1], home[0], 90.0, 4000.0)
    alt = home[2] + 20.0
    d_alt = _horizontal_from_home_m(home, lat, lon, alt)
    d_sea = _horizontal_from_home_m(home, lat, lon, 0.0)
    assert d_alt - d_sea == pytest.approx(alt * 4000.0 / 6371e3, rel=0.05)
    msg = _msg(param3=lat, param4=lon, param5=alt)
    with pytest.raises(TriggerError) as ei:
        validate_trigger(msg, TriggerLimits(max_range_m=(d_alt + d_sea) / 2.0), home)
    assert (ei.value.param, ei.value.field) == (3, "ortho_lat_deg")
    assert validate_trigger(msg, TriggerLimits(max_range_m=d_alt + 0.01), home).start
