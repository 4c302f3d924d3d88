"""Candidate pairs for scoring: for every updated entity, the nearest original entities in the
pair frame and the most similar by encoder embedding (the union of both lists); during
inference also the entities nearest to where matched neighbours say an entity went
(:func:`shifted_candidates`). Pairs are (k, 2) int64 (original, updated), sorted, unique."""

from __future__ import annotations

import numpy as np

K_SPACE = 12
K_EMBED = 8
K_SHIFT = 4
#: rows of a distance matrix computed at once (bounds the memory of large parts)
CHUNK = 2048


def _nearest(query: np.ndarray, ref: np.ndarray, k: int) -> np.ndarray:
    """(len(query), k) indices of the ``k`` rows of ``ref`` nearest to each query row."""
    out = np.empty((query.shape[0], k), dtype=np.int64)
    r64 = ref.astype(np.float64)
    rr = (r64 * r64).sum(axis=1)
    for start in range(0, query.shape[0], CHUNK):
        q = query[start : start + CHUNK].astype(np.float64)
        d2 = (q * q).sum(axis=1)[:, None] + rr[None, :] - 2.0 * (q @ r64.T)
        out[start : start + CHUNK] = _smallest(d2, k)
    return out


def _smallest(d: np.ndarray, k: int) -> np.ndarray:
    """Column indices of the ``k`` smallest entries of each row of ``d``."""
    if k >= d.shape[1]:
        return np.broadcast_to(np.arange(d.shape[1]), (d.shape[0], d.shape[1])).copy()
    return np.argpartition(d, k - 1, axis=1)[:, :k]


def _unique(orig: np.ndarray, upd: np.ndarray, nb: int) -> np.ndarray:
    key = np.unique(orig * nb + upd)
    return np.stack([key // nb, key % nb], axis=1)


def normalised(e: np.ndarray) -> np.ndarray:
    """Rows scaled to unit length (``torch.nn.functional.normalize``: norms below 1e-12 count as 1e-12)."""
    return e / np.maximum(np.linalg.norm(e, axis=1, keepdims=True), 1e-12)


def candidates(
    pos_a: np.ndarray,
    pos_b: np.ndarray,
    emb_a: np.ndarray,
    emb_b: np.ndarray,
    k_space: int = K_SPACE,
    k_embed: int = K_EMBED,
    both_sides: bool = False,
) -> np.ndarray:
    """(k, 2) unique (original, updated) candidate pairs, sorted. ``both_sides``: also, for
    every original entity, the ``k_space`` updated entities nearest to it."""
    na, nb = pos_a.shape[0], pos_b.shape[0]
    if na == 0 or nb == 0:
        return np.zeros((0, 2), dtype=np.int64)
    ks, ke = min(k_space, na), min(k_embed, na)
    near = _nearest(pos_b, pos_a, ks)
    rows = [near.reshape(-1)]
    cols = [np.repeat(np.arange(nb), ks)]
    if both_sides:
        kb = min(k_space, nb)
        rows.append(np.repeat(np.arange(na), kb))
        cols.append(_nearest(pos_a, pos_b, kb).reshape(-1))
    if ke:
        sim = normalised(emb_b) @ normalised(emb_a).T
        rows.append(_smallest(-sim, ke).reshape(-1))
        cols.append(np.repeat(np.arange(nb), ke))
    return _unique(np.concatenate(rows), np.concatenate(cols), nb)


def shifted_candidates(
    pos_a: np.ndarray,
    pos_b: np.ndarray,
    shift_a: np.ndarray,
    shift_b: np.ndarray,
    ask_a: np.ndarray,
    ask_b: np.ndarray,
    free_a: np.ndarray,
    free_b: np.ndarray,
    k: int = K_SHIFT,
) -> np.ndarray:
    """(m, 2) (original, updated) pairs near where the matched neighbours say an entity went.

    For each updated entity in the mask ``ask_b``, the ``k`` free originals nearest to its
    position minus ``shift_b`` (the mean displacement of its matched neighbours, in the pair
    frame); for each original in ``ask_a``, the ``k`` free updated entities nearest to its
    position plus ``shift_a``. A region that moved by more than the spacing of repeated
    features (a stretched stack of ribs) has its true pairs outside the static nearest
    candidates; once part of the region is matched, these find them.
    """
    orig, upd = [np.zeros(0, np.int64)], [np.zeros(0, np.int64)]
    for ask, pos, shift, sign, other, free, updated_asks in (
        (ask_b, pos_b, shift_b, -1.0, pos_a, free_a, True),
        (ask_a, pos_a, shift_a, 1.0, pos_b, free_b, False),
    ):
        who = np.flatnonzero(ask)
        idx = np.flatnonzero(free)
        if who.size == 0 or idx.size == 0:
            continue
        near = idx[_nearest(pos[who] + sign * shift[who], other[idx], min(k, idx.size))]
        src = np.repeat(who, near.shape[1])
        (upd if updated_asks else orig).append(src)
        (orig if updated_asks else upd).append(near.reshape(-1))
    return _unique(np.concatenate(orig), np.concatenate(upd), max(pos_b.shape[0], 1))
