"""The patch in flight-controller firmware: px4_fmu-v6x (Cortex-M7) and px4_fmu-v4 (Cortex-M4F).

For each board the patched and the unpatched firmware are built (bambi_fw.px4.build, NuttX,
ccache), and from the builds this module reports:

- sizes: ELF sections of both firmwares and their difference, and the module's symbols (those
  defined in its objects and in the hook's) by size in the patched ELF;
- stack: every module object (and the hook's) is compiled again with the exact command of
  compile_commands.json plus ``-fstack-usage -fcallgraph-info=su``; the code of the result is
  checked to be the firmware object's (the options do not change code generation) and the
  worst case per public function comes from the call graph (bambi_fw.cross.build);
- the firmware objects in emulation: the module's ``.o`` files **of the PX4 build** are linked
  with the cross-check runner (native/arm, compiled with the board's CPU options as PX4 has
  them) and run in qemu-system-arm (mps2-an500 for the M7, mps2-an386 for the M4), bit for bit
  against the host CFFI build, with instruction counts per cycle;
- CPU budget: instructions per cycle x cycles per instruction x the position controller's rate,
  as a share of the board's core.
"""

from __future__ import annotations

import json
import re
import shlex
import subprocess
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable

from bambi_fw.px4.build import FMU_BOARDS, ROOT, Px4BuildConfig, Px4BuildError, built_binary, fmu_config

#: the qemu machine of each board's CPU (bambi_fw.cross.targets)
BOARD_TARGET = {"fmu-v6x": "cortex-m7", "fmu-v4": "cortex-m4"}
#: the core clock of each board's MCU, Hz (STM32H753 480 MHz; STM32F427 168 MHz)
BOARD_CLOCK_HZ = {"fmu-v6x": 480e6, "fmu-v4": 168e6}
#: MCU of each board
BOARD_MCU = {"fmu-v6x": "STM32H753, Cortex-M7 480 MHz", "fmu-v4": "STM32F427, Cortex-M4F 168 MHz"}
#: the position controller's rate the budget is stated for (PX4 runs mc_pos_control at the
#: estimator's rate, up to 250 Hz)
RATE_HZ = 250.0
#: compile_commands.json "output" of the module's objects and of the hook's
MODULE_DIR_MARK = "/bambi_avoidance.dir/"
HOOK_DIR_MARK = "/BambiAvoidance.dir/"
#: PX4's value-changing float options and the module's overrides (0001-lib-bambi_avoidance.patch)
PX4_FLOAT_FLAGS = ("-freciprocal-math", "-fno-signed-zeros", "-fno-trapping-math")
OVERRIDES = ("-fno-reciprocal-math", "-fsigned-zeros", "-ftrapping-math", "-fno-associative-math",
             "-fno-unsafe-math-optimizations", "-fno-finite-math-only", "-ffp-contract=off",
             "-fexcess-precision=standard")
OUT_DIR = ROOT / "build" / "px4" / "fmu"


class FmuError(RuntimeError):
    """A firmware report step failed (message names the step and the fix)."""


def _run(cmd: list[str], cwd: Path | None = None) -> str:
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise FmuError(f"command failed ({proc.returncode}): {' '.join(cmd)}\n{proc.stderr.strip()[-2000:]}")
    return proc.stdout


# ---------------------------------------------------------------- compile_commands.json


@dataclass(frozen=True)
class CompileEntry:
    """One object of the PX4 build: its source, object file and command (argument list)."""

    source: Path
    obj: Path
    directory: Path
    args: tuple[str, ...]


def compile_entries(cfg: Px4BuildConfig, mark: str = MODULE_DIR_MARK) -> list[CompileEntry]:
    """The module's (or, with HOOK_DIR_MARK, the hook's) objects from compile_commands.json."""
    path = cfg.build_dir / "compile_commands.json"
    if not path.is_file():
        raise FmuError(f"{path} missing: build {cfg.target} first (`make px4-fmu`)")
    out = []
    for e in json.loads(path.read_text()):
        o = e.get("output", "")
        if mark not in o:
            continue
        d = Path(e["directory"])
        out.append(CompileEntry(source=Path(e["file"]).resolve(), obj=(d / o).resolve(), directory=d,
                                args=tuple(shlex.split(e["command"]))))
    if not out:
        raise FmuError(f"{path}: no object under {mark!r} (is {cfg.target} patched?)")
    return sorted(out, key=lambda c: c.source.name)


def flag_order_ok(args: tuple[str, ...]) -> dict[str, bool]:
    """For each of PX4's value-changing options: its override comes later on the command line."""
    res = {}
    for px4_flag, ours in zip(PX4_FLOAT_FLAGS, OVERRIDES):
        res[px4_flag] = ours in args and (px4_flag not in args or
                                          max(i for i, a in enumerate(args) if a == ours) >
                                          max(i for i, a in enumerate(args) if a == px4_flag))
    return res


