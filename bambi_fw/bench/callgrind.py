"""Deterministic host instruction counts of the batch entry point (valgrind callgrind).

native/bench/bf_bench_batch.c is compiled with the CFFI build's flags against
native/src and run under ``valgrind --tool=callgrind
--toggle-collect=bf_avoidance_batch`` for two batch sizes of the same workload;
the difference of the counts divided by the difference of the sizes is the
steady-state cost of one cycle (ingest + thrust + apply), without the one-off
element-direction table build of the first scan.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from bambi_fw.bench.workload import make_workload

ROOT = Path(__file__).resolve().parents[2]
NATIVE = ROOT / "native"
HARNESS = NATIVE / "bench" / "bf_bench_batch.c"
#: the entry point whose inclusive cost is collected
ENTRY = "bf_avoidance_batch"


@dataclass(frozen=True)
class CallgrindCount:
    """Instructions (Ir) for one workload.

    Attributes:
        valid: valid readings per scan.
        n_small / n_large: the two batch sizes counted.
        ir_small / ir_large: instructions inside bf_avoidance_batch for each size.
        insns_per_msg: (ir_large - ir_small) / (n_large - n_small).
        first_msg_extra_insns: one-off cost on top (table build of the first scan).
        self_per_msg: per-function self cost of the large run / n_large, top entries.
    """

    valid: int
    n_small: int
    n_large: int
    ir_small: int
    ir_large: int
    insns_per_msg: float
    first_msg_extra_insns: float
    self_per_msg: dict[str, float] = field(default_factory=dict)


def available() -> str | None:
    """None if callgrind counts can be taken, else why not."""
    if shutil.which("valgrind") is None:
        return "valgrind not installed (apt-get install valgrind)"
    if shutil.which("gcc") is None and shutil.which("cc") is None:
        return "no C compiler (gcc/cc) for the host harness"
    if not HARNESS.exists() or not (NATIVE / "src").is_dir():
        return f"native sources not found under {NATIVE}"
    return None


def build_harness(outdir: Path) -> Path:
    """Compile the harness with the same flags as the CFFI extension."""
    from bambi_fw._ffi_build import CFLAGS

    cc = shutil.which("gcc") or shutil.which("cc") or "cc"
    exe = outdir / "bf_bench_batch"
    srcs = [str(HARNESS)] + [str(p) for p in sorted((NATIVE / "src").glob("*.c"))]
    subprocess.run([cc, *CFLAGS, "-I", str(NATIVE / "include"), *srcs, "-o", str(exe)],
                   check=True, capture_output=True, text=True)
    return exe


_TOTALS = re.compile(r"^(?:totals|summary):\s+(\d+)", re.MULTILINE)
_ANNOT = re.compile(r"^\s*([\d,]+)\s+\([\s\d.]+%\)\s+\S*?:(\w+)\s", re.MULTILINE)


def _count(exe: Path, workload: Path, n: int, out: Path) -> int:
    subprocess.run(
        ["valgrind", "--tool=callgrind", f"--toggle-collect={ENTRY}",
         f"--callgrind-out-file={out}", str(exe), str(workload), str(n)],
        check=True, capture_output=True, text=True,
    )
    m = _TOTALS.search(out.read_text())
    if m is None:  # pragma: no cover - callgrind format change
        raise RuntimeError(f"no totals line in {out}")
    return int(m.group(1))


def _self_costs(out: Path, n: int, top: int = 8) -> dict[str, float]:
    if shutil.which("callgrind_annotate") is None:
        return {}
    text = subprocess.run(["callgrind_annotate", "--inclusive=no", str(out)],
                          check=True, capture_output=True, text=True).stdout
    costs: dict[str, float] = {}
    for m in _ANNOT.finditer(text):
        name = m.group(2)
        if name not in costs:
            costs[name] = int(m.group(1).replace(",", "")) / n
        if len(costs) >= top:
            break
    return costs


def count(valid_counts: list[int], n_small: int = 200, n_large: int = 1200) -> list[CallgrindCount]:
    """Callgrind counts for each number of valid readings (raises if unavailable)."""
    reason = available()
    if reason is not None:
        raise RuntimeError(reason)
    results = []
    with tempfile.TemporaryDirectory(prefix="bf_callgrind_") as tmp:
        d = Path(tmp)
        exe = build_harness(d)
        for valid in valid_counts:
            wl_path = d / f"workload_{valid}.bin"
            make_workload(n_large, valid).write(wl_path)
            ir_s = _count(exe, wl_path, n_small, d / f"cg_{valid}_s.out")
            ir_l = _count(exe, wl_path, n_large, d / f"cg_{valid}_l.out")
            per = (ir_l - ir_s) / (n_large - n_small)
            results.append(CallgrindCount(
                valid=valid, n_small=n_small, n_large=n_large, ir_small=ir_s, ir_large=ir_l,
                insns_per_msg=per, first_msg_extra_insns=ir_s - per * n_small,
                self_per_msg=_self_costs(d / f"cg_{valid}_l.out", n_large),
            ))
    return results
