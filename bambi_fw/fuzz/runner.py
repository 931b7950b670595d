"""Build and run the libFuzzer target native/fuzz/bf_fuzz_frame.c; parse what it reports.

The target is compiled with clang -fsanitize=fuzzer,address,undefined (every UB check
fatal) together with native/src/*.c, so the whole receive path -- mavgen framing,
decode, ingest, thrust, apply -- runs instrumented. Needs a source checkout (native/)
and the Debian packages clang and libclang-rt-14-dev (``make deps-apt``).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable

from bambi_fw.errors import BambiError

ROOT = Path(__file__).resolve().parents[2]
NATIVE = ROOT / "native"
TARGET_SOURCE = NATIVE / "fuzz" / "bf_fuzz_frame.c"
#: hand-written structural tokens; the dialect's ids and lengths are appended at run time
STATIC_DICT = NATIVE / "fuzz" / "mavlink.dict"
BUILD_DIR = ROOT / "build" / "fuzz"
DEFAULT_CORPUS = BUILD_DIR / "corpus"
DEFAULT_ARTIFACTS = BUILD_DIR / "artifacts"

SANITIZERS = "fuzzer,address,undefined,float-divide-by-zero"
CFLAGS = (
    "-g", "-O1", "-fno-omit-frame-pointer", f"-fsanitize={SANITIZERS}",
    "-fno-sanitize-recover=all", "-std=c99", "-Wall", "-Wextra",
    "-ffp-contract=off", "-fno-math-errno",
)
#: artifact file prefixes libFuzzer writes; all but slow-unit are findings
FINDING_KINDS = ("crash", "leak", "timeout", "oom")
_STATUS_RE = re.compile(
    r"^#(\d+)\s+(\w+)\s+cov: (\d+) ft: (\d+) corp: (\d+)/(\d+)(b|Kb|Mb)(?:.*?exec/s: (\d+))?")
_STAT_RE = re.compile(r"^stat::(\w+):\s+(\d+)")
_COUNTERS_RE = re.compile(r"\((\d+) inline 8-bit counters\)")
_UNIT_RE = re.compile(r"Test unit written to (\S+)")
_ERROR_RE = re.compile(
    r"(ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)[^\n]*|runtime error:[^\n]*|"
    r"bf_fuzz_frame: invariant failed[^\n]*|SUMMARY: [^\n]*)")


class FuzzError(BambiError, RuntimeError):
    """The fuzz target could not be built or run (missing clang, no source checkout, ...)."""


@dataclass(frozen=True)
class Finding:
    """One reproducer libFuzzer saved."""

    kind: str          #: crash, leak, timeout or oom
    artifact: str      #: path of the reproducer (run the target on it to replay)
    summary: str       #: first sanitizer / invariant line of the report


@dataclass
class FuzzReport:
    """Outcome of one campaign (every number as libFuzzer printed it)."""

    seconds_requested: float
    wall_s: float = 0.0
    executions: int = 0
    exec_per_s: float = 0.0
    edges: int = 0              #: `cov:` covered edges (inline 8-bit counters hit)
    features: int = 0           #: `ft:` coverage features (edges x hit-count buckets, cmp values)
    instrumented_edges: int = 0  #: inline 8-bit counters in the binary
    corpus_units: int = 0       #: units in libFuzzer's in-memory corpus (`corp:`)
    corpus_bytes: int = 0
    corpus_dir_files: int = 0   #: files in the working corpus directory afterwards
    new_units: int = 0
    peak_rss_mb: int = 0
    seeds: int = 0
    dictionary_entries: int = 0
    exit_code: int = 0
    findings: list[Finding] = field(default_factory=list)
    sanitizer_lines: list[str] = field(default_factory=list)
    target: str = ""
    corpus_dir: str = ""
    seeds_dir: str = ""
    command: list[str] = field(default_factory=list)
    log: str = ""
    differential: dict[str, Any] | None = None
    #: source file -> line/region/branch/function coverage %, over the final corpus
    source_coverage: dict[str, dict[str, float]] | None = None

    @property
    def ok(self) -> bool:
        return not self.findings and self.exit_code == 0

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["ok"] = self.ok
        return d


def _clang() -> str:
    cc = os.environ.get("BAMBI_FUZZ_CC") or shutil.which("clang")
    if cc is None:
        raise FuzzError("clang not found: install the Debian packages clang and "
                        "libclang-rt-14-dev (`make deps-apt`)")
    return cc


def _sources() -> list[Path]:
    if not TARGET_SOURCE.exists():
        raise FuzzError(f"{TARGET_SOURCE} not found: fuzzing needs a source checkout")
    return [TARGET_SOURCE] + sorted((NATIVE / "src").glob("*.c"))


def build_target(*, canary: bool = False, force: bool = False) -> Path:
    """Compile the fuzz target (rebuilt when a source or header is newer). Returns its path.

    Args:
        canary: build with BF_FUZZ_CANARY, a planted heap overflow (``--self-test``).
    """
    from bambi_fw.mavlink import _codegen

    _codegen.generate_c()  # native/generated must exist (normally done by setup.py)
    out = BUILD_DIR / ("bf_fuzz_frame_canary" if canary else "bf_fuzz_frame")
    deps = _sources() + sorted((NATIVE / "include").rglob("*.h"))
    if not force and out.exists():
        newest = max(p.stat().st_mtime for p in deps)
        if out.stat().st_mtime >= newest:
            return out
    out.parent.mkdir(parents=True, exist_ok=True)
    cmd = [_clang(), *CFLAGS, f"-I{NATIVE / 'include'}", *(["-DBF_FUZZ_CANARY"] if canary else []),
           *map(str, _sources()), "-lm", "-o", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        hint = ""
        if "libclang_rt" in proc.stderr or "cannot find" in proc.stderr:
            hint = " (the sanitizer/libFuzzer runtime is in the Debian package libclang-rt-14-dev)"
        raise FuzzError(f"building the fuzz target failed{hint}:\n{proc.stderr[-4000:]}")
    return out


def seeds_dir_for(corpus_dir: Path) -> Path:
    """Where the pymavlink seeds of a working corpus live (regenerated every run)."""
    return corpus_dir.with_name(corpus_dir.name + "-seeds")


def source_coverage(dirs: list[Path]) -> dict[str, dict[str, float]]:
    """Line / region / branch coverage (%) of native/src and the target over a corpus.

    Replays every input once (libFuzzer -runs=0) through a build with clang's
    source-based coverage, no sanitizers; needs llvm-profdata and llvm-cov.
    """
    tools = [shutil.which(t) or shutil.which(f"{t}-14") for t in ("llvm-profdata", "llvm-cov")]
    if None in tools:
        raise FuzzError("llvm-profdata / llvm-cov not found (Debian package llvm-14)")
    out = BUILD_DIR / "bf_fuzz_frame_cov"
    BUILD_DIR.mkdir(parents=True, exist_ok=True)
    cmd = [_clang(), "-g", "-O1", "-std=c99", "-fsanitize=fuzzer", "-fprofile-instr-generate",
           "-fcoverage-mapping", "-DBF_MAVLINK_COVERAGE", "-w", f"-I{NATIVE / 'include'}",
           *map(str, _sources()), "-lm",
           "-o", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise FuzzError(f"building the coverage target failed:\n{proc.stderr[-4000:]}")
    raw, data = BUILD_DIR / "cov.profraw", BUILD_DIR / "cov.profdata"
    env = dict(os.environ, LLVM_PROFILE_FILE=str(raw))
    subprocess.run([str(out), "-runs=0", *map(str, dirs)], capture_output=True, env=env,
                   check=False, cwd=BUILD_DIR)
    subprocess.run([str(tools[0]), "merge", "-sparse", str(raw), "-o", str(data)], check=True)
    exp = subprocess.run([str(tools[1]), "export", "-summary-only", str(out),
                          f"-instr-profile={data}"], capture_output=True, text=True, check=True)
    result: dict[str, dict[str, float]] = {}
    for f in json.loads(exp.stdout)["data"][0]["files"]:
        name = Path(f["filename"]).resolve()
        if NATIVE not in name.parents or name.suffix != ".c":
            continue
        summ = f["summary"]
        result[str(name.relative_to(ROOT))] = {
            k: round(float(summ[k]["percent"]), 1) for k in ("lines", "regions", "branches",
                                                             "functions") if k in summ}
    # mavgen's parser lives in a header full of helpers the receive path never calls:
    # report the functions it does run
    helpers = NATIVE / "generated" / "mavlink_helpers.h"
    rep = subprocess.run([str(tools[1]), "report", "--show-functions", str(out),
                          f"-instr-profile={data}", str(helpers)],
                         capture_output=True, text=True, check=False).stdout
    for line in rep.splitlines():
        cols = line.split()
        if len(cols) == 10 and cols[0].startswith("bf_frame.c:") and cols[3] != "0.00%":
            fn = cols[0].split(":", 1)[1]
            cov = {"regions": float(cols[3].rstrip("%")), "lines": float(cols[6].rstrip("%"))}
            if cols[7] != "0":  # a function without branches has no branch coverage
                cov["branches"] = float(cols[9].rstrip("%"))
            result[f"native/generated/mavlink_helpers.h:{fn}"] = cov
    return result


def prepare_inputs(seeds_dir: Path, dict_path: Path, seed: int = 0) -> tuple[int, int]:
    """(Re)write the pymavlink seed corpus and the dictionary; returns their sizes."""
    from bambi_fw.mavlink import corpus

    if seeds_dir.exists():
        shutil.rmtree(seeds_dir)
    base = STATIC_DICT.read_text() if STATIC_DICT.exists() else ""
    return (corpus.write_seed_corpus(seeds_dir, seed=seed),
            corpus.write_dictionary(dict_path, base=base))


def _parse_line(line: str, rep: FuzzReport) -> None:
    m = _STATUS_RE.match(line)
    if m:
        rep.executions = int(m.group(1))
        rep.edges, rep.features = int(m.group(3)), int(m.group(4))
        scale = {"b": 1, "Kb": 1024, "Mb": 1024 * 1024}[m.group(7)]
        rep.corpus_units, rep.corpus_bytes = int(m.group(5)), int(m.group(6)) * scale
        if m.group(8):
            rep.exec_per_s = float(m.group(8))
        return
    m = _STAT_RE.match(line)
    if m:
        key, val = m.group(1), int(m.group(2))
        if key == "number_of_executed_units":
            rep.executions = val
        elif key == "average_exec_per_sec":
            rep.exec_per_s = float(val)
        elif key == "new_units_added":
            rep.new_units = val
        elif key == "peak_rss_mb":
            rep.peak_rss_mb = val
        return
    m = _COUNTERS_RE.search(line)
    if m:
        rep.instrumented_edges = int(m.group(1))
    for e in _ERROR_RE.finditer(line):
        if len(rep.sanitizer_lines) < 50:
            rep.sanitizer_lines.append(e.group(1).strip())


def _collect_findings(rep: FuzzReport, artifacts: Path, before: set[str]) -> None:
    summary = rep.sanitizer_lines[0] if rep.sanitizer_lines else ""
    for p in sorted(artifacts.iterdir()):
        kind = p.name.split("-", 1)[0]
        if p.name in before or kind not in FINDING_KINDS:
            continue
        rep.findings.append(Finding(kind=kind, artifact=str(p), summary=summary))


def run_campaign(
    seconds: float,
    *,
    artifacts: Path = DEFAULT_ARTIFACTS,
    corpus_dir: Path = DEFAULT_CORPUS,
    fresh: bool = False,
    canary: bool = False,
    max_len: int = 4096,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> FuzzReport:
    """Run the target for ``seconds`` (libFuzzer -max_total_time) and report.

    The working corpus persists in ``corpus_dir`` between runs (``fresh`` empties it);
    the pymavlink seeds and the dictionary are regenerated beside it every time
    (``seeds_dir_for``). Reproducers go to ``artifacts``; libFuzzer's own output is
    saved there as fuzz.log.
    """
    if not seconds > 0:
        raise FuzzError("seconds: must be > 0")
    artifacts, corpus_dir = Path(artifacts).resolve(), Path(corpus_dir).resolve()
    seeds_dir = seeds_dir_for(corpus_dir)
    dict_path = seeds_dir.with_suffix(".dict")
    target = build_target(canary=canary)
    rep = FuzzReport(seconds_requested=float(seconds), target=str(target),
                     corpus_dir=str(corpus_dir),
                     seeds_dir=str(seeds_dir))
    rep.seeds, rep.dictionary_entries = prepare_inputs(seeds_dir, dict_path, seed=seed)
    if fresh and corpus_dir.exists():
        shutil.rmtree(corpus_dir)
    corpus_dir.mkdir(parents=True, exist_ok=True)
    artifacts.mkdir(parents=True, exist_ok=True)
    before = {p.name for p in artifacts.iterdir()}
    rep.command = [
        str(target), f"-max_total_time={max(1, int(round(seconds)))}", "-print_final_stats=1",
        f"-artifact_prefix={artifacts}/", f"-dict={dict_path}", f"-max_len={max_len}",
        "-timeout=10", "-rss_limit_mb=2048", "-use_value_profile=1", f"-seed={seed + 1}",
        str(corpus_dir), str(seeds_dir),
    ]
    env = dict(os.environ,
               ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:allocator_may_return_null=0",
               UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1")
    log_path = artifacts / "fuzz.log"
    rep.log = str(log_path)
    t0 = time.monotonic()
    with open(log_path, "w") as log:
        proc = subprocess.Popen(rep.command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True, errors="replace", env=env, cwd=BUILD_DIR)
        assert proc.stdout is not None
        for line in proc.stdout:
            log.write(line)
            _parse_line(line.rstrip("\n"), rep)
            if progress is not None and (" pulse " in line or "DONE" in line or "ERROR" in line):
                progress(line.rstrip("\n"))
        rep.exit_code = proc.wait()
    rep.wall_s = time.monotonic() - t0
    rep.corpus_dir_files = sum(1 for _ in corpus_dir.iterdir())
    _collect_findings(rep, artifacts, before)
    return rep


def replay(artifact: Path, *, canary: bool = False) -> subprocess.CompletedProcess[str]:
    """Run the target once on a reproducer (what a regression test does)."""
    target = build_target(canary=canary)
    return subprocess.run([str(target), str(artifact)], capture_output=True, text=True, check=False)


def print_summary(rep: FuzzReport, file: Any = sys.stdout) -> None:
    """Human-readable summary of a campaign."""
    print(f"fuzz target   {rep.target}", file=file)
    print(f"duration      {rep.wall_s:.1f} s (requested {rep.seconds_requested:g} s)", file=file)
    print(f"executions    {rep.executions:,} ({rep.exec_per_s:,.0f} exec/s)", file=file)
    print(f"coverage      {rep.edges:,} edges of {rep.instrumented_edges:,} instrumented, "
          f"{rep.features:,} features", file=file)
    print(f"corpus        {rep.corpus_units:,} units / {rep.corpus_bytes:,} bytes in memory, "
          f"{rep.corpus_dir_files:,} files on disk (+{rep.new_units:,} new); "
          f"{rep.seeds} seeds, {rep.dictionary_entries} dictionary entries", file=file)
    print(f"peak RSS      {rep.peak_rss_mb} MB", file=file)
    if rep.differential is not None:
        d = rep.differential
        print(f"differential  {d['streams']:,} streams, {d['frames']:,} frames, "
              f"{d['mismatches']} mismatches against pymavlink", file=file)
    if rep.source_coverage:
        print("source coverage (corpus replayed through a clang coverage build):", file=file)
        for name, c in sorted(rep.source_coverage.items()):
            br = f"{c['branches']:5.1f} %" if "branches" in c else "    -"
            print(f"  {name.removeprefix('native/generated/')}\n      lines {c['lines']:5.1f} %"
                  f"  regions {c['regions']:5.1f} %  branches {br}", file=file)
    if rep.findings:
        print(f"FINDINGS      {len(rep.findings)}", file=file)
        for f in rep.findings:
            print(f"  {f.kind}: {f.artifact}\n    {f.summary}", file=file)
    else:
        print(f"findings      0 crashes, 0 sanitizer findings (exit code {rep.exit_code})",
              file=file)
    print(f"log           {rep.log}", file=file)
