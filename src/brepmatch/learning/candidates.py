"""Candidate pairs for scoring: for every updated entity, the nearest original entities in the
pair frame and the most similar by encoder embedding (unions of both top-k lists); during
inference also the entities nearest to where matched neighbours say an entity went
(:func:`shifted_candidates`)."""

from __future__ import annotations

import torch

K_SPACE = 12
K_EMBED = 8
K_SHIFT = 4


def candidates(
    pos_a: torch.Tensor,
    pos_b: torch.Tensor,
    emb_a: torch.Tensor,
    emb_b: torch.Tensor,
    k_space: int = K_SPACE,
    k_embed: int = K_EMBED,
) -> torch.Tensor:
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
    pairs = torch.cat(out)
    key = torch.unique(pairs[:, 0] * nb + pairs[:, 1])  # sorted: the order of torch.unique(dim=0), faster
    return torch.stack([key // nb, key % nb], dim=1)


def shifted_candidates(
    pos_a: torch.Tensor,
    pos_b: torch.Tensor,
    shift_a: torch.Tensor,
    shift_b: torch.Tensor,
    ask_a: torch.Tensor,
    ask_b: torch.Tensor,
    free_a: torch.Tensor,
    free_b: torch.Tensor,
    k: int = K_SHIFT,
) -> torch.Tensor:
    """(m, 2) (original, updated) pairs near where the matched neighbours say an entity went.

    For each updated entity in the mask ``ask_b``, the ``k`` free originals nearest to its
    position minus ``shift_b`` (the mean displacement of its matched neighbours, in the pair
    frame); for each original in ``ask_a``, the ``k`` free updated entities nearest to its
    position plus ``shift_a``. A region that moved by more than the spacing of repeated
    features (a stretched stack of ribs) has its true pairs outside the static nearest
    candidates; once part of the region is matched, these find them.
    """
    out = [torch.zeros((0, 2), dtype=torch.int64)]
    for ask, pos, shift, sign, other, free, flip in (
        (ask_b, pos_b, shift_b, -1.0, pos_a, free_a, True),
        (ask_a, pos_a, shift_a, 1.0, pos_b, free_b, False),
    ):
        who = ask.nonzero().squeeze(1)
        nf = int(free.sum())
        if who.numel() == 0 or nf == 0:
            continue
        idx = free.nonzero().squeeze(1)
        d = torch.cdist(pos[who] + sign * shift[who], other[idx])
        near = idx[d.topk(min(k, nf), dim=1, largest=False).indices]  # (len(who), k)
        src = who.repeat_interleave(near.shape[1])
        pairs = torch.stack([near.reshape(-1), src], dim=1) if flip else torch.stack([src, near.reshape(-1)], dim=1)
        out.append(pairs)
    pairs = torch.cat(out)
    nb = max(pos_b.shape[0], 1)
    key = torch.unique(pairs[:, 0] * nb + pairs[:, 1])  # sorted, as torch.unique(dim=0) gives
    return torch.stack([key // nb, key % nb], dim=1)
