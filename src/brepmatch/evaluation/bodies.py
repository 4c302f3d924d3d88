"""Body pairs against a composed dataset's body truth (``truth.json``'s ``body_truth``), in the
classes the entities are scored in: per updated body, ``true positive`` (paired with its true
partner), ``true negative`` (added, and said so), ``missed`` (has a partner, left unpaired or
ambiguous), ``incorrect`` (paired with another), ``false positive`` (added, but paired).
Identical instances reported ``ambiguous`` are counted apart (``ambiguous``): the issue allows
them, and they are never wrong."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from brepmatch.matching.result import BodyPair


@dataclass
class BodyScore:
    """Counts of updated bodies per class, and removed originals said removed / paired."""

    tp: int = 0
    tn: int = 0
    missed: int = 0
    incorrect: int = 0
    fp: int = 0
    ambiguous: int = 0
    removed_right: int = 0
    removed_paired: int = 0
    wrong: list[str] = field(default_factory=list)

    def __iadd__(self, other: BodyScore) -> BodyScore:
        for name in ("tp", "tn", "missed", "incorrect", "fp", "ambiguous", "removed_right", "removed_paired"):
            setattr(self, name, getattr(self, name) + getattr(other, name))
        self.wrong += other.wrong
        return self

    @property
    def bodies(self) -> int:
        return self.tp + self.tn + self.missed + self.incorrect + self.fp


def score_bodies(rows: list[BodyPair], truth: list[dict[str, Any]], pair: str = "") -> BodyScore:
    """Score one pair's body rows against its ``body_truth`` (see the module)."""
    partner = {t["updated"]: t["original"] for t in truth if t["updated"] is not None}
    twice = {t["updated"] for t in truth if t["role"] == "twice" and t["updated"] is not None}
    got = {r.updated: r for r in rows if r.updated is not None}
    out = BodyScore()
    for j, i in partner.items():
        r = got.get(j)
        if r is not None and r.change == "ambiguous" and j in twice:
            out.ambiguous += 1
        elif i is None:
            if r is None or r.original is None:
                out.tn += 1
            else:
                out.fp += 1
                out.wrong.append(f"{pair}: added body {j} paired with {r.original}")
        elif r is None or r.original is None:
            out.missed += 1
        elif r.original == i:
            out.tp += 1
        else:
            out.incorrect += 1
            out.wrong.append(f"{pair}: body {j} paired with {r.original}, truth {i}")
    gone = {t["original"] for t in truth if t["updated"] is None and t["original"] is not None}
    paired = {r.original for r in rows if r.original is not None and r.updated is not None}
    out.removed_right = len(gone - paired)
    out.removed_paired = len(gone & paired)
    out.wrong += [f"{pair}: removed body {i} paired" for i in sorted(gone & paired)]
    return out
