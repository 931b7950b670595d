"""The downward camera and its ground footprint on flat ground."""

from __future__ import annotations

import math
from dataclasses import dataclass

from bambi_fw.coverage.errors import CoverageInputError


@dataclass(frozen=True)
class Camera:
    """A nadir camera flown with its horizontal field of view across the lanes.

    Attributes:
        altitude_agl_m: flight height above ground, metres (> 0).
        hfov_deg: field of view across track, degrees (0, 180). The default 45 deg is the
            640-px axis of a WIRIS 640x512 LWIR camera with a 13 mm lens.
        vfov_deg: field of view along track, degrees (0, 180); default 37 deg (same camera).
        overlap: side overlap between neighbouring swaths, fraction in [0, 1).
    """

    altitude_agl_m: float
    hfov_deg: float = 45.0
    vfov_deg: float = 37.0
    overlap: float = 0.2

    def __post_init__(self) -> None:
        checks = [
            ("altitude_agl_m", self.altitude_agl_m, 0.0, math.inf, "a positive height above ground"),
            ("hfov_deg", self.hfov_deg, 0.0, 180.0, "an angle strictly between 0 and 180 deg"),
            ("vfov_deg", self.vfov_deg, 0.0, 180.0, "an angle strictly between 0 and 180 deg"),
        ]
        for name, value, lo, hi, fix in checks:
            if not (math.isfinite(value) and lo < value < hi):
                raise CoverageInputError(f"Camera.{name}={value!r} is invalid; use {fix}")
        if not (math.isfinite(self.overlap) and 0.0 <= self.overlap < 1.0):
            raise CoverageInputError(
                f"Camera.overlap={self.overlap!r} is invalid; use a fraction in [0, 1), e.g. 0.2"
            )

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
