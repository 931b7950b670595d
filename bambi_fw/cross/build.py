"""Cross builds of the avoidance module: objects, sizes, stack depths, test image.

Each (target, -O level) gets build/cross/<target>-<O>/ with the module objects
(plus their .su and .ci files from -fstack-usage -fcallgraph-info=su) and the
bare-metal image ``image.elf``. The host build of the same runner goes to
build/cross/host/.
"""

from __future__ import annotations

import re
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

from bambi_fw.cross.errors import CrossCheckError
from bambi_fw.cross.targets import (
    ARM_DIR,
    CORE_FLAGS,
    HOST_CLOCK_SOURCE,
    LINKER_SCRIPT,
    MODULE_SOURCES,
    NATIVE,
    PUBLIC_FUNCTIONS,
    RUNNER_SOURCE,
    STARTUP_SOURCE,
    Target,
)
from bambi_fw.cross.toolchain import Toolchain

SECTION_FLAGS = ("-ffunction-sections", "-fdata-sections")
INCLUDES = (f"-I{NATIVE / 'include'}", f"-I{ARM_DIR}")


@dataclass(frozen=True)
class SectionSizes:
    """Section totals, bytes."""

    text: int
    data: int
    bss: int


@dataclass(frozen=True)
class StackDepth:
    """Stack use of one function, bytes.

    Attributes:
        frame: the function's own frame (-fstack-usage).
        worst_case: frame plus the deepest call chain below it (-fcallgraph-info=su).
        qualifier: "static" when every frame in the chain is static (exact bound).
        unresolved: callees outside the module (library), not included in worst_case.
    """

    frame: int
    worst_case: int
    qualifier: str
    unresolved: tuple[str, ...] = ()


@dataclass
class BuildResult:
    """Everything one cross build produced."""

    target: str
    opt: str
    directory: Path
    image: Path
    module_sizes: SectionSizes
    object_sizes: dict[str, SectionSizes]
    image_sizes: SectionSizes
    stack: dict[str, StackDepth] = field(default_factory=dict)


def _run(cmd: list[str], cwd: Path | None = None) -> str:
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise CrossCheckError(
            f"command failed ({proc.returncode}): {' '.join(cmd)}\n{proc.stderr.strip()}"
        )
    return proc.stdout


def _sizes(tools: Toolchain, paths: list[Path]) -> dict[Path, SectionSizes]:
    out = _run([tools.cross_size, "-B", *map(str, paths)])
    res: dict[Path, SectionSizes] = {}
    for line, path in zip(out.strip().splitlines()[1:], paths):
        text, data, bss = (int(v) for v in line.split()[:3])
        res[path] = SectionSizes(text=text, data=data, bss=bss)
    return res


_NODE = re.compile(r'node: \{ title: "([^"]+)" label: "[^"]*?\\n[^"]*?(?:\\n(\d+) bytes \(([^)]+)\))?"')
_EDGE = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')


def parse_callgraph(ci_files: list[Path]) -> dict[str, StackDepth]:
    """Worst-case stack depth per function from GCC's -fcallgraph-info=su output."""
    frames: dict[str, tuple[int, str]] = {}
    calls: dict[str, set[str]] = {}
    for ci in ci_files:
        text = ci.read_text()
        for name, size, qual in _NODE.findall(text):
            if size:
                frames[name] = (int(size), qual)
        for src, dst in _EDGE.findall(text):
            calls.setdefault(src, set()).add(dst)
    memo: dict[str, StackDepth] = {}

    def depth(fn: str, path: tuple[str, ...]) -> StackDepth:
        if fn in memo:
            return memo[fn]
        if fn in path:
            raise CrossCheckError(f"recursion in the call graph: {' -> '.join((*path, fn))}")
        frame, qual = frames[fn]
        deepest, unresolved, quals = 0, set(), {qual}
        for callee in sorted(calls.get(fn, ())):
            if callee not in frames:
                unresolved.add(callee)
                continue
            sub = depth(callee, (*path, fn))
            deepest = max(deepest, sub.worst_case)
            unresolved.update(sub.unresolved)
            quals.add(sub.qualifier)
        res = StackDepth(frame=frame, worst_case=frame + deepest,
                         qualifier="static" if quals == {"static"} else ",".join(sorted(quals)),
                         unresolved=tuple(sorted(unresolved)))
        memo[fn] = res
        return res

    return {fn: depth(fn, ()) for fn in frames}


def build_target(tools: Toolchain, target: Target, opt: str, build_dir: Path) -> BuildResult:
    """Compile the module and link the test image for one target and -O level."""
    out = (build_dir / f"{target.name}-{opt}").resolve()
    out.mkdir(parents=True, exist_ok=True)
    cflags = [*target.cpu_flags, f"-{opt}", *CORE_FLAGS, *SECTION_FLAGS]
    objects: list[Path] = []
    for src in MODULE_SOURCES:
        obj = out / src.replace(".c", ".o")
        _run([tools.cross_gcc, *cflags, *INCLUDES, "-fstack-usage", "-fcallgraph-info=su",
              "-c", str(NATIVE / "src" / src), "-o", str(obj)], cwd=out)
        objects.append(obj)
    harness: list[Path] = []
    for src in (RUNNER_SOURCE, STARTUP_SOURCE):
        obj = out / src.replace(".c", ".o")
        _run([tools.cross_gcc, *cflags, *INCLUDES, "-c", str(ARM_DIR / src), "-o", str(obj)])
        harness.append(obj)
    image = out / "image.elf"
    _run([tools.cross_gcc, *target.cpu_flags, "--specs=rdimon.specs", "-nostartfiles",
          "-T", str(ARM_DIR / LINKER_SCRIPT), "-Wl,--gc-sections",
          f"-Wl,-Map={out / 'image.map'}", *map(str, harness), *map(str, objects),
          "-o", str(image)])
    sizes = _sizes(tools, [*objects, image])
    obj_sizes = {p.name: sizes[p] for p in objects}
    module = SectionSizes(
        text=sum(s.text for s in obj_sizes.values()),
        data=sum(s.data for s in obj_sizes.values()),
        bss=sum(s.bss for s in obj_sizes.values()),
    )
    graph = parse_callgraph([o.with_suffix(".ci") for o in objects])
    stack = {fn: graph[fn] for fn in PUBLIC_FUNCTIONS if fn in graph}
    return BuildResult(target=target.name, opt=opt, directory=out, image=image,
                       module_sizes=module, object_sizes=obj_sizes, image_sizes=sizes[image],
                       stack=stack)


def build_host_runner(tools: Toolchain, build_dir: Path, opt: str = "O2") -> Path:
    """The same runner and module sources, compiled for the host (x86-64)."""
    out = (build_dir / "host").resolve()
    out.mkdir(parents=True, exist_ok=True)
    exe = out / "bf_xv_runner"
    _run([tools.host_cc, f"-{opt}", *CORE_FLAGS, *INCLUDES,
          *(str(NATIVE / "src" / s) for s in MODULE_SOURCES),
          str(ARM_DIR / RUNNER_SOURCE), str(ARM_DIR / HOST_CLOCK_SOURCE), "-o", str(exe)])
    return exe
