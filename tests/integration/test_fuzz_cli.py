"""``bambi-fw fuzz`` end to end, briefly: the JSON report's shape and a clean exit.

The real campaigns are `make fuzz-smoke` (part of `make test`: a planted-bug
self-test, then 60 s) and `make fuzz` (10 min); this only checks the command.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from bambi_fw.cli import main

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(shutil.which("clang") is None, reason="clang not installed (make deps-apt)"),
]


def test_fuzz_command_reports_json_and_exits_zero(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    art = tmp_path / "art"
    rc = main(["fuzz", "--seconds", "3", "--json", "--artifacts", str(art),
               "--corpus", str(tmp_path / "corpus"), "--differential", "30"])
    rep = json.loads(capsys.readouterr().out)
    assert rc == 0 and rep["ok"] and rep["findings"] == []
    assert rep["executions"] > 100 and rep["exec_per_s"] > 0
    assert rep["edges"] > 0 and rep["features"] >= rep["edges"] and rep["corpus_units"] > 0
    assert rep["seeds"] > 200 and rep["dictionary_entries"] > 200
    assert rep["differential"]["streams"] > 30 and rep["differential"]["mismatches"] == 0
    assert json.loads((art / "report.json").read_text())["executions"] == rep["executions"]
    assert (art / "fuzz.log").stat().st_size > 0
