"""The mutation report's arithmetic on hand-made rows (no mutant is run here)."""

from __future__ import annotations

from pathlib import Path

from tests.mutation import report


def _row(module: str, outcome: str, ident: str) -> dict[str, str]:
    return {"module": module, "file": f"{module}.py", "id": ident, "outcome": outcome, "diff": "-a\n+b"}


def test_scores_count_equivalent_survivors_apart(tmp_path: Path) -> None:
    rows = ([_row("m", "killed", f"k{i}") for i in range(8)]
            + [_row("m", "survived", "eq"), _row("m", "survived", "open"), _row("m", "timeout", "hang"),
               _row("m", "not checked", "later")])
    explained = {"eq": "equivalent: reads the same value", "open": "not killed (open): needs a rig"}
    s = report.write(tmp_path, "python", rows, {"modules": ["m"]}, explained)["m"]
    # 8 killed of 11 scored (the unchecked one is listed apart); 1 of the 3 survivors is
    # equivalent, so 8 of the 10 killable
    assert (s["killed"], s["survived"], s["timeout"], s["total"]) == (8, 2, 1, 11)
    assert s["other"] == {"not checked": 1}
    assert s["killed_pct"] == round(800 / 11, 1)
    assert (s["explained"], s["equivalent"]) == (2, 1)
    assert s["killed_of_killable_pct"] == 80.0
    md = (tmp_path / "python.md").read_text()
    assert "Explained: equivalent: reads the same value" in md
    assert "### hang (timeout)" in md and "### k0" not in md


def test_a_module_without_survivors_scores_100(tmp_path: Path) -> None:
    s = report.summary([_row("a", "killed", "x")], {})
    assert s["a"]["killed_pct"] == 100.0 and s["a"]["killed_of_killable_pct"] == 100.0
