"""Exceptions of the simulator (part of the package's one exception tree)."""

from __future__ import annotations

from bambi_fw.errors import BambiError, BambiValueError


class SimConfigError(BambiValueError):
    """A simulation parameter, world primitive or setpoint is invalid; the message names it."""


class SimStateError(BambiError, RuntimeError):
    """The simulation was used out of order (e.g. stepping after a terminal exit)."""
