"""What the methods start from: user seeds merged with exact matches, the translated matches of
rigidly moved regions, and the small set operations on matches they share."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from brepmatch.matching.exact import exact_match
from brepmatch.matching.overlap import unique_face_overlaps
from brepmatch.matching.result import Match, Matches
from brepmatch.matching.translated import translated_match
from brepmatch.vocabulary import KINDS

if TYPE_CHECKING:
    from brepmatch.loading.part import Part


def merge_seeds(seeds: Matches | None, found: Matches) -> Matches:
    """Seeds first (kept as given, source ``seed``), then every found match that touches no
    seeded index. The result is one-to-one."""
    if seeds is None:
        return found
    out = Matches(method=found.method, threshold=found.threshold)
    for kind in KINDS:
        given = [Match(m.original, m.updated, 1.0, "seed", m.also) for m in seeds.of(kind)]
        used_a = {m.original for m in given}
        used_b = {m.updated for m in given}
        rest = [m for m in found.of(kind) if m.original not in used_a and m.updated not in used_b]
        setattr(out, kind, given + rest)
    return out


def seeded_base(original: Part, updated: Part, seeds: Matches | None, delta: float | None) -> Matches:
    """Exact matches with the seeds put first (seeds win any conflict)."""
    return merge_seeds(seeds, exact_match(original, updated, delta=delta))


def seed_subset(base: Matches, fraction: float) -> Matches:
    """A fixed pseudo-random ``fraction`` of the exact matches of each type (for ablations)."""

    out = Matches(method=base.method, threshold=base.threshold)
    for kind in KINDS:
        ms = base.of(kind)
        keep = np.random.default_rng(0).permutation(len(ms))[: int(round(fraction * len(ms)))]
        setattr(out, kind, [ms[i] for i in sorted(keep)])
    return out


def with_translated(original: Part, updated: Part, base: Matches, delta: float | None = None) -> Matches:
    """``base`` plus the matches of rigidly moved regions (:mod:`brepmatch.matching.translated`)
    among the entities it leaves free: the learned matcher's seeds."""

    return joined(base, translated_match(original, updated, base, delta=delta))


def joined(first: Matches, more: Matches) -> Matches:
    """``first``'s matches then ``more``'s (which must be disjoint from them), with ``first``'s
    method and threshold."""
    out = Matches(method=first.method, threshold=first.threshold)
    for kind in KINDS:
        setattr(out, kind, list(first.of(kind)) + list(more.of(kind)))
    return out


def model_seeds(original: Part, updated: Part, delta: float | None = None, overlaps: bool = False) -> Matches:
    """The exact matches plus the translated matches of rigidly moved regions: what training
    caches as inference's seeds. With ``overlaps``, also the faces that overlap one face of the
    other part and no other, first: what ``--method model`` starts from without user seeds."""
    base = unique_face_overlaps(original, updated, delta) if overlaps else exact_match(original, updated, delta=delta)
    return with_translated(original, updated, base, delta)


def settled(original: Part, updated: Part, base: Matches) -> bool:
    """Whether ``base`` leaves nothing to match: for every entity type, every original or every
    updated entity is matched."""
    co, cu = original.counts(), updated.counts()
    return all(
        len(set(base.claimed(k, "original"))) >= co[k] or len(set(base.claimed(k, "updated"))) >= cu[k] for k in KINDS
    )
