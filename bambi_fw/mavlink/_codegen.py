"""Generate the dialect bindings from mavlink_defs/bambi.xml with pymavlink's mavgen.

Runs at build time (setup.py, ``make gen``); it must import nothing from bambi_fw,
because the package is not installed yet when setup.py calls it.
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
XML = ROOT / "mavlink_defs" / "bambi.xml"
PY_OUT = ROOT / "bambi_fw" / "mavlink" / "generated"
C_OUT = ROOT / "native" / "generated"


def _stage_xml(tmp: Path) -> Path:
    """Copy bambi.xml next to the upstream XMLs it includes (common -> standard -> minimal)."""
    import pymavlink

    upstream = Path(pymavlink.__file__).parent / "dialects" / "v20"
    tmp.mkdir(parents=True, exist_ok=True)
    for name in ("common.xml", "standard.xml", "minimal.xml"):
        shutil.copy(upstream / name, tmp / name)
    shutil.copy(XML, tmp / "bambi.xml")
    return tmp / "bambi.xml"


def _mavgen(xml: Path, out: str, lang: str) -> None:
    from pymavlink.generator import mavgen

    opts = mavgen.Opts(out, wire_protocol="2.0", language=lang, validate=True, strict_units=True)
    if not mavgen.mavgen(opts, [str(xml)]):
        raise RuntimeError(f"mavgen failed for {xml} ({lang})")


def _up_to_date(target: Path) -> bool:
    return target.exists() and target.stat().st_mtime >= XML.stat().st_mtime


def generate_python(force: bool = False) -> Path:
    """Write bambi_fw/mavlink/generated/bambi.py (MAVLink 2 dialect module)."""
    target = PY_OUT / "bambi.py"
    if force or not _up_to_date(target):
        xml = _stage_xml(ROOT / "build" / "mavgen-xml")
        PY_OUT.mkdir(parents=True, exist_ok=True)
        os.environ["MAVLINK20"] = "1"
        _mavgen(xml, str(PY_OUT / "bambi"), "Python3")
        (PY_OUT / "__init__.py").write_text('"""mavgen output for mavlink_defs/bambi.xml (generated)."""\n')
    return target


def generate_c(force: bool = False) -> Path:
    """Write native/generated/bambi/ (mavgen C headers, MAVLink 2)."""
    target = C_OUT / "bambi" / "bambi.h"
    if force or not _up_to_date(target):
        xml = _stage_xml(ROOT / "build" / "mavgen-xml")
        C_OUT.mkdir(parents=True, exist_ok=True)
        _mavgen(xml, str(C_OUT), "C")
    return target


if __name__ == "__main__":
    force = "--force" in sys.argv
    print(generate_python(force))
    print(generate_c(force))
