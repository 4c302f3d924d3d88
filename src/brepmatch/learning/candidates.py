"""Candidate pairs for scoring: for every updated entity, the nearest original entities in the
pair frame and the most similar by encoder embedding (unions of both top-k lists)."""

from __future__ import annotations

import torch

K_SPACE = 12
K_EMBED = 8


def candidates(pos_a: torch.Tensor, pos_b: torch.Tensor, emb_a: torch.Tensor, emb_b: torch.Tensor,
               k_space: int = K_SPACE, k_embed: int = K_EMBED) -> torch.Tensor:
    """(k, 2) unique (original, updated) candidate pairs, sorted."""
    na, nb = pos_a.shape[0], pos_b.shape[0]
    if na == 0 or nb == 0:
        return torch.zeros((0, 2), dtype=torch.int64)
    out = []
    ks = min(k_space, na)
    d = torch.cdist(pos_b, pos_a)
    near = d.topk(ks, dim=1, largest=False).indices  # (nb, ks)
    out.append(torch.stack([near.reshape(-1), torch.arange(nb).repeat_interleave(ks)], dim=1))
    ke = min(k_embed, na)
    if ke:
        ea = torch.nn.functional.normalize(emb_a, dim=1)
        eb = torch.nn.functional.normalize(emb_b, dim=1)
        sim = eb @ ea.T
        top = sim.topk(ke, dim=1).indices
        out.append(torch.stack([top.reshape(-1), torch.arange(nb).repeat_interleave(ke)], dim=1))
    return torch.unique(torch.cat(out), dim=0)
