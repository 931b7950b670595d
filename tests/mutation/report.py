"""The mutation report: per module killed / survived / timeout, and every survivor's diff."""

from __future__ import annotations

import json
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

OUTCOMES = ("killed", "survived", "timeout")


def summary(rows: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """module -> counts per outcome and the score (killed + timeout over all that built)."""
    per: dict[str, Counter[str]] = defaultdict(Counter)
    for r in rows:
        per[r["module"]][r["outcome"]] += 1
    out = {}
    for mod, c in sorted(per.items()):
        judged = sum(c[o] for o in OUTCOMES)
        out[mod] = {**{o: c[o] for o in OUTCOMES}, "other": {k: v for k, v in c.items() if k not in OUTCOMES},
                    "total": judged, "killed_pct": round(100.0 * c["killed"] / judged, 1) if judged else None}
    return out


def write(out_dir: Path, name: str, rows: list[dict[str, Any]], meta: dict[str, Any],
          explained: dict[str, str] | None = None) -> dict[str, dict[str, Any]]:
    """``<name>.json`` (every mutant) and ``<name>.md`` (table and survivors' diffs)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    s = summary(rows)
    explained = explained or {}
    (out_dir / f"{name}.json").write_text(json.dumps({"meta": meta, "summary": s, "mutants": rows}, indent=1))
    lines = [f"# Mutation report: {name}", "", "```", json.dumps(meta, indent=1), "```", "",
             "| module | killed | survived | timeout | other | killed % |", "|---|---|---|---|---|---|"]
    for mod, c in s.items():
        other = ", ".join(f"{k} {v}" for k, v in c["other"].items()) or "-"
        lines.append(f"| {mod} | {c['killed']} | {c['survived']} | {c['timeout']} | {other} | {c['killed_pct']} |")
    lines += ["", "Score: killed over killed + survived + timeout (mutants that do not build are",
              "listed under other, not scored). A timeout is a mutant that made the tests hang.", ""]
    for mod in s:
        surv = [r for r in rows if r["module"] == mod and r["outcome"] in ("survived", "timeout")]
        if not surv:
            continue
        lines += [f"## {mod}: {len(surv)} not killed", ""]
        for r in surv:
            why = explained.get(r["id"])
            lines += [f"### {r['id']} ({r['outcome']})", ""]
            if why:
                lines += [f"Explained: {why}", ""]
            lines += ["```diff", r.get("diff", "").strip(), "```", ""]
    (out_dir / f"{name}.md").write_text("\n".join(lines))
    return s