def cpu_flags(args: tuple[str, ...]) -> tuple[str, ...]:
    """The CPU / FPU / float-ABI options of a PX4 compile command."""
    return tuple(a for a in args if re.match(r"-m(cpu|fpu|float-abi|thumb|arch)\b", a))


def _compiler_args(args: tuple[str, ...]) -> list[str]:
    """A command without its ccache launcher."""
    a = list(args)
    while a and Path(a[0]).name == "ccache":
        a.pop(0)
    return a


def _with_output(args: list[str], obj: Path) -> list[str]:
    a = list(args)
    i = a.index("-o")
    a[i + 1] = str(obj)
    return a


def nuttx_config_current(cfg: Px4BuildConfig) -> bool:
    """PX4 configures NuttX inside the source tree (platforms/nuttx/NuttX/nuttx/.config and the
    headers made from it), so a tree holds one board's configuration at a time: the last board
    built. Recompiling a board's objects (stack, sizeof) needs its configuration in the tree."""
    tree = cfg.src_dir / "platforms/nuttx/NuttX/nuttx/.config"
    mine = cfg.build_dir / "NuttX/nuttx/.config"
    return tree.is_file() and mine.is_file() and tree.read_bytes() == mine.read_bytes()


# ---------------------------------------------------------------- sizes


def elf_sections(elf: Path) -> dict[str, int]:
    """Allocated ELF sections and their sizes, bytes (arm-none-eabi-size -A)."""
    secs = {}
    for line in _run(["arm-none-eabi-size", "-A", str(elf)]).splitlines()[2:]:
        parts = line.split()
        if len(parts) == 3 and parts[0].startswith(".") and not parts[0].startswith((".debug", ".comment",
                                                                                      ".ARM.attributes")):
            secs[parts[0]] = int(parts[1])
    return secs


def berkeley(elf: Path) -> dict[str, int]:
    """text / data / bss as arm-none-eabi-size (Berkeley) counts them."""
    line = _run(["arm-none-eabi-size", "-B", str(elf)]).splitlines()[1].split()
    return {"text": int(line[0]), "data": int(line[1]), "bss": int(line[2])}


def _defined(obj: Path) -> set[str]:
    names = set()
    for line in _run(["arm-none-eabi-nm", "--defined-only", str(obj)]).splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[1] in "TtDdBbRr":
            names.add(parts[2])
    return names


def module_symbols(elf: Path, objects: list[Path]) -> list[dict[str, Any]]:
    """Symbols the given objects define, as linked into the ELF (size, type, demangled name)."""
    mine: set[str] = set()
    for o in objects:
        mine |= _defined(o)
    rows = []
    for line in _run(["arm-none-eabi-nm", "-S", "--size-sort", str(elf)]).splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[3] in mine:
            rows.append({"name": parts[3], "size": int(parts[1], 16), "type": parts[2]})
    if rows:
        proc = subprocess.run(["arm-none-eabi-c++filt"], input="\n".join(r["name"] for r in rows),
                              capture_output=True, text=True, check=False)
        if proc.returncode == 0:
            for r, d in zip(rows, proc.stdout.splitlines()):
                r["demangled"] = d
    return sorted(rows, key=lambda r: -r["size"])


# ---------------------------------------------------------------- stack


def _code_fingerprint(obj: Path) -> str:
    """Disassembly with raw bytes and relocations, without the file-name header."""
    text = _run(["arm-none-eabi-objdump", "-d", "-r", str(obj)])
    return "\n".join(text.splitlines()[3:])


@dataclass
class StackReport:
    """Worst-case stack of the module's public functions, bytes, and the hook's frame."""

    worst_case: dict[str, int]
    frames: dict[str, int]
    qualifiers: dict[str, str]
    unresolved: dict[str, list[str]]
    hook_frame: int | None
    hook_worst_case: int | None
    same_code: bool
    #: MulticopterPositionControl::Run()'s own frame (it calls the hook), bytes
    run_frame: int | None = None
    #: the stack of the work queue mc_pos_control runs on (wq:nav_and_controllers), bytes
    wq_stack: int | None = None


