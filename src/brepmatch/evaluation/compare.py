"""Two evaluation runs on the same pairs, compared pair by pair (their ``pairs.csv`` files).

How far a model's wrong or correct count moves against another's is judged with a paired
bootstrap over the pairs: draw the pairs with replacement, sum the per-pair differences, and
report the interval the middle ``level`` of the draws spans. Counts are entities (not %)."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import NamedTuple

import numpy as np

from brepmatch.errors import BadInputError
from brepmatch.vocabulary import KINDS


class PairCounts(NamedTuple):
    """Per pair (in ``pairs`` order) of one method and entity type: correct and wrong counts."""

    pairs: tuple[str, ...]
    correct: np.ndarray  # (n,) int, true positives + true negatives
    wrong: np.ndarray  # (n,) int, incorrect + false positives


class Difference(NamedTuple):
    """Run b against run a for one entity type: totals, b - a, and its bootstrap interval."""

    kind: str
    measure: str  # "wrong" or "correct"
    a: int
    b: int
    low: float
    high: float


def read_counts(path: Path, method: str, threshold: str = "") -> dict[str, PairCounts]:
    """Per entity type, the counts of ``method`` (at ``threshold``, "" for none) in a
    ``pairs.csv`` (subset ``all``); a file without that method is a :class:`BadInputError`."""
    rows: dict[str, dict[str, tuple[int, int]]] = {k: {} for k in KINDS}
    with open(path, newline="") as fh:
        for r in csv.DictReader(fh):
            if r["method"] == method and r["threshold"] == threshold and r["subset"] == "all":
                correct = int(r["true_positive"]) + int(r["true_negative"])
                rows[r["entity"]][r["pair"]] = (correct, int(r["incorrect"]) + int(r["false_positive"]))
    if not any(rows.values()):
        raise BadInputError(f"no rows of method {method!r} at threshold {threshold or 'none'!r}", str(path))
    out = {}
    for k, per in rows.items():
        names = tuple(sorted(per))
        out[k] = PairCounts(names, np.array([per[p][0] for p in names]), np.array([per[p][1] for p in names]))
    return out


def compare(
    a: dict[str, PairCounts], b: dict[str, PairCounts], draws: int = 2000, level: float = 0.95, seed: int = 0
) -> list[Difference]:
    """Wrong and correct counts of b against a per entity type, with the paired bootstrap
    interval of b - a (``draws`` resamplings of the pairs; both runs must hold the same pairs)."""
    rng = np.random.default_rng(seed)
    out = []
    for k in KINDS:
        if a[k].pairs != b[k].pairs:
            raise BadInputError(f"the two runs hold different {k} pairs (compare runs on the same split)")
        n = len(a[k].pairs)
        pick = rng.integers(0, n, size=(draws, n)) if n else np.zeros((draws, 0), dtype=np.int64)
        for measure in ("wrong", "correct"):
            da, db = getattr(a[k], measure), getattr(b[k], measure)
            sums = (db - da)[pick].sum(axis=1)
            lo, hi = np.quantile(sums, [(1 - level) / 2, (1 + level) / 2])
            out.append(Difference(k, measure, int(da.sum()), int(db.sum()), float(lo), float(hi)))
    return out
