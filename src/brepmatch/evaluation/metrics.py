"""The SPEC metric classes: every entity of the updated part falls in exactly one.

* true positive: has a true partner and is matched to it;
* true negative: has no true partner and is left unmatched;
* missed: has a true partner and is left unmatched;
* incorrect: has a true partner and is matched to another original entity;
* false positive: has no true partner and is matched.

One-to-many truth (``also``): an updated entity listed in ``also`` of original o counts as a
true positive when matched to o, as a true negative when left unmatched (o can be matched
once only), and as incorrect when matched elsewhere. The main partner of o left unmatched
while o was matched to one of its ``also`` entities is a true negative too. A predicted ``also``
entity counts as matched to its original (a piece of it): right where the truth says so, a
false positive or incorrect where it does not. A predicted merge (``merged``: several originals
became one updated entity) is right when the truth's partner is among those originals.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from brepmatch.matching.result import Matches
from brepmatch.vocabulary import KINDS, Kind

CLASSES = ("true_positive", "true_negative", "missed", "incorrect", "false_positive")


@dataclass
class Counts:
    """Class counts for one entity type (sums over pairs add up)."""

    values: np.ndarray = field(default_factory=lambda: np.zeros(5, dtype=np.int64))

    def __add__(self, other: Counts) -> Counts:
        return Counts(self.values + other.values)

    @property
    def entities(self) -> int:
        return int(self.values.sum())

    def rates(self) -> dict[str, float]:
        n = max(self.entities, 1)
        return {c: float(v) / n for c, v in zip(CLASSES, self.values)}

    def correct(self) -> float:
        r = self.rates()
        return r["true_positive"] + r["true_negative"]

    def wrong(self) -> float:
        r = self.rates()
        return r["incorrect"] + r["false_positive"]


def classify(
    pred: Matches,
    truth: Matches,
    n_updated: dict[str, int],
    subset: dict[Kind, set[int]] | None = None,
    unlabelled: dict[Any, Any] | None = None,
    split_original: dict[Any, Any] | None = None,
) -> dict[Kind, Counts]:
    """Counts per entity type; ``subset`` restricts each type to those updated indices.

    ``unlabelled`` (from a truth file: ``{"original": {kind: [i..]}, "updated": {kind: [j..]}}``)
    names entities the truth says nothing about: an unlabelled updated entity is not scored,
    nor is a match the truth cannot judge (to an unlabelled original, where the truth has no
    partner for the updated entity). ``split_original`` (``{kind: [[piece, first], ...]}``)
    names pieces of one original entity: a match to a piece counts as a match to the first.
    """
    same = {k: {int(a): int(b) for a, b in (split_original or {}).get(k, ())} for k in KINDS}
    skip_u = {k: set((unlabelled or {}).get("updated", {}).get(k, ())) for k in KINDS}
    skip_o = {k: set((unlabelled or {}).get("original", {}).get(k, ())) for k in KINDS}
    out = {}
    for kind in KINDS:
        main = {m.updated: m.original for m in truth.of(kind)}
        also = {u: m.original for m in truth.of(kind) for u in m.also}
        also_of = {m.original: set(m.also) for m in truth.of(kind)}
        got = {u: same[kind].get(m.original, m.original) for m in pred.of(kind) for u in m.also}
        got.update({m.updated: same[kind].get(m.original, m.original) for m in pred.of(kind)})
        # a merge names several originals for one updated entity: the one the truth names counts
        for m in pred.of(kind):
            sources = {same[kind].get(o, o) for o in (m.original, *m.merged)}
            if m.merged and main.get(m.updated) in sources:
                got[m.updated] = main[m.updated]
        got_inv = {same[kind].get(m.original, m.original): m.updated for m in pred.of(kind)}
        c = np.zeros(5, dtype=np.int64)
        ids = range(n_updated[kind]) if subset is None else sorted(subset[kind])
        for u in ids:
            p = got.get(u)
            if u in skip_u[kind] or (p in skip_o[kind] and u not in main and u not in also):
                continue
            if u in main:
                o = main[u]
                if p == o:
                    c[0] += 1
                elif p is None:
                    c[1 if got_inv.get(o) in also_of.get(o, ()) else 2] += 1
                else:
                    c[3] += 1
            elif u in also:
                o = also[u]
                c[0 if p == o else 1 if p is None else 3] += 1
            else:
                c[1 if p is None else 4] += 1
        out[kind] = Counts(c)
    return out
