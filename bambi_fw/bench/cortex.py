"""Cortex-M4/M7 instructions per message, from the cross-check's qemu -icount run.

The counts come from :func:`bambi_fw.cross.run_cross_check` (the module built
with arm-none-eabi-gcc -O2, run under ``qemu-system-arm -icount shift=0``), run
here into a temporary build directory so they always match the current sources;
if the cross toolchain is missing, the last ``make cross-check`` summary is read
instead and marked with its age. Per message = a cycle that ingests a scan
(spec profile, element-direction table cached): ingest + thrust + apply.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any

#: cross-check vector cycles used for the counts
N_VECTORS = 3000
#: summary keys -> report keys
KEYS = {
    "cortex_m4_insns_per_msg": "cortex_m4_O2_insns_per_msg_spec_ingest",
    "cortex_m7_insns_per_msg": "cortex_m7_O2_insns_per_msg_spec_ingest",
}


def _pick(flat: dict[str, float]) -> dict[str, Any]:
    out: dict[str, Any] = {k: flat.get(src) for k, src in KEYS.items()}
    out["all_counts"] = {k: v for k, v in flat.items() if k.startswith(("cortex_m4_O2", "cortex_m7_O2"))}
    out["definition"] = ("qemu -icount guest instructions of ingest + thrust + apply for a cycle "
                         "that ingests a scan (spec profile, direction table cached), -O2, mean "
                         "over the cross-check's vector mix")
    return out


def read_counts(n_vectors: int = N_VECTORS) -> dict[str, Any]:
    """``cortex_m4_insns_per_msg`` / ``cortex_m7_insns_per_msg`` (None when unavailable),
    ``source`` and, when they are missing, ``reason``."""
    try:
        from bambi_fw.cross import (
            CrossCheckError,
            instruction_counts,
            run_cross_check,
        )
        from bambi_fw.cross.errors import ToolchainMissingError
        from bambi_fw.cross.targets import NATIVE, SUMMARY_PATH
    except ImportError as exc:
        return {"reason": f"bambi_fw.cross not available ({exc})"}
    try:
        with tempfile.TemporaryDirectory(prefix="bf_bench_cross_") as tmp:
            t0 = time.perf_counter()
            rep = run_cross_check(target="all", n_vectors=n_vectors, opts=("O2",),
                                  build_dir=Path(tmp), reference=False)
            out = _pick(rep.flat_insns())
            out["source"] = (f"run_cross_check(all, O2, {n_vectors} vectors) in a temporary "
                             f"build dir, {time.perf_counter() - t0:.1f} s; bit-exact vs host: "
                             f"{getattr(rep, 'ok', None)}")
            return out
    except ToolchainMissingError as exc:
        missing = str(exc)
    except CrossCheckError as exc:
        return {"reason": f"cross-check failed: {exc}"}
    try:
        flat = instruction_counts()
    except CrossCheckError as exc:
        return {"reason": f"{missing}; and {exc}"}
    out = _pick(flat)
    newest_src = max(p.stat().st_mtime for p in (NATIVE / "src").glob("*.c"))
    age = "older than native/src (stale)" if SUMMARY_PATH.stat().st_mtime < newest_src else "current"
    out["source"] = f"{SUMMARY_PATH} ({age}); live run impossible: {missing}"
    return out
