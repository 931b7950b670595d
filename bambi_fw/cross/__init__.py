"""Cross-compiled firmware validation: the avoidance module built with
arm-none-eabi-gcc for Cortex-M4F and Cortex-M7, run in qemu-system-arm on
vector sequences and compared bit for bit with the host build and, within the
differential test's tolerance, with the numpy reference.

Entry points: :func:`run_cross_check` (everything), :func:`instruction_counts`
(instructions per message from build/cross/summary.json), ``bambi-fw cross-check``.
"""

from bambi_fw.cross.check import (
    CrossCheckReport,
    InsnCounts,
    instruction_counts,
    run_cross_check,
    write_summary,
)
from bambi_fw.cross.errors import CrossCheckError, ToolchainMissingError
from bambi_fw.cross.targets import OPT_LEVELS, SUMMARY_PATH, TARGETS, Target
from bambi_fw.cross.vectors import VectorSet, generate

__all__ = [
    "CrossCheckError",
    "CrossCheckReport",
    "InsnCounts",
    "OPT_LEVELS",
    "SUMMARY_PATH",
    "TARGETS",
    "Target",
    "ToolchainMissingError",
    "VectorSet",
    "generate",
    "instruction_counts",
    "run_cross_check",
    "write_summary",
]
