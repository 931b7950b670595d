"""The mutation report: per module killed / survived / timeout, and every survivor's diff."""

from __future__ import annotations

import json
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

OUTCOMES = ("killed", "survived", "timeout")


def summary(rows: list[dict[str, Any]], explained: dict[str, str] | None = None) -> dict[str, dict[str, Any]]:
    """module -> counts per outcome and the score (killed over killed + survived + timeout);
    with ``explained``, also how many survivors are explained and the score with the
    survivors explained as equivalent left out (they cannot be killed by any test)."""
    explained = explained or {}
    per: dict[str, Counter[str]] = defaultdict(Counter)
    for r in rows:
        per[r["module"]][r["outcome"]] += 1
        if r["outcome"] in ("survived", "timeout"):
            why = explained.get(r["id"])
            if why is not None:
                per[r["module"]]["_explained"] += 1
                if why.startswith("equivalent"):
                    per[r["module"]]["_equivalent"] += 1
    out = {}
    for mod, c in sorted(per.items()):
        judged = sum(c[o] for o in OUTCOMES)
        killable = judged - c["_equivalent"]
        out[mod] = {**{o: c[o] for o in OUTCOMES},
                    "other": {k: v for k, v in c.items() if k not in OUTCOMES and not k.startswith("_")},
                    "total": judged, "killed_pct": round(100.0 * c["killed"] / judged, 1) if judged else None,
                    "explained": c["_explained"], "equivalent": c["_equivalent"],
                    "killed_of_killable_pct": round(100.0 * c["killed"] / killable, 1) if killable else None}
    return out


def write(out_dir: Path, name: str, rows: list[dict[str, Any]], meta: dict[str, Any],
          explained: dict[str, str] | None = None) -> dict[str, dict[str, Any]]:
    """``<name>.json`` (every mutant) and ``<name>.md`` (table and survivors' diffs)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    explained = explained or {}
    s = summary(rows, explained)
    (out_dir / f"{name}.json").write_text(json.dumps({"meta": meta, "summary": s, "mutants": rows}, indent=1))
    lines = [f"# Mutation report: {name}", "", "```", json.dumps(meta, indent=1), "```", "",
             "| module | killed | survived | timeout | other | killed % | survivors explained | of them equivalent | killed % of killable |",
             "|---|---|---|---|---|---|---|---|---|"]
    for mod, c in s.items():
        other = ", ".join(f"{k} {v}" for k, v in c["other"].items()) or "-"
        lines.append(f"| {mod} | {c['killed']} | {c['survived']} | {c['timeout']} | {other} | {c['killed_pct']} "
                     f"| {c['explained']} | {c['equivalent']} | {c['killed_of_killable_pct']} |")
    lines += ["", "Score: killed over killed + survived + timeout (mutants that do not build are",
              "listed under other, not scored). A timeout is a mutant that made the tests hang.",
              "Killable: all scored mutants but the survivors explained as equivalent",
              "(tests/mutation/explained.py); an unexplained survivor counts as killable.", ""]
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
