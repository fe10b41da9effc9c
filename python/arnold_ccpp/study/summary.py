"""Medians of a study's results per workplace and planner, as ``compare`` takes them."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .tasks import ERROR

#: The columns :func:`summarize` gives medians of; ``*_to_target`` count a start that does not
#: reach the target as infinitely long, as ``compare`` does.
SUMMARY_MEDIANS = (
    "coverage", "iterations_to_target", "length_to_target", "revisits", "evenness_cv",
    "transition_entropy", "hit_rate_velocity", "hit_rate_markov", "hit_rate", "transit_share",
    "turns", "turning", "lyapunov", "seconds",
)  # fmt: skip


def summarize(results: Any) -> Any:
    """Medians per workplace and planner of a results DataFrame (:func:`read_results`), as
    ``compare`` takes them: one row per pair with ``runs``, ``reached``, ``errors``, the medians
    of :data:`SUMMARY_MEDIANS` over the rows that are not errors (``iterations_to_target`` and
    ``length_to_target`` are ``inf`` once half of them miss the target) and ``collisions``
    summed (None on rectangles)."""
    import pandas as pd  # type: ignore[import-untyped,unused-ignore]

    rows = []
    for (wp, pl), g in results.groupby(["workplace", "planner"], sort=True):
        ok = g[g["status"] != ERROR]
        r: dict[str, Any] = {"workplace": wp, "planner": pl, "runs": len(g),
                             "reached": int(ok["reached"].fillna(False).astype(bool).sum()),
                             "errors": len(g) - len(ok)}  # fmt: skip
        for col in SUMMARY_MEDIANS:
            x = ok[col].astype("float64")
            if col.endswith("_to_target"):
                x = x.fillna(math.inf)
            else:
                x = x.dropna()
            r[col] = float(np.median(x)) if len(x) else None
        cols = ok["collisions"].dropna()
        r["collisions"] = int(cols.sum()) if len(cols) else None
        rows.append(r)
    return pd.DataFrame(rows, columns=["workplace", "planner", "runs", "reached", "errors",
                                       *SUMMARY_MEDIANS, "collisions"])  # fmt: skip
