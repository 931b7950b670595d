"""Exceptions raised by the coverage planner."""

from __future__ import annotations

from bambi_fw.errors import BambiValueError


class CoverageInputError(BambiValueError):
    """A field, camera or planning option is unusable; the message names it and the fix."""
