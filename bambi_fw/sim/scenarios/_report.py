"""Shared output helpers: summary.json, report.md, PNG figures (matplotlib, headless)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Sequence

from bambi_fw.sim.metrics import jsonable


def out_dir(path: str | Path) -> Path:
    p = Path(path)
    p.mkdir(parents=True, exist_ok=True)
    return p


def write_summary(out: Path, summary: dict[str, Any]) -> Path:
    f = out / "summary.json"
    f.write_text(json.dumps(jsonable(summary), indent=2) + "\n")
    return f


def write_report(out: Path, text: str) -> Path:
    f = out / "report.md"
    f.write_text(text)
    return f


def md_table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    def cell(v: Any) -> str:
        if isinstance(v, float):
            return f"{v:.3f}"
        return "–" if v is None else str(v)

    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell(v) for v in r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def exit_label(exit_status_name: str) -> str:
    """Human label of an ExitStatus name: RUNNING means the run reached its duration
    still flying, which for a scenario is the good outcome."""
    return "ok (end of run)" if exit_status_name == "RUNNING" else exit_status_name.lower()
