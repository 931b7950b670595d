"""Exceptions raised by the geodesy helpers."""

from __future__ import annotations

from bambi_fw.errors import BambiValueError


class GeoInputError(BambiValueError):
    """A coordinate or origin is out of range or not finite; the message names it and the fix."""