def stack_usage(cfg: Px4BuildConfig, work: Path) -> StackReport:
    """Recompile the module's and the hook's objects with -fstack-usage -fcallgraph-info=su."""
    from bambi_fw.cross.build import parse_callgraph
    from bambi_fw.cross.targets import PUBLIC_FUNCTIONS

    work.mkdir(parents=True, exist_ok=True)
    cis, same = [], True
    hook_su: list[Path] = []
    for mark in (MODULE_DIR_MARK, HOOK_DIR_MARK):
        for e in compile_entries(cfg, mark):
            obj = work / (e.source.stem + ".o")
            args = _with_output(_compiler_args(e.args), obj)
            args[1:1] = ["-fstack-usage", "-fcallgraph-info=su"]
            _run(args, cwd=e.directory)
            same = same and _code_fingerprint(obj) == _code_fingerprint(e.obj)
            if mark == MODULE_DIR_MARK:
                cis.append(obj.with_suffix(".ci"))
            else:
                hook_su.append(obj.with_suffix(".su"))
    graph = parse_callgraph(cis)
    pub = {fn: graph[fn] for fn in PUBLIC_FUNCTIONS if fn in graph}
    hook_frame = None
    for su in hook_su:
        for line in su.read_text().splitlines():
            name, size = line.split("\t")[0], int(line.split("\t")[1])
            if "BambiAvoidance::update" in name:
                hook_frame = max(hook_frame or 0, size)
    called = ("bf_avoidance_init", "bf_avoidance_ingest", "bf_avoidance_thrust", "bf_avoidance_apply",
              "bf_avoidance_get_report")
    hook_worst = None if hook_frame is None else hook_frame + max(pub[f].worst_case for f in called if f in pub)
    run_frame = None
    for e in compile_entries(cfg, "/modules__mc_pos_control.dir/"):
        if e.source.name != "MulticopterPositionControl.cpp":
            continue
        obj = work / "MulticopterPositionControl.o"
        args = _with_output(_compiler_args(e.args), obj)
        args[1:1] = ["-fstack-usage"]
        _run(args, cwd=e.directory)
        rows = [(ln.split("\t")[0], int(ln.split("\t")[1])) for ln in obj.with_suffix(".su").read_text().splitlines()]
        def loc(n: str) -> str:
            m = re.match(r"^(.*?:\d+:\d+):", n)
            return m.group(1) if m else n

        where = next((loc(n) for n, _ in rows if n.endswith("MulticopterPositionControl::Run()")), None)
        # gcc splits Run() into a wrapper and a ".part.0" clone at the same source line: the chain is both
        run_frame = sum(sz for n, sz in rows if loc(n) == where) if where else None
    wq = None
    header = cfg.build_dir / "px4_boardconfig.h"
    if header.is_file():
        m = re.search(r"#define CONFIG_WQ_NAV_AND_CONTROLLERS_STACKSIZE (\d+)", header.read_text())
        wq = int(m.group(1)) if m else None
    return StackReport(run_frame=run_frame, wq_stack=wq, worst_case={k: v.worst_case for k, v in pub.items()},
                       frames={k: v.frame for k, v in pub.items()},
                       qualifiers={k: v.qualifier for k, v in pub.items()},
                       unresolved={k: list(v.unresolved) for k, v in pub.items() if v.unresolved},
                       hook_frame=hook_frame, hook_worst_case=hook_worst, same_code=same)


def hook_object_bytes(cfg: Px4BuildConfig, work: Path) -> dict[str, int]:
    """sizeof() of the hook object and of the module state, compiled with the hook's own command
    (mc_pos_control allocates its instance, which holds the hook, on the heap: this is the RAM
    the patch adds there, beside the ELF's .data/.bss)."""
    e = compile_entries(cfg, HOOK_DIR_MARK)[0]
    work.mkdir(parents=True, exist_ok=True)
    src = work / "bambi_sizeof.cpp"
    # arrays of the sizes to measure: nm -S reports them as symbol sizes
    src.write_text('#include "BambiAvoidance.hpp"\n'
                   'extern "C" { extern char bambi_sizeof_hook[sizeof(BambiAvoidance)];\n'
                   'char bambi_sizeof_hook[sizeof(BambiAvoidance)] = {1};\n'
                   'extern char bambi_sizeof_state[sizeof(bf_avoidance_t)];\n'
                   'char bambi_sizeof_state[sizeof(bf_avoidance_t)] = {1}; }\n')
    obj = work / "bambi_sizeof.o"
    args = _with_output(_compiler_args(e.args), obj)
    args[args.index("-c") + 1] = str(src)
    args.insert(1, f"-I{e.source.parent}")
    _run(args, cwd=e.directory)
    out: dict[str, int] = {}
    syms = _run(["arm-none-eabi-nm", "-S", str(obj)])
    for name in ("bambi_sizeof_hook", "bambi_sizeof_state"):
        m = re.search(rf"^[0-9a-f]+ ([0-9a-f]+) [A-Za-z] {name}$", syms, re.M)
        if not m:
            raise FmuError(f"{obj}: no {name}")
        out[name.replace("bambi_sizeof_", "")] = int(m.group(1), 16)
    return out


# ---------------------------------------------------------------- firmware objects in qemu


@dataclass
class FirmwareCheck:
    """The firmware's module objects run in qemu against the host build."""

    board: str
    target: str
    machine: str
    objects: list[str]
    cpu_flags: list[str]
    n_cycles: int
    n_vectors: int
    mismatches: int
    first_mismatch: int | None
    mismatch_fields: list[str]
    insns: dict[str, Any]
    qemu_s: float
    sizes_match_elf: bool


