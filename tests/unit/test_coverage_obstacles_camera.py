"""PointObstacle position/radius checks at their documented bounds; Camera.from_preset and at_altitude.

Bounds come from the docstrings and messages: a latitude in [-90, 90], a longitude in
[-180, 180], a radius in [0, 1000] m, all finite; errors name the obstacle and the fix.
Presets are checked against the data-sheet optics (pitch x pixels / focal length), written
out here, and the default overlaps (0.2) of ``from_preset``.
"""

from __future__ import annotations

import math

import pytest

from bambi_fw.coverage.camera import Camera
from bambi_fw.coverage.errors import CoverageInputError
from bambi_fw.coverage.planner import PointObstacle

NAN, INF = float("nan"), float("inf")


@pytest.mark.parametrize(
    "lat, lon",
    [(90.0, 11.0), (-90.0, 11.0), (46.4, 180.0), (46.4, -180.0), (0.0, 0.0), (89.9, 179.9)],
)
def test_positions_on_the_bounds_are_accepted(lat: float, lon: float) -> None:
    ob = PointObstacle(lat, lon)
    assert (ob.lat_deg, ob.lon_deg, ob.radius_m, ob.name) == (lat, lon, 1.0, "")


@pytest.mark.parametrize(
    "lat, lon",
    [(90.5, 11.0), (-90.5, 11.0), (95.0, 11.0), (NAN, 11.0), (INF, 11.0),
     (46.4, 180.5), (46.4, -180.5), (46.4, 200.0), (46.4, NAN), (46.4, -INF), (NAN, NAN)],
)
def test_positions_off_the_globe_are_refused_naming_the_obstacle(lat: float, lon: float) -> None:
    with pytest.raises(CoverageInputError) as exc:
        PointObstacle(lat, lon, 2.0, "mast")
    assert str(exc.value) == (
        f"obstacle mast position ({lat!r}, {lon!r}) is not a latitude/longitude in degrees; give LAT,LON,RADIUS"
    )


def test_unnamed_obstacle_error_has_no_name() -> None:
    with pytest.raises(CoverageInputError, match=r"^obstacle  position \(91\.0, 11\.0\) is not a latitude"):
        PointObstacle(91.0, 11.0)


@pytest.mark.parametrize("radius", [0.0, 0.5, 1.0, 999.9, 1000.0])
def test_radii_in_0_to_1000_m_are_accepted(radius: float) -> None:
    assert PointObstacle(46.45, 11.49, radius, "pole").radius_m == radius


@pytest.mark.parametrize("radius", [-0.1, -5.0, 1000.5, 1001.0, NAN, INF, -INF])
def test_radii_outside_0_to_1000_m_are_refused(radius: float) -> None:
    with pytest.raises(CoverageInputError) as exc:
        PointObstacle(46.45, 11.49, radius, "tree")
    assert str(exc.value) == f"obstacle radius_m={radius!r} must be in [0, 1000] m"


# == Camera ========================================================================================
SHEETS = {  # name: (width px, height px, pitch um, focal mm)
    "wiris-640-13": (640, 512, 17.0, 13.0),
    "flir-640-19": (640, 512, 17.0, 19.0),
    "h20t-thermal": (640, 512, 12.0, 13.5),
}


def fov(px: int, pitch_um: float, focal_mm: float) -> float:
    return math.degrees(2.0 * math.atan(px * pitch_um * 1e-3 / (2.0 * focal_mm)))


@pytest.mark.parametrize("name", sorted(SHEETS))
def test_preset_camera_has_the_sheet_optics_and_default_overlaps(name: str) -> None:
    w, h, pitch, f = SHEETS[name]
    cam = Camera.from_preset(name, 50.0)
    assert cam.preset == name
    assert cam.altitude_agl_m == 50.0
    assert cam.image_w_px == w
    assert cam.hfov_deg == pytest.approx(fov(w, pitch, f), rel=1e-12)
    assert cam.vfov_deg == pytest.approx(fov(h, pitch, f), rel=1e-12)
    assert cam.overlap == 0.2 and cam.front_overlap == 0.2
    # swath on flat ground: the sensor width projected through the pinhole, w * pitch * h / f
    assert cam.swath_width_m == pytest.approx(w * pitch * 1e-3 * 50.0 / f, rel=1e-12)


def test_preset_camera_takes_given_overlaps() -> None:
    cam = Camera.from_preset("flir-640-13", 30.0, overlap=0.3, front_overlap=0.6)
    assert (cam.overlap, cam.front_overlap) == (0.3, 0.6)
    assert cam.lane_spacing_m == pytest.approx(0.7 * cam.swath_width_m)


def test_unknown_preset_lists_the_known_ones() -> None:
    with pytest.raises(CoverageInputError, match=r"^camera preset 'boson' is unknown; use one of \[.*'wiris-640-13'.*\]$"):
        Camera.from_preset("boson", 40.0)


def test_at_altitude_changes_only_the_height_and_scales_the_footprint() -> None:
    cam = Camera(40.0, 45.0, 37.0, 0.25, 0.3, 640, "wiris-640-13")
    hi = cam.at_altitude(80.0)
    assert hi.altitude_agl_m == 80.0
    assert (hi.hfov_deg, hi.vfov_deg, hi.overlap, hi.front_overlap, hi.image_w_px, hi.preset) == (
        45.0, 37.0, 0.25, 0.3, 640, "wiris-640-13")
    assert hi.swath_width_m == pytest.approx(2.0 * 80.0 * math.tan(math.radians(22.5)))
    assert cam.altitude_agl_m == 40.0  # the original is unchanged


def test_at_altitude_still_checks_the_height() -> None:
    with pytest.raises(CoverageInputError, match=r"^Camera\.altitude_agl_m=-5\.0 is invalid; use a positive height"):
        Camera(40.0).at_altitude(-5.0)


@pytest.mark.parametrize("field", ["hfov_deg", "vfov_deg"])
@pytest.mark.parametrize("angle", [0.5, 90.0, 179.5])
def test_any_angle_strictly_between_0_and_180_deg_is_a_field_of_view(field: str, angle: float) -> None:
    cam = Camera(40.0, **{field: angle})
    assert getattr(cam, field) == angle


@pytest.mark.parametrize("field", ["hfov_deg", "vfov_deg"])
@pytest.mark.parametrize("angle", [0.0, -1.0, 180.0, 180.5, NAN, INF])
def test_field_of_view_outside_0_180_is_refused_naming_it(field: str, angle: float) -> None:
    with pytest.raises(CoverageInputError) as exc:
        Camera(40.0, **{field: angle})
    assert str(exc.value) == f"Camera.{field}={angle!r} is invalid; use an angle strictly between 0 and 180 deg"


@pytest.mark.parametrize("width", [-1, -640, 640.0, "640"])
def test_image_width_must_be_a_non_negative_integer(width: object) -> None:
    with pytest.raises(CoverageInputError) as exc:
        Camera(40.0, image_w_px=width)  # type: ignore[arg-type]
    assert str(exc.value) == f"Camera.image_w_px={width!r} must be an integer >= 0"


def test_image_width_zero_means_unknown_and_gives_no_gsd() -> None:
    cam = Camera(40.0, image_w_px=0)
    assert math.isnan(cam.gsd_cm_px)
