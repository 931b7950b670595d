"""The downward camera: presets, ground footprint, GSD and trigger distance on flat ground."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from bambi_fw.coverage.errors import CoverageInputError


@dataclass(frozen=True)
class SensorPreset:
    """A camera model from its data sheet.

    Attributes:
        name: preset key.
        label: the product and lens.
        image_w_px, image_h_px: image size, pixels (width is flown across track).
        pixel_pitch_um: detector pitch, micrometres.
        focal_mm: lens focal length, millimetres.
        sheet_fov_deg: the field of view the data sheet states, degrees, as (h, v) or
            (diagonal,) - kept to check the geometry against it.
        source: where the figures come from.
    """

    name: str
    label: str
    image_w_px: int
    image_h_px: int
    pixel_pitch_um: float
    focal_mm: float
    sheet_fov_deg: tuple[float, ...]
    source: str

    @property
    def hfov_deg(self) -> float:
        """Across-track field of view from sensor width and focal length, degrees."""
        return math.degrees(2.0 * math.atan(self.image_w_px * self.pixel_pitch_um * 1e-3 / (2.0 * self.focal_mm)))

    @property
    def vfov_deg(self) -> float:
        """Along-track field of view, degrees."""
        return math.degrees(2.0 * math.atan(self.image_h_px * self.pixel_pitch_um * 1e-3 / (2.0 * self.focal_mm)))

    @property
    def dfov_deg(self) -> float:
        """Diagonal field of view, degrees."""
        d = math.hypot(self.image_w_px, self.image_h_px) * self.pixel_pitch_um * 1e-3
        return math.degrees(2.0 * math.atan(d / (2.0 * self.focal_mm)))


#: Cameras used for fawn detection (thermal, 640x512 microbolometers) and one visible camera.
PRESETS: dict[str, SensorPreset] = {
    p.name: p
    for p in (
        SensorPreset(
            "wiris-640-13", "Workswell WIRIS 640x512 LWIR, 13 mm", 640, 512, 17.0, 13.0, (45.0, 37.0),
            "thesis (Mahlknecht 2018) camera: 640x512, f = 13 mm, FOV 45 x 37 deg; 17 um pitch "
            "gives the 5.2 cm/px at 40 m of the thesis table",
        ),
        SensorPreset(
            "flir-640-13", "FLIR Vue Pro R 640 / DJI Zenmuse XT2 640, 13 mm", 640, 512, 17.0, 13.0,
            (45.0, 37.0), "FLIR Vue Pro R and Zenmuse XT2 data sheets: 640x512, 17 um, 13 mm: 45 x 37 deg",
        ),
        SensorPreset(
            "flir-640-19", "FLIR Vue Pro R 640 / DJI Zenmuse XT2 640, 19 mm", 640, 512, 17.0, 19.0,
            (32.0, 26.0), "FLIR Vue Pro R and Zenmuse XT2 data sheets: 640x512, 17 um, 19 mm: 32 x 26 deg",
        ),
        SensorPreset(
            "h20t-thermal", "DJI Zenmuse H20T thermal, 13.5 mm", 640, 512, 12.0, 13.5, (40.6,),
            "DJI Zenmuse H20T data sheet: 640x512 VOx, 12 um, f = 13.5 mm, DFOV 40.6 deg",
        ),
        SensorPreset(
            "h20t-wide", "DJI Zenmuse H20T wide (visible), 4.5 mm", 4056, 3040, 1.55, 4.5, (82.9,),
            "DJI Zenmuse H20T data sheet: 1/2.3\" CMOS 12 MP, f = 4.5 mm, DFOV 82.9 deg "
            "(1.55 um is the pitch of a 4056 px row on that sensor)",
        ),
    )
}


@dataclass(frozen=True)
class Camera:
    """A nadir camera flown with its horizontal field of view (image width) across the lanes.

    Attributes:
        altitude_agl_m: flight height above ground, metres (> 0).
        hfov_deg: field of view across track, degrees (0, 180). The default 45 deg is the
            640-px axis of a WIRIS 640x512 LWIR camera with a 13 mm lens.
        vfov_deg: field of view along track, degrees (0, 180); default 37 deg (same camera).
        overlap: side overlap between neighbouring swaths, fraction in [0, 1).
        front_overlap: overlap between consecutive images along a lane, fraction in [0, 1);
            sets the trigger distance.
        image_w_px: image width (across track), pixels; 0 if unknown (no GSD).
        preset: the preset name the camera came from, if any.
    """

    altitude_agl_m: float
    hfov_deg: float = 45.0
    vfov_deg: float = 37.0
    overlap: float = 0.2
    front_overlap: float = 0.2
    image_w_px: int = 640
    preset: str = ""

    def __post_init__(self) -> None:
        checks = [
            ("altitude_agl_m", self.altitude_agl_m, 0.0, math.inf, "a positive height above ground"),
            ("hfov_deg", self.hfov_deg, 0.0, 180.0, "an angle strictly between 0 and 180 deg"),
            ("vfov_deg", self.vfov_deg, 0.0, 180.0, "an angle strictly between 0 and 180 deg"),
        ]
        for name, value, lo, hi, fix in checks:
            if not (isinstance(value, (int, float)) and math.isfinite(value) and lo < value < hi):
                raise CoverageInputError(f"Camera.{name}={value!r} is invalid; use {fix}")
        for name in ("overlap", "front_overlap"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and 0.0 <= v < 1.0):
                raise CoverageInputError(
                    f"Camera.{name}={v!r} is invalid; use a fraction in [0, 1), e.g. 0.2"
                )
        if not (isinstance(self.image_w_px, int) and self.image_w_px >= 0):
            raise CoverageInputError(f"Camera.image_w_px={self.image_w_px!r} must be an integer >= 0")

    @classmethod
    def from_preset(cls, name: str, altitude_agl_m: float, overlap: float = 0.2,
                    front_overlap: float = 0.2) -> "Camera":
        """A camera from :data:`PRESETS` flown at ``altitude_agl_m``."""
        p = PRESETS.get(name)
        if p is None:
            raise CoverageInputError(f"camera preset {name!r} is unknown; use one of {sorted(PRESETS)}")
        return cls(altitude_agl_m, p.hfov_deg, p.vfov_deg, overlap, front_overlap, p.image_w_px, p.name)

    def at_altitude(self, altitude_agl_m: float) -> "Camera":
        """The same camera at another height."""
        return replace(self, altitude_agl_m=altitude_agl_m)

    @property
    def swath_width_m(self) -> float:
        """Footprint width across track, metres: 2 h tan(hfov/2)."""
        return 2.0 * self.altitude_agl_m * math.tan(math.radians(self.hfov_deg) / 2.0)

    @property
    def footprint_length_m(self) -> float:
        """Footprint length along track, metres: 2 h tan(vfov/2)."""
        return 2.0 * self.altitude_agl_m * math.tan(math.radians(self.vfov_deg) / 2.0)

    @property
    def lane_spacing_m(self) -> float:
        """Distance between neighbouring lanes, metres: swath width times (1 - overlap)."""
        return self.swath_width_m * (1.0 - self.overlap)

    @property
    def trigger_distance_m(self) -> float:
        """Distance between images along a lane, metres: footprint length times (1 - front overlap)."""
        return self.footprint_length_m * (1.0 - self.front_overlap)

    @property
    def gsd_cm_px(self) -> float:
        """Ground sample distance across track, cm per pixel (NaN without an image width)."""
        return 100.0 * self.swath_width_m / self.image_w_px if self.image_w_px else float("nan")