def _link_runner(cfg: Px4BuildConfig, objects: list[Path], cpu: tuple[str, ...], out: Path,
                 extra_cflags: tuple[str, ...] = ()) -> Path:
    from bambi_fw.cross.build import INCLUDES, SECTION_FLAGS
    from bambi_fw.cross.targets import ARM_DIR, CORE_FLAGS, LINKER_SCRIPT, RUNNER_SOURCE, STARTUP_SOURCE

    out.mkdir(parents=True, exist_ok=True)
    harness = []
    for src in (RUNNER_SOURCE, STARTUP_SOURCE):
        obj = out / src.replace(".c", ".o")
        _run(["arm-none-eabi-gcc", *cpu, "-O2", *CORE_FLAGS, *SECTION_FLAGS, *extra_cflags, *INCLUDES, "-c",
              str(ARM_DIR / src), "-o", str(obj)])
        harness.append(obj)
    image = out / "image.elf"
    _run(["arm-none-eabi-gcc", *cpu, "--specs=rdimon.specs", "-nostartfiles", "-T", str(ARM_DIR / LINKER_SCRIPT),
          "-Wl,--gc-sections", f"-Wl,-Map={out / 'image.map'}", *map(str, harness), *map(str, objects),
          "-o", str(image)])
    return image


def _function_sizes(path: Path, names: set[str]) -> dict[str, int]:
    res = {}
    for line in _run(["arm-none-eabi-nm", "-S", str(path)]).splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[2] in "Tt" and parts[3] in names:
            res[parts[3]] = int(parts[1], 16)
    return res


def firmware_objects(cfg: Px4BuildConfig) -> list[CompileEntry]:
    """The module's objects of the cross-check (bambi_fw.cross.targets.MODULE_SOURCES) in the PX4 build."""
    from bambi_fw.cross.targets import MODULE_SOURCES

    by_name = {e.source.name: e for e in compile_entries(cfg)}
    missing = [s for s in MODULE_SOURCES if s not in by_name]
    if missing:
        raise FmuError(f"{cfg.target}: compile_commands.json has no object for {missing}")
    for s in MODULE_SOURCES:
        if not by_name[s].obj.is_file():
            raise FmuError(f"{by_name[s].obj} missing: rebuild {cfg.target}")
    return [by_name[s] for s in MODULE_SOURCES]


def check_firmware_objects(cfg: Px4BuildConfig, n_vectors: int, seed: int, work: Path,
                           objects: list[Path] | None = None) -> FirmwareCheck:
    """Link the PX4 build's module objects (or the given ones) into the runner; run and compare."""
    from bambi_fw.cross.check import insn_counts
    from bambi_fw.cross.compare import compare_bits
    from bambi_fw.cross.runners import run_cffi, run_qemu
    from bambi_fw.cross.targets import TARGETS
    from bambi_fw.cross.toolchain import find_toolchain
    from bambi_fw.cross.vectors import generate

    tools = find_toolchain()
    target = TARGETS[BOARD_TARGET[cfg.board]]
    entries = firmware_objects(cfg)
    objs = objects or [e.obj for e in entries]
    cpu = cpu_flags(entries[0].args)
    if not cpu:
        raise FmuError(f"{cfg.target}: no -mcpu/-mfpu options in the module's compile command")
    image = _link_runner(cfg, objs, cpu, work)
    # the image holds the firmware's functions unchanged: same sizes as in the firmware ELF
    names: set[str] = set()
    for o in objs:
        names |= _defined(o)
    in_image = _function_sizes(image, names)
    in_elf = _function_sizes(cfg.elf, names)
    sizes_match = bool(in_image) and all(in_elf.get(k) == v for k, v in in_image.items() if k in in_elf) \
        and len(set(in_image) & set(in_elf)) > 0
    vs = generate(n_vectors, seed)
    host = run_cffi(vs)
    t0 = time.perf_counter()
    out = run_qemu(tools.qemu, target, image, vs, work)
    dt = time.perf_counter() - t0
    bits = compare_bits(host, out, "host", f"{cfg.target} objects on {target.machine}")
    ins = insn_counts(out.stats)
    import numpy as np

    return FirmwareCheck(board=cfg.board, target=target.name, machine=target.machine,
                         objects=[str(o) for o in objs], cpu_flags=list(cpu), n_cycles=bits.n_cycles,
                         n_vectors=int(np.count_nonzero(host.out["init_status"] == 0)),
                         mismatches=bits.n_mismatch, first_mismatch=bits.first, mismatch_fields=bits.fields,
                         insns=asdict(ins), qemu_s=round(dt, 1), sizes_match_elf=sizes_match)


