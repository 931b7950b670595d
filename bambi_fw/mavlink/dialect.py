"""The mavgen-generated Python dialect of mavlink_defs/bambi.xml (MAVLink 2)."""

from __future__ import annotations

import functools
import os
from types import ModuleType


@functools.lru_cache(maxsize=1)
def dialect() -> ModuleType:
    """Import the generated dialect module (built by setup.py / ``make gen``)."""
    os.environ.setdefault("MAVLINK20", "1")
    try:
        from bambi_fw.mavlink.generated import bambi
    except ImportError as exc:  # pragma: no cover - only on a broken install
        raise ImportError(
            "bambi_fw.mavlink.generated.bambi is missing: run `make gen` or reinstall the "
            "package (setup.py generates it with mavgen)"
        ) from exc
    return bambi


def new_mavlink(srcSystem: int = 1, srcComponent: int = 1) -> object:
    """A MAVLink 2 encoder/decoder of the bambi dialect with no transport attached."""
    return dialect().MAVLink(None, srcSystem=srcSystem, srcComponent=srcComponent)
