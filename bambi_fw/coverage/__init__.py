"""Coverage planning: field parcels + camera -> cells, lanes, captures and a path in local NED.

Frames: waypoints are NED metres about an explicit WGS84 origin (PX4's EKF origin / home); the
field polygons are kept in (east, north) metres about the same origin. Headings are NED
(clockwise from north), degrees.
"""

from bambi_fw.coverage.camera import PRESETS, Camera, SensorPreset
from bambi_fw.coverage.errors import CoverageInputError
from bambi_fw.coverage.field import Field, Parcel, load_sample_field, sample_home_lat_lon_deg
from bambi_fw.coverage.planner import CoveragePath, PointObstacle, TurnKind, plan_coverage

__all__ = [
    "PRESETS",
    "Camera",
    "CoverageInputError",
    "CoveragePath",
    "Field",
    "Parcel",
    "PointObstacle",
    "SensorPreset",
    "TurnKind",
    "load_sample_field",
    "plan_coverage",
    "sample_home_lat_lon_deg",
]
