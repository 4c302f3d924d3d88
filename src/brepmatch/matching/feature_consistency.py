"""Entity matches that follow the feature changes: a hole that became a slot, or a slot that
became a hole (:mod:`brepmatch.matching.feature_changes`), is one feature changed in kind, and
its faces, edges and vertices have no partners one by one (a slot's two rounded ends are both
where the hole's bore is: neither is it). So the matches that join its entities to those of the
feature it became, or of any candidate of an ambiguous one, are taken out: every member of a
pattern of slots drilled as holes then reads alike (no partner entity by entity, the pattern
adapted as a whole), where the matcher would pair some members' faces and not others'.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

from brepmatch.matching.feature_changes import LISTS, feature_changes
from brepmatch.vocabulary import KINDS

if TYPE_CHECKING:
    from brepmatch.loading.part import Part
    from brepmatch.matching.result import Match, Matches


def without_kind_crossings(original: Part, updated: Part, matches: Matches) -> Matches:
    """``matches`` less those that join an entity of a hole or slot changed in kind to one of the
    feature it became (or a candidate of it); the same object when there are none."""
    ra, rb = original.recognised(), updated.recognised()
    if not ((ra.holes and rb.slots) or (ra.slots and rb.holes)):
        return matches  # no hole and slot to trade places
    joined: dict[str, set[tuple[int, int]]] = {kind: set() for kind in KINDS}
    for row in feature_changes(original, updated, matches, (ra, rb)):
        if row.updated_kind is None or row.original is None or row.kind == "pattern":
            continue
        x = getattr(ra, LISTS[row.kind])[row.original]
        targets = [row.updated] if row.updated is not None else list(row.candidates)
        for j in targets:
            y = getattr(rb, LISTS[row.updated_kind])[j]
            for kind in KINDS:
                joined[kind] |= {(a, b) for a in getattr(x, kind) for b in getattr(y, kind)}
    if not any(joined.values()):
        return matches

    def kept(kind: str) -> list[Match]:
        return [m for m in matches.of(kind) if (m.original, m.updated) not in joined[kind]]

    return replace(matches, faces=kept("faces"), edges=kept("edges"), vertices=kept("vertices"))
