"""Real PX4 in the loop: the avoidance module as a PX4 firmware patch (native/px4/), built into
PX4 SITL with the SIH simulator, started and stopped from Python, with a lidar bridge, the
bit-exact replay of PX4's ULog through the host build, and the flights that exercise it.

Stable API (used by other test suites): :class:`Px4Sitl` (start/stop one instance, its ports,
its log folder), :func:`built_binary`, :func:`sources_available`, :data:`HOW_TO_GET`.
"""

from bambi_fw.px4.build import (HOW_TO_GET, Px4BuildConfig, Px4BuildError, Px4SourcesUnavailable, built_binary,
                                sources_available)
from bambi_fw.px4.launcher import Px4Ports, Px4Sitl, Px4SitlError

__all__ = ["HOW_TO_GET", "Px4BuildConfig", "Px4BuildError", "Px4Ports", "Px4Sitl", "Px4SitlError",
           "Px4SourcesUnavailable", "built_binary", "sources_available"]
