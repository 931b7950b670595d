"""CFFI build of the simulation core ``bambi_fw.sim._simcore``.

The simulation loop (native/sim/*.c) calls the avoidance module directly at the
sensor and control rates, so the module's own sources (native/src/*.c) are
compiled into this extension too, with the same reproducibility flags
(no FMA contraction). The sim itself computes the plant in double on purpose,
so -Wdouble-promotion is not used here. The cdef is the module's cdef (same order as
bambi_fw/_ffi_build.py) followed by native/sim/cdef/bf_sim.cdef.h.
"""

import importlib.util
from pathlib import Path

from cffi import FFI

ROOT = Path(__file__).resolve().parent.parent.parent
NATIVE = ROOT / "native"


def _module_cdef_order() -> list[str]:
    # Reuse the module build's order instead of restating it here.
    spec = importlib.util.spec_from_file_location("_bambi_ffi_build", ROOT / "bambi_fw/_ffi_build.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return list(mod.CDEF_ORDER)


CFLAGS = [
    "-std=c99",
    "-O2",
    "-ffp-contract=off",
    "-fno-math-errno",
    "-Wall",
    "-Wextra",
]

_cdef_parts = [(NATIVE / "cdef" / f"{name}.cdef.h").read_text() for name in _module_cdef_order()]
_cdef_parts.append((NATIVE / "sim" / "cdef" / "bf_sim.cdef.h").read_text())

_sources = sorted((NATIVE / "src").glob("*.c")) + sorted((NATIVE / "sim").glob("*.c"))

ffi = FFI()
ffi.cdef("\n".join(_cdef_parts))
ffi.set_source(
    "bambi_fw.sim._simcore",
    '#include "bambi/bambi.h"\n#include "bambi_sim/bf_sim.h"\n',
    sources=[str(p.relative_to(ROOT)) for p in _sources],
    include_dirs=[str(NATIVE / "include"), str(NATIVE / "sim")],
    # mavgen headers for the module's frame path, as system headers (packed-member warnings)
    extra_compile_args=CFLAGS + ["-isystem", str(NATIVE / "generated")],
    libraries=["m"],
)

if __name__ == "__main__":
    ffi.compile(verbose=True)
