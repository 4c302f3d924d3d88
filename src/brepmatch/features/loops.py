"""Loop and vertex feature matrices (numpy only, from edge features and the graph)."""

from __future__ import annotations

import numpy as np

from brepmatch.features import layout


def loop_matrix(
    loop_outer: np.ndarray,
    coedge_loop: np.ndarray,
    coedge_edge: np.ndarray,
    edge_length: np.ndarray,
    edge_centroid: np.ndarray,
    edge_bbox: np.ndarray,
) -> np.ndarray:
    """The (L, LOOP.width) matrix: outer flag, length, box, length-weighted centroid, coedges."""
    lay = layout.LOOP
    n = len(loop_outer)
    out = np.zeros((n, lay.width))
    out[:, lay["outer"]] = loop_outer[:, None]
    ln = edge_length[coedge_edge]
    total = np.bincount(coedge_loop, weights=ln, minlength=n)
    count = np.bincount(coedge_loop, minlength=n)
    out[:, lay["length"]] = total[:, None]
    cen = np.zeros((n, 3))
    plain = np.zeros((n, 3))
    for k in range(3):
        cen[:, k] = np.bincount(coedge_loop, weights=ln * edge_centroid[coedge_edge, k], minlength=n)
        plain[:, k] = np.bincount(coedge_loop, weights=edge_centroid[coedge_edge, k], minlength=n)
    weighted = total > 0
    cen[weighted] /= total[weighted, None]
    cen[~weighted] = plain[~weighted] / np.maximum(count[~weighted, None], 1)
    out[:, lay["centroid"]] = cen
    lo = np.full((n, 3), np.inf)
    hi = np.full((n, 3), -np.inf)
    np.minimum.at(lo, coedge_loop, edge_bbox[coedge_edge, :3])
    np.maximum.at(hi, coedge_loop, edge_bbox[coedge_edge, 3:])
    out[:, lay["bbox"]] = np.concatenate([lo, hi], axis=1)
    out[:, lay["coedges"]] = count[:, None]
    return out


def vertex_matrix(points: np.ndarray, degree: np.ndarray) -> np.ndarray:
    """The (V, VERTEX.width) matrix: position and degree."""
    lay = layout.VERTEX
    out = np.zeros((len(points), lay.width))
    out[:, lay["point"]] = points
    out[:, lay["degree"]] = degree[:, None]
    return out
