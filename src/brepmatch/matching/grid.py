"""Neighbour search by hashing points into D+1 shifted grids.

Grid k (k = 0..D) has cubic cells of side (D+1)·δ, shifted by k·δ along every axis. Along one
axis the union of all grids' cell walls is spaced δ apart, so a pair closer than δ is split by
at most one grid per axis, i.e. by at most D of the D+1 grids: at least one grid puts both
points in one cell. Candidates from shared cells are then filtered by their true distance, so
the result is exactly the set of pairs within δ, without an O(n·m) scan.
"""

from __future__ import annotations

import numpy as np

#: the grid is built for a slightly larger δ, so pairs at exactly δ survive rounding
_MARGIN = 1.0 + 1e-9


def _cell_keys(points: np.ndarray, origin: np.ndarray, delta: float, k: int) -> np.ndarray:
    d = points.shape[1]
    side = (d + 1) * delta
    return np.floor((points - origin - k * delta) / side).astype(np.int64)


def _cell_ids(keys: np.ndarray) -> np.ndarray:
    """One int64 id per row of non-negative integer cell coordinates (n, D), equal exactly
    where the rows are: the coordinates as digits of one number where that fits in 62 bits
    (a 1-d unique is many times faster than a row unique), else the rows' unique index."""
    extent = keys.max(axis=0) + 1 if len(keys) else np.ones(keys.shape[1], dtype=np.int64)
    if float(np.prod(extent.astype(float))) < 2.0**62:
        return np.ravel_multi_index(tuple(keys.T), tuple(int(e) for e in extent))
    return np.unique(keys, axis=0, return_inverse=True)[1].reshape(-1)


def grid_pairs(a: np.ndarray, b: np.ndarray, delta: float) -> np.ndarray:
    """All (i, j) with ‖a[i] − b[j]‖₂ ≤ δ, as a sorted (k, 2) int64 array.

    ``a`` (n, D) and ``b`` (m, D) are finite points; ``delta`` > 0 in their units.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.ndim != 2 or b.ndim != 2 or a.shape[1] != b.shape[1]:
        raise ValueError("a and b must be (n, D) and (m, D) arrays of the same D")
    if not delta > 0:
        raise ValueError("delta must be positive")
    if len(a) == 0 or len(b) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    d = a.shape[1]
    origin = np.minimum(a.min(axis=0), b.min(axis=0))
    g = delta * _MARGIN
    found = []
    for k in range(d + 1):
        keys = np.concatenate([_cell_keys(a, origin, g, k), _cell_keys(b, origin, g, k)])
        inv = _cell_ids(keys - keys.min(axis=0))
        ia, ib = inv[: len(a)], inv[len(a) :]
        # join a and b on their cell id: sort b by cell, then look each a's cell range up
        order = np.argsort(ib, kind="stable")
        sb = ib[order]
        lo = np.searchsorted(sb, ia, side="left")
        hi = np.searchsorted(sb, ia, side="right")
        cnt = hi - lo
        if cnt.sum() == 0:
            continue
        rows = np.repeat(np.arange(len(a)), cnt)
        offs = np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt)
        cols = order[np.repeat(lo, cnt) + offs]
        found.append(np.stack([rows, cols], axis=1))
    if not found:
        return np.zeros((0, 2), dtype=np.int64)
    key = np.unique(np.concatenate([f[:, 0] * len(b) + f[:, 1] for f in found]))  # sorted: (i, j) order
    pairs = np.stack([key // len(b), key % len(b)], axis=1)
    dist = np.linalg.norm(a[pairs[:, 0]] - b[pairs[:, 1]], axis=1)
    return pairs[dist <= delta]


def brute_force_pairs(a: np.ndarray, b: np.ndarray, delta: float) -> np.ndarray:
    """Reference O(n·m) version of :func:`grid_pairs` (for tests)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if len(a) == 0 or len(b) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    dist = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=-1)
    return np.argwhere(dist <= delta).astype(np.int64)
