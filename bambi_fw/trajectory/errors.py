"""Exceptions raised by the trajectory generators."""

from __future__ import annotations

from bambi_fw.errors import BambiValueError


class TrajectoryInputError(BambiValueError):
    """A path, limit or rate is unusable; the message names it and the fix."""
