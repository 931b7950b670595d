"""Survivors of ``make mutate`` read and explained: mutant id -> why no test can kill it
(equivalent) or which test now does. The report prints the reason under the survivor's diff.

Ids are the report's: ``path:line:operator:offset`` (C) and mutmut's names (Python); an id
goes stale when its source moves, and then simply shows unexplained in the next report.
"""

from __future__ import annotations

EXPLAINED: dict[str, str] = {}