def without_overrides(cfg: Px4BuildConfig, work: Path) -> list[Path]:
    """The module's objects compiled with PX4's command minus the module's float overrides (what
    PX4's own flags would make of it), to show whether the overrides matter."""
    work.mkdir(parents=True, exist_ok=True)
    objs = []
    for e in firmware_objects(cfg):
        obj = work / (e.source.stem + ".o")
        args = [a for a in _with_output(_compiler_args(e.args), obj) if a not in OVERRIDES]
        _run(args, cwd=e.directory)
        objs.append(obj)
    return objs


# ---------------------------------------------------------------- CPU budget

def cpu_share(insns: float, board: str, cpi: float, rate_hz: float = RATE_HZ) -> float:
    """Share of the board's core, as a fraction, for ``insns`` instructions per cycle at ``rate_hz``."""
    return insns * cpi * rate_hz / BOARD_CLOCK_HZ[board]


def budget(check: FirmwareCheck, cpi: float, rate_hz: float = RATE_HZ, scan_rate_hz: float = 20.0) -> dict[str, Any]:
    """CPU shares: the worst single cycle every cycle, the worst kind of cycle on average, and a
    loop at rate_hz with a scan every 1/scan_rate_hz (spec profile); cpi from instruction_mix."""
    by = check.insns["by_kind"]
    mx = check.insns["max_by_kind"]
    spec_scan, spec_none = by.get("spec_ingest", 0.0), by.get("spec_no_ingest", 0.0)
    worst_mean = max(by.values())
    worst_single = max(mx.values())
    typical = (scan_rate_hz * spec_scan + (rate_hz - scan_rate_hz) * spec_none) / rate_hz
    b = check.board
    return {
        "rate_hz": rate_hz, "scan_rate_hz": scan_rate_hz, "cpi": cpi, "clock_hz": BOARD_CLOCK_HZ[b],
        "insns_worst_single_cycle": round(worst_single), "insns_worst_kind_mean": round(worst_mean),
        "insns_spec_typical": round(typical),
        "share_worst_single_pct": round(100 * cpu_share(worst_single, b, cpi, rate_hz), 3),
        "share_worst_kind_pct": round(100 * cpu_share(worst_mean, b, cpi, rate_hz), 3),
        "share_spec_typical_pct": round(100 * cpu_share(typical, b, cpi, rate_hz), 3),
        "share_worst_single_pct_cpi1": round(100 * cpu_share(worst_single, b, 1.0, rate_hz), 3),
    }


# ---------------------------------------------------------------- the whole report


@dataclass
class BoardReport:
    board: str
    mcu: str
    build_s: dict[str, float] = field(default_factory=dict)
    ccache: dict[str, Any] = field(default_factory=dict)
    berkeley: dict[str, dict[str, int]] = field(default_factory=dict)
    sections: dict[str, dict[str, int]] = field(default_factory=dict)
    delta: dict[str, int] = field(default_factory=dict)
    section_delta: dict[str, int] = field(default_factory=dict)
    module_symbols: list[dict[str, Any]] = field(default_factory=list)
    module_bytes: dict[str, int] = field(default_factory=dict)
    heap: dict[str, int] = field(default_factory=dict)
    flag_order: dict[str, bool] = field(default_factory=dict)
    stack: dict[str, Any] = field(default_factory=dict)
    check: dict[str, Any] = field(default_factory=dict)
    check_without_overrides: dict[str, Any] = field(default_factory=dict)
    mix: dict[str, Any] = field(default_factory=dict)
    budget: dict[str, Any] = field(default_factory=dict)


