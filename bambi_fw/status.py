"""Status codes of the C core, read from the compiled module (never retyped here)."""

from __future__ import annotations

import enum

from bambi_fw._native import ffi


def _c_enum() -> dict[str, int]:
    relements: dict[str, int] = ffi.typeof("bf_status_t").relements
    return dict(sorted(relements.items(), key=lambda kv: kv[1]))


Status = enum.IntEnum("Status", _c_enum())  # type: ignore[misc]
Status.__doc__ = (
    "bf_status_t: 0 OK, positive informational, negative errors (blocks of 100 per concept)."
)
