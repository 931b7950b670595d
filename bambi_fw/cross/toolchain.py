"""Locating the cross compiler, newlib and the emulator, with install hints."""

from __future__ import annotations

import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

from bambi_fw.cross.errors import ToolchainMissingError

#: program -> Debian package that provides it
PACKAGES: dict[str, str] = {
    "arm-none-eabi-gcc": "gcc-arm-none-eabi",
    "arm-none-eabi-size": "binutils-arm-none-eabi",
    "qemu-system-arm": "qemu-system-arm",
    "gcc": "gcc",
}
NEWLIB_PACKAGE = "libnewlib-arm-none-eabi"


@dataclass(frozen=True)
class Toolchain:
    """Absolute paths of the programs the cross-check runs."""

    cross_gcc: str
    cross_size: str
    qemu: str
    host_cc: str


def _which(program: str) -> str:
    path = shutil.which(program)
    if path is None:
        raise ToolchainMissingError(program, PACKAGES[program])
    return path


def _check_newlib(cross_gcc: str) -> None:
    # rdimon.specs comes with newlib; without it the compiler is there but cannot link.
    out = subprocess.run(
        [cross_gcc, "-print-file-name=rdimon.specs"], capture_output=True, text=True, check=False
    ).stdout.strip()
    if not out or not Path(out).is_absolute() or not Path(out).exists():
        raise ToolchainMissingError("newlib (rdimon.specs)", NEWLIB_PACKAGE)


def find_toolchain(need_qemu: bool = True) -> Toolchain:
    """Find every program; raises ToolchainMissingError naming the Debian package."""
    cross_gcc = _which("arm-none-eabi-gcc")
    cross_size = _which("arm-none-eabi-size")
    _check_newlib(cross_gcc)
    qemu = _which("qemu-system-arm") if need_qemu else ""
    return Toolchain(cross_gcc=cross_gcc, cross_size=cross_size, qemu=qemu,
                     host_cc=_which("gcc"))