def report_board(board: str, n_vectors: int, seed: int = 18, build: bool = True, unpatched: bool = True,
                 jobs: int | None = None, say: Callable[[str], None] = print,
                 out_dir: Path = OUT_DIR) -> BoardReport:
    """Build (unless already built) and measure one board."""
    from dataclasses import replace

    from bambi_fw.px4.build import build as px4_build

    rep = BoardReport(board=board, mcu=BOARD_MCU[board])
    cfgs = {"patched": fmu_config(board)}
    if unpatched:
        cfgs["unpatched"] = fmu_config(board, patched=False)
    for kind, cfg in list(cfgs.items()):
        if jobs:
            cfg = cfgs[kind] = replace(cfg, jobs=jobs)
        if build:
            say(f"building {cfg.target} ({kind})")
            res = px4_build(cfg)
            rep.build_s[kind] = res.build_s
            rep.ccache[kind] = {"hits": res.ccache_hits, "misses": res.ccache_misses, "jobs": res.jobs}
        elif built_binary(cfg) is None:
            if kind == "patched":
                raise Px4BuildError(f"{cfg.target} ({kind}) not built: run `make px4-fmu`")
            say(f"{cfg.target} ({kind}) not built: no size deltas for {board}")
            del cfgs[kind]
            continue
        else:
            j = cfg.build_dir / "bambi_build.json"
            if j.is_file():
                d = json.loads(j.read_text())
                rep.build_s[kind] = d.get("build_s")
                rep.ccache[kind] = {"hits": d.get("ccache_hits"), "misses": d.get("ccache_misses"),
                                    "jobs": d.get("jobs"), "from": str(j)}
        rep.berkeley[kind] = berkeley(cfg.elf)
        rep.sections[kind] = elf_sections(cfg.elf)
    cfg = cfgs["patched"]
    if "unpatched" in cfgs:
        a, b = rep.berkeley["patched"], rep.berkeley["unpatched"]
        rep.delta = {k: a[k] - b[k] for k in a}
        names = set(rep.sections["patched"]) | set(rep.sections["unpatched"])
        rep.section_delta = {n: rep.sections["patched"].get(n, 0) - rep.sections["unpatched"].get(n, 0)
                             for n in sorted(names)
                             if rep.sections["patched"].get(n, 0) != rep.sections["unpatched"].get(n, 0)}
    mod = compile_entries(cfg)
    hook = compile_entries(cfg, HOOK_DIR_MARK)
    rep.flag_order = {e.source.name: all(flag_order_ok(e.args).values()) for e in mod}
    rep.module_symbols = module_symbols(cfg.elf, [e.obj for e in (*mod, *hook)])
    core = set()
    for e in mod:
        core |= _defined(e.obj)
    rep.module_bytes = {
        "module_text": sum(r["size"] for r in rep.module_symbols if r["name"] in core and r["type"] in "Tt"),
        "module_rodata": sum(r["size"] for r in rep.module_symbols if r["name"] in core and r["type"] in "Rr"),
        "module_data_bss": sum(r["size"] for r in rep.module_symbols if r["name"] in core and r["type"] in "DdBb"),
        "hook_text": sum(r["size"] for r in rep.module_symbols if r["name"] not in core and r["type"] in "Tt"),
    }
    work = out_dir / board
    if not nuttx_config_current(cfg):
        raise FmuError(f"{cfg.src_dir} holds another board's NuttX configuration (PX4 configures NuttX in the "
                       f"source tree): build {cfg.target} again (`bambi-fw px4 build --board {board}`), then measure")
    rep.heap = hook_object_bytes(cfg, work / "sizeof")
    say(f"{cfg.target}: stack usage")
    rep.stack = asdict(stack_usage(cfg, work / "stack"))
    say(f"{cfg.target}: firmware objects in qemu, {n_vectors} vectors")
    chk = check_firmware_objects(cfg, n_vectors, seed, work / "qemu")
    rep.check = asdict(chk)
    say(f"{cfg.target}: instruction mix (qemu TB trace)")
    core_fns: set[str] = set()
    for e in firmware_objects(cfg):
        core_fns |= _defined(e.obj)
    mix = instruction_mix(work / "qemu" / "image.elf", board, 300, seed, work / "mix", core_fns)
    rep.mix = asdict(mix)
    rep.budget = budget(chk, mix.cpi)
    say(f"{cfg.target}: the same objects without the float overrides")
    objs = without_overrides(cfg, work / "no-overrides")
    rep.check_without_overrides = asdict(check_firmware_objects(cfg, n_vectors, seed, work / "qemu-no-overrides",
                                                                objects=objs))
    return rep


def run(boards: tuple[str, ...] = FMU_BOARDS, n_vectors: int = 100_000, build: bool = True, unpatched: bool = True,
        jobs: int | None = None, out_dir: Path = OUT_DIR, say: Callable[[str], None] = print) -> dict[str, Any]:
    """Every board; writes <out_dir>/summary.json and summary.md."""
    for b in boards:
        if b not in FMU_BOARDS:
            raise ValueError(f"boards: {b!r} is not one of {', '.join(FMU_BOARDS)}")
    out_dir = out_dir.resolve()  # the compiles run in PX4's build folder
    out_dir.mkdir(parents=True, exist_ok=True)
    reps = [report_board(b, n_vectors, build=build, unpatched=unpatched, jobs=jobs, say=say, out_dir=out_dir)
            for b in boards]
    # boards measured earlier stay in the summary (a tree holds one board's NuttX configuration,
    # so boards may be measured one after the other)
    old = out_dir / "summary.json"
    boards = json.loads(old.read_text()).get("boards", {}) if old.is_file() else {}
    boards.update({r.board: asdict(r) for r in reps})
    doc = {"n_vectors": n_vectors, "rate_hz": RATE_HZ, "boards": dict(sorted(boards.items(), reverse=True)),
           "ok": all(r["check"]["mismatches"] == 0 and r["stack"]["same_code"] and all(r["flag_order"].values())
                     for r in boards.values())}
    (out_dir / "summary.json").write_text(json.dumps(doc, indent=1) + "\n")
    (out_dir / "summary.md").write_text(markdown(doc))
    return doc


