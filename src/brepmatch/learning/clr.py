"""Contrastive baseline (CLR): the same encoder trained with a contrastive loss on true pairs,
matched greedily by cosine similarity.

Training: for each entity type, InfoNCE over the true pairs of a pair of parts (each true
pair's two embeddings against all other entities of the other part, both directions,
temperature :data:`TEMPERATURE`). Matching runs in NumPy: :mod:`brepmatch.inference.clr`.
"""

from __future__ import annotations

from typing import Any

import torch

from brepmatch.learning.inputs import PairTensors
from brepmatch.learning.model import MatchModel
from brepmatch.vocabulary import KINDS

TEMPERATURE = 0.1


def contrastive_loss(model: MatchModel, pair: PairTensors) -> Any:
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
