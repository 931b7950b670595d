"""Trajectory generation: NED polyline -> time series of NED setpoints.

Generators:
  * :func:`generate_thesis`: Algorithm 2.1 of the thesis (constant speed) with cubic-spline
    velocity feed-forward; ``quirks=True`` replays the 2018 code's rough edges.
  * :func:`generate_feasible`: jerk-limited, curvature-continuous, with acceleration
    feed-forward (optionally with linear drag compensation).
Both return a :class:`Trajectory` (NED, yaw clockwise from north) and report the reached
max |v|, |a|, |jerk| and the duration.
"""

from bambi_fw.trajectory.csv_io import CSV_HEADER, read_csv, write_csv
from bambi_fw.trajectory.errors import TrajectoryInputError
from bambi_fw.trajectory.feasible import generate_feasible
from bambi_fw.trajectory.thesis import generate_thesis, sample_constant_speed
from bambi_fw.trajectory.types import Trajectory, TrajectoryGenerator

__all__ = [
    "CSV_HEADER",
    "Trajectory",
    "TrajectoryGenerator",
    "TrajectoryInputError",
    "generate_feasible",
    "generate_thesis",
    "read_csv",
    "sample_constant_speed",
    "write_csv",
]
