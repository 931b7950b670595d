"""mutmut over the Python modules of :data:`tests.mutation.modules.PYTHON_MODULES`, in a copy.

mutmut (3.x) writes its trampolined mutants into ``mutants/`` of the tree it runs in; it runs
here in a :class:`~tests.mutation.scratch.ScratchTree`, whose ``pyproject.toml`` gets the
``[tool.mutmut]`` section, so the worktree is never touched and needs no mutmut config.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

from tests.mutation.modules import PYTHON_MODULES, PYTHON_TESTS, PYTHON_TESTS_DESELECTED, PYTHON_TESTS_IGNORED, RUN_ENV
from tests.mutation.scratch import ScratchTree

#: mutmut's status words -> the report's three outcomes (anything else is listed as is)
OUTCOME = {"killed": "killed", "survived": "survived", "timeout": "timeout",
           "segfault": "killed", "suspicious": "timeout", "caught by type check": "killed",
           # a mutant in code no selected test calls: nothing would catch it
           "no tests": "survived"}

_DUMP = r'''
import json, sys
import mutmut.__main__ as mm
from mutmut.configuration import config
out = []
for path in mm.walk_mutatable_files():
    m = mm.SourceFileMutationData(path=path)
    m.load()
    for name, code in m.exit_code_by_key.items():
        status = mm.status_by_exit_code[code]
        diff = mm.get_diff_for_mutant(name, path=m.path) if status in ("survived", "timeout", "no tests") else ""
        out.append({"path": str(path), "name": name, "status": status, "diff": diff})
json.dump(out, sys.stdout)
'''


def _toml_list(items: list[str]) -> str:
    return "[" + ", ".join(json.dumps(i) for i in items) + "]"


def configure(tree: ScratchTree, files: list[str], tests: list[str]) -> None:
    cfg = "\n".join([
        "", "[tool.mutmut]",
        'source_paths = ["bambi_fw/"]',
        # what the tests read besides the package (C sources, the dialect XML, the README)
        'also_copy = ["native/", "mavlink_defs/", "benchmarks/", "tests/", "setup.py", "Makefile", "README.md"]',
        f"only_mutate = {_toml_list(files)}",
        f"pytest_add_cli_args_test_selection = {_toml_list(tests)}",
        "pytest_add_cli_args = " + _toml_list(["-p", "no:randomly", "-p", "no:cacheprovider", "-q", "-o", "addopts="]
                                              + [f"--ignore={t}" for t in PYTHON_TESTS_IGNORED]
                                              + [f"--deselect={t}" for t in PYTHON_TESTS_DESELECTED]),
        'disable_mutation_types = ["string.lower", "string.upper", "string.wrap"]',
        "timeout_multiplier = 5.0", "timeout_constant = 10.0", "",
    ])
    p = tree.path("pyproject.toml")
    p.write_text(p.read_text() + cfg)


def run(tree: ScratchTree, modules: list[str], jobs: int,
        tests: list[str] | None = None) -> list[dict[str, Any]]:
    """Run mutmut on the named report modules; one dict per mutant (module, status, diff).

    ``tests`` replaces the selection (:data:`PYTHON_TESTS`): with fewer tests a run is
    faster and its score a lower bound (a mutant only the left-out tests would kill counts
    as survived)."""
    files = [f for m in modules for f in PYTHON_MODULES[m]]
    configure(tree, files, list(tests) if tests else PYTHON_TESTS)
    env = tree.env()
    env.update(RUN_ENV)
    mutmut = str(Path(sys.executable).with_name("mutmut"))
    # mutmut draws its own progress line (mutants done / total, per outcome)
    subprocess.run([mutmut, "run", "--max-children", str(jobs)], cwd=tree.root, env=env, check=True)
    return collect(tree.root, modules)


def collect(root: Path, modules: list[str]) -> list[dict[str, Any]]:
    """The rows of a mutmut run in ``root`` (finished or cut short: mutants not run yet are
    listed as "not checked")."""
    env = dict(__import__("os").environ)
    env["PYTHONPATH"] = str(root)
    dump = subprocess.run([sys.executable, "-c", _DUMP], cwd=root, env=env, check=True,
                          capture_output=True, text=True).stdout
    by_file = {f: m for m in modules for f in PYTHON_MODULES[m]}
    rows = []
    for r in json.loads(dump):
        rel = str(Path(r["path"]).as_posix())
        rel = rel[rel.index("bambi_fw/"):] if "bambi_fw/" in rel else rel
        module = by_file.get(rel)
        if module is None:
            continue
        rows.append({"module": module, "file": rel, "id": r["name"],
                     "outcome": OUTCOME.get(r["status"], r["status"]), "diff": r["diff"]})
    return rows
