"""Exceptions of the cross-check (all under bambi_fw.errors.BambiError)."""

from __future__ import annotations

from bambi_fw.errors import BambiError


class CrossCheckError(BambiError, RuntimeError):
    """The cross build, the emulator run or the vector I/O failed."""


class ToolchainMissingError(CrossCheckError):
    """A required program is not installed; the message names the Debian package."""

    def __init__(self, program: str, package: str) -> None:
        self.program = program
        self.package = package
        super().__init__(
            f"{program} not found: install the Debian package {package} "
            f"(sudo apt-get install --no-install-recommends {package}; `make deps-apt` "
            f"installs every package the tests need)"
        )
