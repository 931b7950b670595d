"""Patched PX4: find the PX4 sources, apply native/px4/patches, build ``px4_sitl_<label>`` (SITL) or
``px4_fmu-v6x_<label>`` / ``px4_fmu-v4_<label>`` (flight-controller firmware, NuttX).

Sources, in this order:
1. an existing tree at ``PX4_SRC_DIR`` (default ``build/px4/PX4-Autopilot`` in this repository);
2. the snapshot ``px4-sitl-src.tar.gz`` (``PX4_SITL_TARBALL``, else ``shared/px4/`` beside or
   above the repository), unpacked there and turned into git repositories as PX4's build wants;
3. a clone of ``PX4_GIT`` (a PX4-Autopilot URL or path) at the commit in native/px4/PX4.pinned,
   with the submodules px4_sitl needs.

The patch series is applied with ``git apply`` on a pristine checkout of the pinned tree
(tag ``bambi-base``), the board labels (native/px4/<label>.px4board for SITL,
native/px4/<label>-fmu.px4board for the flight controllers) are copied in, and the build runs in a
Python venv of its own (cmake < 4, PX4's generators) with ccache outside the clone.

Flight-controller targets also need NuttX and NuttX-apps at the commits PX4 pins (native/px4/PX4.pinned,
``nuttx`` lines): the snapshot ``px4-nuttx-src.tar.gz`` (``PX4_NUTTX_TARBALL``, else ``shared/px4/``)
unpacked over the tree, or ``git submodule update`` in a ``PX4_GIT`` clone. The unpatched firmware
(for the size deltas) is built from a second tree, ``build/px4-base/PX4-Autopilot`` (``PX4_BASE_SRC_DIR``),
at the same depth so that ccache serves the objects both trees share.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import tarfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
NATIVE_PX4 = ROOT / "native" / "px4"
PATCH_DIR = NATIVE_PX4 / "patches"
BASE_TAG = "bambi-base"
#: Python packages PX4's build needs (cmake 4 breaks it), installed into a venv of its own
BUILD_PY_PACKAGES = ("cmake<4", "ninja", "empy==3.3.4", "jinja2", "pyros-genmsg", "kconfiglib", "jsonschema",
                     "future", "pyyaml", "packaging", "numpy", "lxml", "toml", "psutil", "pyserial")
#: Debian packages PX4's build needs besides a C/C++ toolchain and git
APT_PACKAGES = ("rsync", "libxml2-utils", "ccache")
#: ... and for the NuttX targets (the C++ library of the arm-none-eabi toolchain)
APT_PACKAGES_FMU = ("gcc-arm-none-eabi", "libnewlib-arm-none-eabi", "libstdc++-arm-none-eabi-newlib")
#: flight-controller boards the fmu build knows (boards/px4/<board>)
FMU_BOARDS = ("fmu-v6x", "fmu-v4")
HOW_TO_GET = ("PX4 sources not found: put px4-sitl-src.tar.gz in shared/px4/ beside the repository "
              "(or set PX4_SITL_TARBALL), or set PX4_GIT to a PX4-Autopilot clone URL (network), or point "
              "PX4_SRC_DIR at a prepared tree; then run `make px4-sitl`")
HOW_TO_GET_NUTTX = ("NuttX sources not found (flight-controller targets): put px4-nuttx-src.tar.gz in shared/px4/ "
                    "beside the repository (or set PX4_NUTTX_TARBALL), or build from a PX4_GIT clone (its NuttX "
                    "submodules are fetched); then run `make px4-fmu`")


class Px4SourcesUnavailable(RuntimeError):
    """No PX4 tree, snapshot or PX4_GIT: the message says how to get the sources."""


class Px4BuildError(RuntimeError):
    """A step of the PX4 build failed; the message names the step and its log."""


@dataclass(frozen=True)
class Pinned:
    """native/px4/PX4.pinned: the PX4 commit and the submodule paths px4_sitl needs."""

    commit: str
    submodules: tuple[str, ...]
    #: NuttX submodules of the flight-controller targets: path -> commit
    nuttx: dict[str, str] = field(default_factory=dict)


def read_pinned(path: Path = NATIVE_PX4 / "PX4.pinned") -> Pinned:
    commit, subs, nuttx = "", [], {}
    for line in path.read_text().splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[0] == "px4":
            commit = parts[1]
        elif len(parts) == 2 and parts[0] == "submodule":
            subs.append(parts[1])
        elif len(parts) == 3 and parts[0] == "nuttx":
            nuttx[parts[1]] = parts[2]
    if len(commit) != 40:
        raise Px4BuildError(f"{path}: no 'px4 <40-hex commit>' line")
    return Pinned(commit, tuple(subs), nuttx)


def _shared_candidates() -> list[Path]:
    env = os.environ.get("PX4_SITL_TARBALL")
    if env:
        return [Path(env)]
    return [p / "shared" / "px4" / "px4-sitl-src.tar.gz" for p in (ROOT.parent, ROOT.parent.parent)]


def find_tarball() -> Path | None:
    return next((p for p in _shared_candidates() if p.is_file()), None)


def find_nuttx_tarball() -> Path | None:
    env = os.environ.get("PX4_NUTTX_TARBALL")
    cands = [Path(env)] if env else [p / "shared" / "px4" / "px4-nuttx-src.tar.gz" for p in (ROOT.parent, ROOT.parent.parent)]
    return next((p for p in cands if p.is_file()), None)


@dataclass(frozen=True)
class Px4BuildConfig:
    """Where and how to build. Every path defaults from the environment, then build/px4/ here.

    Attributes:
        src_dir: the PX4-Autopilot tree (PX4_SRC_DIR; the unpatched tree: PX4_BASE_SRC_DIR).
        label: board label; target px4_<board>_<label> (native/px4/<label>.px4board for SITL,
            native/px4/<label>-fmu.px4board for the flight controllers).
        board: "sitl", or a flight controller of FMU_BOARDS (NuttX).
        patched: False builds the tree as pinned (no patch series; the label only).
        jobs: parallel compile jobs (PX4_JOBS, default 2).
        ccache_dir: ccache store, outside the PX4 tree and this clone, so a fresh tree or a fresh
            clone on the same machine builds warm (PX4_CCACHE_DIR; default
            $XDG_CACHE_HOME/bambi_fw/px4-ccache, else ~/.cache/bambi_fw/px4-ccache).
        venv_dir: the build's Python venv (PX4_BUILD_VENV).
        nice: niceness of the compile (shared machines).
    """

    src_dir: Path = field(default_factory=lambda: Path(os.environ.get("PX4_SRC_DIR") or ROOT / "build/px4/PX4-Autopilot"))
    label: str = "bambi"
    jobs: int = field(default_factory=lambda: int(os.environ.get("PX4_JOBS", "2")))
    ccache_dir: Path = field(default_factory=lambda: Path(os.environ.get("PX4_CCACHE_DIR") or _default_ccache()))
    venv_dir: Path = field(default_factory=lambda: Path(os.environ.get("PX4_BUILD_VENV") or ROOT / "build/px4/venv"))
    nice: int = 10
    board: str = "sitl"
    patched: bool = True

    @property
    def target(self) -> str:
        return f"px4_{self.board}_{self.label}"

    @property
    def nuttx(self) -> bool:
        return self.board != "sitl"

    @property
    def elf(self) -> Path:
        """The firmware ELF of a NuttX target."""
        return self.build_dir / f"{self.target}.elf"

    @property
    def build_dir(self) -> Path:
        return self.src_dir / "build" / self.target

    @property
    def binary(self) -> Path:
        return self.build_dir / "bin" / "px4"

    @property
    def log_dir(self) -> Path:
        return self.src_dir.parent / "logs"

    def log(self, step: str) -> Path:
        """Log file of a build step (SITL keeps its historic names configure.log / build.log)."""
        return self.log_dir / (f"{step}.log" if self.board == "sitl" else f"{self.target}-{step}.log")


def _default_ccache() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "bambi_fw" / "px4-ccache"


def default_config() -> Px4BuildConfig:
    return Px4BuildConfig()


def fmu_config(board: str, patched: bool = True, **kw: Any) -> Px4BuildConfig:
    """Build configuration of a flight-controller target; the unpatched one uses the second tree."""
    if board not in FMU_BOARDS:
        raise ValueError(f"board: {board!r} is not one of {', '.join(FMU_BOARDS)}")
    if not patched and "src_dir" not in kw:
        kw["src_dir"] = Path(os.environ.get("PX4_BASE_SRC_DIR") or ROOT / "build/px4-base/PX4-Autopilot")
    return Px4BuildConfig(board=board, patched=patched, **kw)


def fmu_sources_available(cfg: Px4BuildConfig | None = None) -> bool:
    """PX4 sources plus NuttX (the tree has it, a snapshot is there, or PX4_GIT can fetch it)."""
    cfg = cfg or fmu_config(FMU_BOARDS[0])
    has_nuttx = (cfg.src_dir / NUTTX_MARKER).is_file() or find_nuttx_tarball() is not None \
        or bool(os.environ.get("PX4_GIT"))
    return sources_available(cfg) and has_nuttx


def sources_available(cfg: Px4BuildConfig | None = None) -> bool:
    cfg = cfg or default_config()
    return (cfg.src_dir / "Makefile").is_file() or find_tarball() is not None or bool(os.environ.get("PX4_GIT"))


def built_binary(cfg: Px4BuildConfig | None = None) -> Path | None:
    """The patched px4 binary if `make px4-sitl` has built it (the firmware ELF for a NuttX board), else None."""
    cfg = cfg or default_config()
    stamp = cfg.build_dir / "bambi_patches.sha256"
    out = cfg.elf if cfg.nuttx else cfg.binary
    if out.is_file() and stamp.is_file() and stamp.read_text().strip() == build_digest(cfg):
        return out
    return None


def patch_files() -> list[Path]:
    return sorted(PATCH_DIR.glob("*.patch"))


def label_file(board: str, label: str = "bambi") -> Path:
    """The board label this repository keeps for a board (one for SITL, one for every flight controller)."""
    return NATIVE_PX4 / (f"{label}.px4board" if board == "sitl" else f"{label}-fmu.px4board")


def _label_files(label: str) -> list[Path]:
    return [p for p in (label_file("sitl", label), label_file(FMU_BOARDS[0], label)) if p.is_file()]


def patch_digest(label: str = "bambi") -> str:
    """SHA-256 over the patch series and the board labels: a tree is 'patched' iff it matches."""
    h = hashlib.sha256()
    for p in [*patch_files(), *_label_files(label)]:
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def base_digest(label: str = "bambi") -> str:
    """SHA-256 over the board labels alone: the stamp of the unpatched tree and its builds."""
    h = hashlib.sha256(b"unpatched\n")
    for p in _label_files(label):
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def build_digest(cfg: Px4BuildConfig) -> str:
    return patch_digest(cfg.label) if cfg.patched else base_digest(cfg.label)


def _git_env() -> dict[str, str]:
    env = dict(os.environ)
    env.update(GIT_AUTHOR_NAME="bambi_fw", GIT_AUTHOR_EMAIL="bambi_fw@localhost",
               GIT_COMMITTER_NAME="bambi_fw", GIT_COMMITTER_EMAIL="bambi_fw@localhost",
               GIT_SUBMODULES_ARE_EVIL="1")
    return env


def _run(cmd: list[str], cwd: Path, step: str, log: Path | None = None, env: dict[str, str] | None = None) -> None:
    if log is not None:
        log.parent.mkdir(parents=True, exist_ok=True)
        with open(log, "w") as f:
            r = subprocess.run(cmd, cwd=cwd, stdout=f, stderr=subprocess.STDOUT, env=env or _git_env())
        if r.returncode != 0:
            tail = "".join(log.read_text(errors="replace").splitlines(keepends=True)[-25:])
            raise Px4BuildError(f"{step} failed (exit {r.returncode}); log {log}:\n{tail}")
        return
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, env=env or _git_env())
    if r.returncode != 0:
        raise Px4BuildError(f"{step} failed (exit {r.returncode}): {' '.join(cmd)}\n{r.stdout[-2000:]}{r.stderr[-2000:]}")


def _git_snapshot(d: Path) -> None:
    if (d / ".git").exists():
        return
    _run(["git", "init", "-q"], d, f"git init {d}")
    _run(["git", "add", "-A"], d, f"git add {d}")
    _run(["git", "commit", "-q", "--no-verify", "-m", "snapshot"], d, f"git commit {d}")


def _log(msg: str) -> None:
    print(f"[px4] {msg}", file=sys.stderr, flush=True)


def prepare_sources(cfg: Px4BuildConfig, pinned: Pinned | None = None) -> str:
    """Make cfg.src_dir a pinned PX4 tree with tag bambi-base; returns where it came from."""
    pinned = pinned or read_pinned()
    src = cfg.src_dir
    origin = "existing tree"
    if not (src / "Makefile").is_file():
        tarball = find_tarball()
        git_url = os.environ.get("PX4_GIT")
        src.parent.mkdir(parents=True, exist_ok=True)
        if tarball is not None:
            _log(f"unpacking {tarball} into {src}")
            tmp = src.parent / (src.name + ".unpack")
            shutil.rmtree(tmp, ignore_errors=True)
            tmp.mkdir()
            with tarfile.open(tarball) as tf:
                tf.extractall(tmp, filter="tar") if hasattr(tarfile, "data_filter") else tf.extractall(tmp)
            top = next(tmp.iterdir())
            top.rename(src)
            tmp.rmdir()
            stated = (src / "PX4.pinned").read_text().split()[1] if (src / "PX4.pinned").exists() else ""
            if stated and stated != pinned.commit:
                raise Px4BuildError(f"{tarball} is PX4 {stated}, the patches are for {pinned.commit} "
                                    "(native/px4/PX4.pinned)")
            for sub in sorted(pinned.submodules, key=lambda s: -s.count("/")):
                if (src / sub).is_dir():
                    _git_snapshot(src / sub)
            _git_snapshot(src)
            origin = f"snapshot {tarball}"
        elif git_url:
            _log(f"cloning {git_url} at {pinned.commit}")
            _run(["git", "clone", "-q", "--no-checkout", git_url, str(src)], src.parent, "git clone PX4_GIT")
            _run(["git", "checkout", "-q", pinned.commit], src, "git checkout pinned commit")
            top_subs = [s for s in pinned.submodules if not any(s.startswith(o + "/") for o in pinned.submodules)]
            _run(["git", "submodule", "update", "--init", "--recursive", *top_subs], src, "git submodule update")
            origin = f"clone of {git_url}"
        else:
            raise Px4SourcesUnavailable(HOW_TO_GET)
    r = subprocess.run(["git", "rev-parse", "-q", "--verify", f"refs/tags/{BASE_TAG}"], cwd=src,
                       capture_output=True, text=True)
    if r.returncode != 0:
        _run(["git", "tag", BASE_TAG], src, "git tag bambi-base")
    return origin


def _reset_tree(cfg: Px4BuildConfig, digest: str, patches: list[Path]) -> bool:
    """Reset the tree to bambi-base, apply ``patches`` and install the board labels, unless the
    stamp says the tree already holds ``digest``. True if reset now."""
    src = cfg.src_dir
    stamp = src / ".bambi_patches.sha256"
    if stamp.is_file() and stamp.read_text().strip() == digest:
        return False
    _run(["git", "checkout", "-q", "-f", BASE_TAG], src, "git checkout bambi-base")
    # untracked files of an older series (ignored files such as build/ stay)
    _run(["git", "clean", "-fdq", "--", "src", "msg", "boards"], src, "git clean")
    for p in patches:
        _run(["git", "apply", "--whitespace=nowarn", str(p)], src, f"git apply {p.name}")
    install_labels(cfg)
    stamp.write_text(digest + "\n")
    return True


def apply_patches(cfg: Px4BuildConfig) -> bool:
    """Reset the tree to bambi-base and apply the series (no-op if already applied). True if applied now."""
    return _reset_tree(cfg, patch_digest(cfg.label), patch_files())


def install_labels(cfg: Px4BuildConfig) -> None:
    """Copy the board labels into boards/px4/<board>/ (only when changed: a new mtime reconfigures)."""
    for board in ("sitl", *FMU_BOARDS):
        src_label, dst_dir = label_file(board, cfg.label), cfg.src_dir / "boards/px4" / board
        if not src_label.is_file() or not dst_dir.is_dir():
            continue
        dst = dst_dir / f"{cfg.label}.px4board"
        if not dst.is_file() or dst.read_bytes() != src_label.read_bytes():
            shutil.copyfile(src_label, dst)


def prepare_unpatched(cfg: Px4BuildConfig) -> bool:
    """Keep the second tree at bambi-base (no patch series), with the board labels. True if reset now."""
    return _reset_tree(cfg, base_digest(cfg.label), [])


#: a file that exists once NuttX is in the tree
NUTTX_MARKER = Path("platforms/nuttx/NuttX/nuttx/Makefile")


def ensure_nuttx(cfg: Px4BuildConfig, pinned: Pinned | None = None) -> str:
    """Put NuttX and NuttX-apps into the tree (snapshot, or the clone's submodules); returns the origin."""
    pinned = pinned or read_pinned()
    src = cfg.src_dir
    if (src / NUTTX_MARKER).is_file():
        return "existing tree"
    tarball = find_nuttx_tarball()
    if tarball is not None:
        _log(f"unpacking {tarball} into {src}")
        _run(["tar", "xzf", str(tarball), "--strip-components=1", "-C", str(src)], src, "unpack NuttX")
        stated = {}
        listing = src / "SUBMODULES.nuttx.pinned"
        if listing.is_file():
            for line in listing.read_text().splitlines():
                parts = line.split()
                if len(parts) >= 3:
                    stated[parts[0]] = parts[-1]
        for path, commit in pinned.nuttx.items():
            if stated and stated.get(path) != commit:
                raise Px4BuildError(f"{tarball}: {path} is at {stated.get(path)}, PX4 pins {commit} "
                                    "(native/px4/PX4.pinned)")
            _git_snapshot(src / path)
        return f"snapshot {tarball}"
    if (src / ".gitmodules").is_file() and os.environ.get("PX4_GIT"):
        _run(["git", "submodule", "update", "--init", "--recursive", *pinned.nuttx], src, "git submodule update (NuttX)")
        return "submodules of the clone"
    raise Px4SourcesUnavailable(HOW_TO_GET_NUTTX)


def ensure_venv(cfg: Px4BuildConfig) -> Path:
    """The build venv (created once; stamp lists the packages)."""
    stamp = cfg.venv_dir / "bambi_packages.txt"
    want = "\n".join(BUILD_PY_PACKAGES) + "\n"
    py = cfg.venv_dir / "bin" / "python"
    if stamp.is_file() and stamp.read_text() == want and py.exists():
        return cfg.venv_dir / "bin"
    _log(f"creating the PX4 build venv {cfg.venv_dir}")
    _run([sys.executable, "-m", "venv", str(cfg.venv_dir)], ROOT, "python -m venv")
    _run([str(py), "-m", "pip", "install", "-q", *BUILD_PY_PACKAGES], ROOT, "pip install (PX4 build packages)",
         log=cfg.log_dir / "venv.log")
    stamp.write_text(want)
    return cfg.venv_dir / "bin"


def _ensure_generated() -> None:
    if not (ROOT / "native/generated/bambi/mavlink.h").is_file():
        _run([sys.executable, str(ROOT / "bambi_fw/mavlink/_codegen.py")], ROOT, "mavgen (make gen)")


def _ccache_stats(env: dict[str, str]) -> dict[str, str]:
    exe = shutil.which("ccache")
    if not exe:
        return {}
    r = subprocess.run([exe, "--print-stats"], capture_output=True, text=True, env=env)
    return dict(line.split("\t", 1) for line in r.stdout.splitlines() if "\t" in line)


@dataclass
class BuildResult:
    """What `build()` did; build_s is the configure + compile wall time, s."""

    target: str
    binary: str
    origin: str
    patched_now: bool
    prepare_s: float
    build_s: float
    ccache_hits: int | None
    ccache_misses: int | None
    jobs: int
    compile_commands: str
    patched: bool = True
    #: ninja targets built instead of the whole firmware (empty: everything)
    targets: list[str] = field(default_factory=list)


def build(cfg: Px4BuildConfig | None = None, only: tuple[str, ...] = ()) -> BuildResult:
    """Prepare, patch (or keep unpatched) and build; writes <build>/bambi_build.json.

    Args:
        cfg: what to build (default: the patched SITL).
        only: build just these ninja targets (e.g. the module's library) instead of the firmware.
    """
    cfg = cfg or default_config()
    tools = ("git", "ccache", "rsync", "xmllint", *(("arm-none-eabi-gcc", "arm-none-eabi-g++") if cfg.nuttx else ()))
    missing = [p for p in tools if shutil.which(p) is None]
    if missing:
        pkgs = (*APT_PACKAGES, *(APT_PACKAGES_FMU if cfg.nuttx else ()))
        raise Px4BuildError(f"missing tools {missing}: install the Debian packages {' '.join(pkgs)} "
                            "(make deps-apt)")
    t0 = time.monotonic()
    origin = prepare_sources(cfg)
    if cfg.nuttx:
        origin += f"; NuttX: {ensure_nuttx(cfg)}"
    patched = apply_patches(cfg) if cfg.patched else prepare_unpatched(cfg)
    bindir = ensure_venv(cfg)
    _ensure_generated()
    prepare_s = time.monotonic() - t0
    env = _git_env()
    env["PATH"] = f"{bindir}{os.pathsep}{env.get('PATH', '')}"
    env["CCACHE_DIR"] = str(cfg.ccache_dir)
    env.setdefault("CCACHE_MAXSIZE", "3G")
    # absolute paths differ between clones: ccache hashes them relative to the directory that
    # holds both the PX4 tree and this repository's native/ (the repository, by default)
    common = os.path.commonpath([str(ROOT), str(cfg.src_dir.resolve().parent)])
    env["CCACHE_BASEDIR"] = common if common != os.sep else str(cfg.src_dir.parent)
    env["CCACHE_NOHASHDIR"] = "true"
    cfg.ccache_dir.mkdir(parents=True, exist_ok=True)
    before = _ccache_stats(env)
    t1 = time.monotonic()
    nice = ["nice", "-n", str(cfg.nice)] if cfg.nice and shutil.which("nice") else []
    kind = "" if cfg.patched else " (unpatched)"
    _log(f"configuring {cfg.target}{kind}")
    _run(["cmake", "-S", str(cfg.src_dir), "-B", str(cfg.build_dir), "-G", "Ninja", f"-DCONFIG={cfg.target}",
          f"-DBAMBI_FW_DIR={ROOT}", "-DCMAKE_EXPORT_COMPILE_COMMANDS=ON"], cfg.src_dir, "cmake configure",
         log=cfg.log("configure"), env=env)
    _log(f"building {' '.join(only) or cfg.target}{kind} at -j{cfg.jobs} (log {cfg.log('build')})")
    _run([*nice, "cmake", "--build", str(cfg.build_dir), *(("--target", *only) if only else ()), "--", f"-j{cfg.jobs}"],
         cfg.src_dir, "PX4 build", log=cfg.log("build"), env=env)
    build_s = time.monotonic() - t1
    after = _ccache_stats(env)

    def delta(key: str) -> int | None:
        try:
            return int(after[key]) - int(before.get(key, 0))
        except (KeyError, ValueError):
            return None

    hits = None
    if delta("direct_cache_hit") is not None:
        hits = (delta("direct_cache_hit") or 0) + (delta("preprocessed_cache_hit") or 0)
    res = BuildResult(target=cfg.target, binary=str(cfg.elf if cfg.nuttx else cfg.binary), origin=origin,
                      patched_now=patched, prepare_s=round(prepare_s, 1), build_s=round(build_s, 1), ccache_hits=hits,
                      ccache_misses=delta("cache_miss"), jobs=cfg.jobs,
                      compile_commands=str(cfg.build_dir / "compile_commands.json"), patched=cfg.patched,
                      targets=list(only))
    if not only:
        (cfg.build_dir / "bambi_patches.sha256").write_text(build_digest(cfg) + "\n")
    (cfg.build_dir / ("bambi_build.json" if not only else "bambi_build_partial.json")).write_text(
        json.dumps(asdict(res), indent=2))
    return res


#: the patch series: (file name stem, commit subject, paths in the PX4 tree)
SERIES = (
    ("0001-lib-bambi_avoidance", "lib/bambi_avoidance: the bambi_fw C avoidance module, built from the project's "
     "native/src with IEEE float semantics", ("src/lib/bambi_avoidance", "src/lib/CMakeLists.txt")),
    ("0002-msg-vehicle_collision_avoidance_thrust", "msg: vehicle_collision_avoidance_thrust (inputs and outputs of "
     "every avoidance cycle), logged by default",
     ("msg/VehicleCollisionAvoidanceThrust.msg", "msg/CMakeLists.txt", "src/modules/logger/logged_topics.cpp")),
    ("0003-mc_pos_control-bambi-avoidance-hook", "mc_pos_control: bambi_fw collision avoidance on the thrust "
     "setpoint (BF_* parameters)", ("src/modules/mc_pos_control",)),
)


def refresh_patches(cfg: Px4BuildConfig | None = None) -> list[Path]:
    """Developer tool: rewrite native/px4/patches from the edited PX4 tree (changes against bambi-base)."""
    cfg = cfg or default_config()
    src = cfg.src_dir
    _run(["git", "checkout", "-q", "-B", "bambi-refresh"], src, "git checkout -B")
    for _, subject, paths in SERIES:
        _run(["git", "add", "-A", "--", *paths], src, "git add")
        _run(["git", "commit", "-q", "--no-verify", "--allow-empty", "-m", subject], src, "git commit")
    for p in patch_files():
        p.unlink()
    out = []
    for k, (stem, _, _) in enumerate(SERIES):
        rev = f"HEAD~{len(SERIES) - 1 - k}"
        r = subprocess.run(["git", "format-patch", "--no-signature", "--no-numbered", "--zero-commit", "-1", "--stdout",
                            rev], cwd=src, capture_output=True, text=True, env=_git_env(), check=True)
        # drop the author date so that an unchanged series stays byte-identical
        text = "".join(line for line in r.stdout.splitlines(keepends=True) if not line.startswith("Date: "))
        path = PATCH_DIR / f"{stem}.patch"
        path.write_text(text)
        out.append(path)
    # back to the base commit with the edits in the working tree, as apply_patches leaves it
    _run(["git", "reset", "-q", "--mixed", BASE_TAG], src, "git reset")
    _run(["git", "checkout", "-q", "--detach", BASE_TAG], src, "git checkout base")
    _run(["git", "branch", "-q", "-D", "bambi-refresh"], src, "git branch -D")
    (src / ".bambi_patches.sha256").write_text(patch_digest(cfg.label) + "\n")
    return out