def markdown(doc: dict[str, Any]) -> str:
    """The README tables from a summary: sizes / stack / build, then bits / instructions / CPU."""
    def n(v: Any) -> str:
        return "-" if v is None else (f"{v:,}" if isinstance(v, int) else str(v))

    a = ["| board | last build [s] patched / unpatched (-j2, ccache) | flash delta [B] (text + data) | RAM delta [B] (data + bss) "
         "| module .text / hook .text [B] | module .data + .bss [B] | heap: hook object (module state) [B] "
         "| worst stack [B]: ingest / thrust / apply "
         "| hook frame / hook chain / Run() + hook chain, of wq [B] |",
         "|---|---|---|---|---|---|---|---|---|"]
    b = ["| board | vectors (cycles) | mismatches vs host | without the float overrides | insns/cycle spec: no scan "
         "/ scan / scan braking / rebuild braking / worst single | thesis2018 / eq2018 scan | CPI (TB trace) "
         "| CPU at 250 Hz: worst single / typical spec [%] |",
         "|---|---|---|---|---|---|---|---|"]
    for brd, r in doc["boards"].items():
        d = r["delta"] or {}
        st = r["stack"]
        wc = st["worst_case"]
        bs = r["build_s"]
        chain = None if st.get("run_frame") is None or st["hook_worst_case"] is None else \
            st["run_frame"] + st["hook_worst_case"]
        a.append(f"| {brd} ({r['mcu']}) | {n(bs.get('patched'))} / {n(bs.get('unpatched'))} "
                 f"| {n(d['text'] + d['data']) if d else '-'} | {n(d['data'] + d['bss']) if d else '-'} "
                 f"| {n(r['module_bytes']['module_text'])} / {n(r['module_bytes']['hook_text'])} "
                 f"| {r['module_bytes']['module_data_bss']} "
                 f"| {n(r['heap'].get('hook'))} ({n(r['heap'].get('state'))}) "
                 f"| {wc.get('bf_avoidance_ingest')} / {wc.get('bf_avoidance_thrust')} / {wc.get('bf_avoidance_apply')} "
                 f"| {st['hook_frame']} / {st['hook_worst_case']} / {chain} of {st.get('wq_stack')} |")
        ins = r["check"]["insns"]["by_kind"]
        bud = r["budget"]
        c, w = r["check"], r["check_without_overrides"]
        b.append(f"| {brd} | {c['n_vectors']:,} ({c['n_cycles']:,}) | {c['mismatches']} "
                 f"| {w['mismatches']:,} of {w['n_cycles']:,} cycles differ "
                 f"| {ins.get('spec_no_ingest', 0):,.0f} / {ins.get('spec_ingest', 0):,.0f} / "
                 f"{ins.get('spec_ingest_braking', 0):,.0f} / {ins.get('spec_rebuild_braking', 0):,.0f} / "
                 f"{bud['insns_worst_single_cycle']:,} "
                 f"| {ins.get('thesis2018_ingest', 0):,.0f} / {ins.get('eq2018_ingest', 0):,.0f} "
                 f"| {bud['cpi']} | {bud['share_worst_single_pct']} / {bud['share_spec_typical_pct']} |")
    return "\n".join(a) + "\n\n" + "\n".join(b) + "\n"


# ---------------------------------------------------------------- instruction mix (cycles per instruction)

_IN_ASM = re.compile(r"^0x([0-9a-f]+):\s+[0-9a-f]{4}(?: [0-9a-f]{4})?\s+(\S+)\s*(.*)$")
_TRACE = re.compile(r"^Trace \d+: 0x[0-9a-f]+ \[[0-9a-f]+/([0-9a-f]+)/[0-9a-f]+/[0-9a-f]+\] (\S+)")
#: library routines the module calls (counted with it)
LIBC_HELPERS = ("memset", "memcpy", "memcmp", "memmove")


def _regs(operands: str) -> int:
    """Registers in a {..} list (d registers count two words)."""
    m = re.search(r"\{([^}]*)\}", operands)
    if not m:
        return 1
    n = 0
    for part in m.group(1).split(","):
        part = part.strip()
        words = 2 if part.startswith("d") else 1
        r = re.fullmatch(r"([a-z]+)(\d+)\s*-\s*[a-z]+(\d+)", part)
        n += words * (int(r.group(3)) - int(r.group(2)) + 1) if r else words
    return n


