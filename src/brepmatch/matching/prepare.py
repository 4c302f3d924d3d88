"""The pair as every method matches it: in one frame (the registration's motion put on the
updated part) with the seeds of the regions that moved rigidly apart."""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from brepmatch.loading.part import placed
from brepmatch.matching.alignment import Alignment
from brepmatch.matching.exact import Tolerances, exact_match
from brepmatch.matching.registration import register
from brepmatch.matching.result import Matches
from brepmatch.matching.seeds import joined, merge_seeds
from brepmatch.matching.translated import confirmed_under

if TYPE_CHECKING:
    from brepmatch.loading.part import Part


class AlignedPair(NamedTuple):
    """A pair as matched: the original, the updated part in the original's frame, and how."""

    original: Part
    updated: Part
    alignment: Alignment


def aligned(original: Part, updated: Part, align: bool | Alignment = True) -> AlignedPair:
    """(original, updated as matched, alignment). The alignment's motion carries the original
    onto the updated part (registered when ``align`` is True, :mod:`brepmatch.matching.registration`;
    given as an :class:`Alignment`; none when False). Its inverse is put on the updated part,
    so the pair is matched in the original's frame: every method compares positions alike
    either way, and the learned matcher sees parts as they were designed, as in training."""

    if isinstance(align, Alignment):
        alignment = align
    else:
        alignment = register(original, updated) if align else Alignment.identity("off")
    if alignment.applied:
        updated = placed(updated, np.linalg.inv(alignment.matrix))
    return AlignedPair(original, updated, alignment)


def with_regions(
    original: Part, updated: Part, alignment: Alignment, seeds: Matches | None, delta: float | None = None
) -> Matches | None:
    """``seeds`` plus the matches of the regions the registration found moved rigidly apart
    from its motion (``alignment.regions``), each under its translation relative to the motion
    (in the original's frame), among what exact matching and the earlier regions leave free."""
    if not alignment.regions:
        return seeds

    tol = Tolerances.for_pair(original, updated, delta)
    r, t = alignment.matrix[:3, :3], alignment.matrix[:3, 3]
    settled = merge_seeds(seeds, exact_match(original, updated, delta=delta))
    found = Matches(method="translated")
    for region in alignment.regions:
        more = confirmed_under(original, updated, joined(settled, found), r.T @ (region.matrix[:3, 3] - t), tol)
        found = joined(found, more)
    return joined(seeds, found) if seeds is not None else found
