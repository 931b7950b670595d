"""CFFI build of the avoidance core (API / out-of-line mode).

The C sources in native/src are compiled with the same strict, bit-reproducible
flags the firmware uses (no FMA contraction, float32 only); the cdef is the
union of native/cdef/*.cdef.h, so Python reads every constant from C.
"""

from pathlib import Path

from cffi import FFI

ROOT = Path(__file__).resolve().parent.parent
NATIVE = ROOT / "native"

# Order matters: bf_status first (others use bf_status_t).
CDEF_ORDER = [
    "bf_status", "bf_math", "bf_lpf", "bf_obstacle", "bf_saturate", "bf_avoidance", "bf_frame",
]

CFLAGS = [
    "-std=c99",
    "-O2",
    "-ffp-contract=off",
    "-fno-math-errno",
    "-Wall",
    "-Wextra",
    "-Wdouble-promotion",
    "-Wconversion",
]

ffi = FFI()
ffi.cdef("\n".join((NATIVE / "cdef" / f"{name}.cdef.h").read_text() for name in CDEF_ORDER))
ffi.set_source(
    "bambi_fw._native",
    '#include "bambi/bambi.h"\n',
    sources=[str(p.relative_to(ROOT)) for p in sorted((NATIVE / "src").glob("*.c"))],
    include_dirs=[str(NATIVE / "include")],
    extra_compile_args=CFLAGS,
)

if __name__ == "__main__":
    ffi.compile(verbose=True)