def cycle_model(mnemonic: str, operands: str, board: str) -> tuple[str, int]:
    """(class, cycles) of one instruction on the board's core, an upper-bound model.

    Cortex-M4F (ARM DDI 0439 / 0439 FPU timings): VDIV.F32 and VSQRT.F32 14 cycles, single
    loads 2, load/store multiple and push/pop 1 + registers, every branch counted taken
    (1 + 2 refill), integer divide 12 (worst), everything else 1; zero flash wait states (ST's
    ART accelerator hits). Cortex-M7: the same divide / square root (14), loads and branches
    1 + 1, no dual issue counted (the M7 issues up to two per cycle): an upper bound as well.
    """
    m = mnemonic.split(".")[0].lower()
    m4 = board == "fmu-v4"
    if m in ("vdiv", "vsqrt"):
        return "vdiv/vsqrt", 14
    if m in ("sdiv", "udiv"):
        return "div", 12
    if m in ("push", "pop", "ldm", "ldmia", "ldmdb", "stm", "stmia", "stmdb", "vpush", "vpop", "vldmia",
             "vstmia", "vldmdb", "vstmdb", "vldm", "vstm"):
        taken = 3 if (m == "pop" and "pc" in operands) else 0
        return "multiple", 1 + _regs(operands) + taken
    if re.fullmatch(r"(b|bl|blx|bx|cbz|cbnz|tbb|tbh)(eq|ne|cs|hs|cc|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le|al)?(\.w|\.n)?",
                    mnemonic.lower()):
        return "branch", 3 if m4 else 2
    if m.startswith(("ldr", "vldr")) and not (m.startswith("ldrex")):
        return "load", 2
    if m.startswith(("str", "vstr")):
        return "store", 1
    if m.startswith("v"):
        return "fpu", 1
    return "alu", 1


@dataclass
class InstructionMix:
    """Executed instructions of the module's code (and the libc helpers it calls) by class."""

    board: str
    n_cycles: int
    instructions: int
    by_class: dict[str, int]
    cycles: int
    cpi: float
    top_functions: dict[str, int]


def instruction_mix(image: Path, board: str, n_vectors: int, seed: int, work: Path,
                    module_names: set[str]) -> InstructionMix:
    """Run a small vector set with qemu's TB trace (-d in_asm,exec,nochain) and weight every
    executed translation block of a module function with its instructions' cycle model."""
    from bambi_fw.cross.runners import qemu_command
    from bambi_fw.cross.targets import TARGETS
    from bambi_fw.cross.toolchain import find_toolchain
    from bambi_fw.cross.vectors import generate

    tools = find_toolchain()
    target = TARGETS[BOARD_TARGET[board]]
    work.mkdir(parents=True, exist_ok=True)
    vs = generate(n_vectors, seed)
    vs.write(work / "vectors.bin")
    log = work / "qemu-trace.log"
    cmd = qemu_command(tools.qemu, target, image) + ["-d", "in_asm,exec,nochain", "-D", str(log)]
    proc = subprocess.run(cmd, cwd=work, stdin=subprocess.DEVNULL, capture_output=True, check=False)
    if proc.returncode != 0:
        raise FmuError(f"{board}: traced qemu run exited with {proc.returncode}")
    names = module_names | set(LIBC_HELPERS)
    blocks: dict[int, list[tuple[str, str]]] = {}
    execs: dict[int, int] = {}
    fn_of: dict[int, str] = {}
    cur: list[tuple[str, str]] | None = None
    with log.open() as fh:
        for line in fh:
            if line.startswith("IN:"):
                cur = None
                name = line[3:].strip()
                if name in names:
                    cur = []
                    cur_name = name
                continue
            if cur is not None:
                m = _IN_ASM.match(line)
                if m:
                    if not cur:
                        pc = int(m.group(1), 16)
                        if pc not in blocks:  # the first translation of a block (later ones: icount splits)
                            blocks[pc] = cur
                            fn_of[pc] = cur_name
                    cur.append((m.group(2), m.group(3)))
                    continue
                if not line.strip():
                    cur = None
                continue
            if line.startswith("Trace"):
                t = _TRACE.match(line)
                if t and t.group(2) in names:
                    pc = int(t.group(1), 16)
                    execs[pc] = execs.get(pc, 0) + 1
    log.unlink()
    by_class: dict[str, int] = {}
    cycles = insns = 0
    per_fn: dict[str, int] = {}
    for pc, n in execs.items():
        for mn, ops in blocks.get(pc, ()):
            cls, cyc = cycle_model(mn, ops, board)
            by_class[cls] = by_class.get(cls, 0) + n
            cycles += n * cyc
            insns += n
        per_fn[fn_of.get(pc, "?")] = per_fn.get(fn_of.get(pc, "?"), 0) + n * len(blocks.get(pc, ()))
    if insns == 0:
        raise FmuError(f"{board}: the trace holds no module instruction")
    top = dict(sorted(per_fn.items(), key=lambda kv: -kv[1])[:8])
    return InstructionMix(board=board, n_cycles=len(vs.cycles), instructions=insns, by_class=by_class,
                          cycles=cycles, cpi=round(cycles / insns, 3), top_functions=top)
