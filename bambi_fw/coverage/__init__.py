"""Coverage planning: field polygon + camera -> boustrophedon path in local NED.

Frames: waypoints are NED metres about an explicit WGS84 origin (PX4's EKF origin); the field
polygon is kept in (east, north) metres about the same origin. Headings are NED (clockwise from
north), degrees.
"""

from bambi_fw.coverage.camera import Camera
from bambi_fw.coverage.errors import CoverageInputError
from bambi_fw.coverage.field import Field, load_sample_field, sample_home_lat_lon_deg
from bambi_fw.coverage.planner import CoveragePath, TurnKind, plan_coverage

__all__ = [
    "Camera",
    "CoverageInputError",
    "CoveragePath",
    "Field",
    "TurnKind",
    "load_sample_field",
    "plan_coverage",
    "sample_home_lat_lon_deg",
]
