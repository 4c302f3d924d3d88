"""The contrastive baseline's matching (``brepmatch match --method clr``), in NumPy: exact
matches (and seeds) first, then the remaining pairs in order of decreasing cosine similarity of
their encoder embeddings, mapped to [0, 1] as (1 + cos) / 2, while they stay at or above the
threshold; one-to-one. Training (InfoNCE on true pairs) is :mod:`brepmatch.learning.clr`."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from brepmatch.inference.arrays import pair_arrays
from brepmatch.inference.candidates import normalised
from brepmatch.inference.defaults import DEFAULT_CLR_THRESHOLD
from brepmatch.inference.network import Network
from brepmatch.matching.result import Match, Matches
from brepmatch.vocabulary import KINDS, Kind

if TYPE_CHECKING:
    from brepmatch.loading.part import Part

DEFAULT_THRESHOLD = DEFAULT_CLR_THRESHOLD


def _greedy(out: Matches, kind: Kind, sim: np.ndarray, threshold: float) -> None:
    """Append to ``out`` the free pairs of ``sim`` (updated × original) at or above
    ``threshold``, best first (ties in index order), one-to-one."""
    used_a = {m.original for m in out.of(kind)}
    used_b = {m.updated for m in out.of(kind)}
    flat = sim.reshape(-1)
    keep = np.flatnonzero(flat >= threshold)
    na = sim.shape[1]
    for idx in keep[np.argsort(-flat[keep], kind="stable")].tolist():
        j, i = divmod(idx, na)
        if i in used_a or j in used_b:
            continue
        out.of(kind).append(Match(i, j, round(float(flat[idx]), 6), "clr"))
        used_a.add(i)
        used_b.add(j)


def clr_match(
    net: Network, original: Part, updated: Part, base: Matches, threshold: float = DEFAULT_THRESHOLD
) -> Matches:
    """Grow ``base`` (exact + seeds) by embedding similarity down to ``threshold``."""
    enc = net.encode(pair_arrays(original, updated))
    out = Matches(list(base.faces), list(base.edges), list(base.vertices), method="clr", threshold=threshold)
    for k in KINDS:
        ha, hb = enc.ha[k], enc.hb[k]
        if ha.shape[0] and hb.shape[0]:
            _greedy(out, k, (1 + normalised(hb) @ normalised(ha).T) / 2, threshold)
    return out
