"""Contrastive baseline (CLR): the same encoder trained with a contrastive loss on true pairs,
matched greedily by cosine similarity.

Training: for each entity type, InfoNCE over the true pairs of a pair of parts (each true
pair's two embeddings against all other entities of the other part, both directions,
temperature :data:`TEMPERATURE`). Matching: exact matches (and seeds) first, then the
remaining pairs in order of decreasing similarity, mapped to [0, 1] as (1 + cos) / 2, while
they stay above the threshold; one-to-one.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch

from brepmatch.learning.inputs import PairTensors, pair_tensors
from brepmatch.learning.model import KINDS, MatchModel
from brepmatch.matching.result import Match, Matches

if TYPE_CHECKING:
    from brepmatch.loading.part import Part

TEMPERATURE = 0.1
DEFAULT_THRESHOLD = 0.9


def contrastive_loss(model: MatchModel, pair: PairTensors):
    ha, hb = model.encoder(pair.a), model.encoder(pair.b)
    losses = []
    for k in KINDS:
        t = pair.truth[k]
        if t.shape[0] < 2:
            continue
        za = torch.nn.functional.normalize(ha[k], dim=1)
        zb = torch.nn.functional.normalize(hb[k], dim=1)
        logits = za[t[:, 0]] @ zb.T / TEMPERATURE  # each true original against all updated
        losses.append(torch.nn.functional.cross_entropy(logits, t[:, 1]))
        logits = zb[t[:, 1]] @ za.T / TEMPERATURE
        losses.append(torch.nn.functional.cross_entropy(logits, t[:, 0]))
    return torch.stack(losses).mean() if losses else None


@torch.no_grad()
def clr_match(
    model: MatchModel, original: Part, updated: Part, base: Matches, threshold: float = DEFAULT_THRESHOLD
) -> Matches:
    model.eval()
    pair = pair_tensors(original, updated)
    ha, hb = model.encoder(pair.a), model.encoder(pair.b)
    out = Matches(
        faces=list(base.faces), edges=list(base.edges), vertices=list(base.vertices), method="clr", threshold=threshold
    )
    for k in KINDS:
        if ha[k].shape[0] == 0 or hb[k].shape[0] == 0:
            continue
        sim = (1 + torch.nn.functional.normalize(hb[k], dim=1) @ torch.nn.functional.normalize(ha[k], dim=1).T) / 2
        used_a = {m.original for m in out.of(k)}
        used_b = {m.updated for m in out.of(k)}
        flat = sim.flatten()
        keep = torch.nonzero(flat >= threshold).squeeze(1)
        order = keep[torch.argsort(flat[keep], descending=True, stable=True)]
        na = sim.shape[1]
        for idx in order.tolist():
            j, i = divmod(idx, na)
            if i in used_a or j in used_b:
                continue
            out.of(k).append(Match(i, j, round(float(flat[idx]), 6), "clr"))
            used_a.add(i)
            used_b.add(j)
    return out
