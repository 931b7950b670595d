"""A copy of the source tree in a temporary directory, rebuilt and tested there.

Mutants are written into the copy only: the tree the tests were started from is never
modified. The copy is rebuilt through the normal CFFI build scripts
(``bambi_fw/_ffi_build.py``, ``bambi_fw/sim/_simcore_build.py``) and imported through
``PYTHONPATH`` (a path entry wins over the editable install's finder, which is consulted last).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

#: top-level entries not copied (environment, history, products of earlier runs)
_SKIP_TOP = {".venv", ".git", "build", "out", "mutants", ".hypothesis", ".pytest_cache", "artifacts"}
#: the two CFFI extension modules and their build scripts (relative to the tree)
BUILDS = {
    "native": ("bambi_fw/_ffi_build.py", "bambi_fw", "_native"),
    "simcore": ("bambi_fw/sim/_simcore_build.py", "bambi_fw/sim", "_simcore"),
}


@dataclass(frozen=True)
class TestRun:
    """Outcome of one pytest run on the copy."""

    outcome: str  #: "killed" (a test failed), "survived" (all passed) or "timeout"
    seconds: float
    returncode: int
    tail: str  #: last lines of pytest's output (which test failed)


class ScratchTree:
    """A copy of ``source`` (default: this tree) under a fresh temporary directory."""

    def __init__(self, source: Path = ROOT, parent: str | None = None) -> None:
        self.source = Path(source)
        self._tmp = tempfile.mkdtemp(prefix="bf-mutate-", dir=parent)
        self.root = Path(self._tmp) / "tree"
        shutil.copytree(self.source, self.root, symlinks=True, ignore=self._ignore)
        # the copy's extension modules are rebuilt under the interpreter's own suffix, which
        # importlib prefers over abi3; drop the copied ones so no stale build can be imported
        for pattern in ("bambi_fw/_native*.so", "bambi_fw/sim/_simcore*.so"):
            for p in self.root.glob(pattern):
                p.unlink()
        self.build(("native", "simcore"))

    def _ignore(self, directory: str, names: list[str]) -> set[str]:
        skip = {n for n in names if n == "__pycache__" or n.endswith(".pyc")}
        if Path(directory).resolve() == self.source.resolve():
            skip |= {n for n in names if n in _SKIP_TOP}
        return skip

    def close(self) -> None:
        shutil.rmtree(self._tmp, ignore_errors=True)

    def __enter__(self) -> "ScratchTree":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- files -----------------------------------------------------------------------------
    def path(self, rel: str) -> Path:
        return self.root / rel

    def read(self, rel: str) -> str:
        return self.path(rel).read_text()

    def write(self, rel: str, text: str) -> None:
        self.path(rel).write_text(text)

    # -- build -----------------------------------------------------------------------------
    def build(self, which: tuple[str, ...] = ("native",), timeout_s: float = 300.0) -> tuple[bool, str]:
        """Rebuild the named CFFI modules in the copy; (ok, compiler output tail)."""
        for name in which:
            script, _, _ = BUILDS[name]
            proc = subprocess.run(
                [sys.executable, script], cwd=self.root, env=self.env(), capture_output=True,
                text=True, timeout=timeout_s)
            if proc.returncode != 0:
                return False, (proc.stdout + proc.stderr)[-2000:]
        return True, ""

    def env(self) -> dict[str, str]:
        env = dict(os.environ)
        env["PYTHONPATH"] = str(self.root) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
        env["PYTHONDONTWRITEBYTECODE"] = "1"
        env.setdefault("CI", "true")  # hypothesis derandomized: the same examples every run
        env.pop("PYTEST_ADDOPTS", None)
        return env

    # -- tests -----------------------------------------------------------------------------
    def pytest(self, selection: list[str], timeout_s: float, extra_env: dict[str, str] | None = None) -> TestRun:
        """Run pytest on ``selection`` (paths or node ids relative to the tree), stopping at the
        first failure. A timeout counts apart from a kill (an endless loop is detected, not
        measured)."""
        env = self.env()
        env.update(extra_env or {})
        cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
               "-p", "no:randomly", "--no-header", "-o", "addopts=", "--tb=line", *selection]
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=self.root, env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True, start_new_session=True)
        try:
            out, _ = proc.communicate(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, 9)
            out, _ = proc.communicate()
            return TestRun("timeout", time.perf_counter() - t0, -9, (out or "")[-1500:])
        dt = time.perf_counter() - t0
        tail = "\n".join(out.strip().splitlines()[-8:])
        if proc.returncode == 0:
            return TestRun("survived", dt, 0, tail)
        if proc.returncode in (1,):
            return TestRun("killed", dt, proc.returncode, tail)
        # 2 interrupted (a collection error: the mutant broke an import), 3 internal error,
        # 4 usage, 5 nothing collected: every one is a failing suite, 5 is our own mistake
        if proc.returncode == 5:
            raise RuntimeError(f"pytest collected no test from {selection}:\n{tail}")
        return TestRun("killed", dt, proc.returncode, tail)
