"""Model inputs as arrays: a pair of parts in the pair's common frame.

Feature matrices come from :mod:`brepmatch.features` mapped into the pair frame; magnitudes
are made O(1): areas by their square root, second moments by their fourth root, counts by
log(1 + n). Grids are channel-first (F, 7, G, G). Floats are float32, indices int64 (-1 for
an edge's missing end). :mod:`brepmatch.learning.inputs` turns the same arrays into tensors.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from brepmatch.features import layout
from brepmatch.features.frame import Frame
from brepmatch.vocabulary import KINDS

if TYPE_CHECKING:
    from brepmatch.loading.part import Part

#: the node types of the network's graph, in the order of its joint-graph blocks
TYPES = ("faces", "loops", "edges", "vertices")


def soft(m: np.ndarray, lay: layout.Layout) -> np.ndarray:
    """A feature matrix with areas, moments and counts brought to O(1) (float64)."""
    out = m.astype(np.float64, copy=True)
    for unit, power in (("area", 0.5), ("moment", 0.25)):
        cols = lay.unit_mask(unit)
        if cols:
            out[:, cols] = np.sign(out[:, cols]) * np.abs(out[:, cols]) ** power
    cols = lay.unit_mask("count")
    if cols:
        out[:, cols] = np.log1p(np.maximum(out[:, cols], 0))
    return out


@dataclass(frozen=True)
class PartArrays:
    """One part's inputs (normalised in its pair's frame) and incidences."""

    x: dict[str, np.ndarray]  # per type: (n, d) float32
    grid: np.ndarray  # (F, 7, G, G) float32
    samples: np.ndarray  # (E, 6·S) float32: edge samples flattened
    pos: dict[str, np.ndarray]  # faces/edges/vertices: (n, 3) centroids / points in the frame
    code: dict[str, np.ndarray]  # faces: surface code, edges: curve code (int64)
    loop_face: np.ndarray  # (L,)
    coedge_loop: np.ndarray  # (C,)
    coedge_edge: np.ndarray  # (C,)
    edge_vertices: np.ndarray  # (E, 2), -1 possible
    face_adjacency: np.ndarray  # (K, 2)

    def counts(self) -> dict[str, int]:
        return {t: int(self.x[t].shape[0]) for t in TYPES}


@dataclass(frozen=True)
class PairArrays:
    a: PartArrays  # original
    b: PartArrays  # updated


def _f32(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float32)


def _i64(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.int64)


def part_arrays(part: Part, frame: Frame) -> PartArrays:
    """The inputs of one loaded part in ``frame``."""
    f = part.features.in_frame(frame)
    g = part.graph
    return PartArrays(
        x={
            "faces": _f32(soft(f.face, layout.FACE)),
            "loops": _f32(soft(f.loop, layout.LOOP)),
            "edges": _f32(soft(f.edge, layout.EDGE)),
            "vertices": _f32(soft(f.vertex, layout.VERTEX)),
        },
        grid=_f32(np.transpose(f.face_grid, (0, 3, 1, 2))),
        samples=_f32(f.edge_samples.reshape(len(f.edge_samples), -1)),
        pos={
            "faces": _f32(f.face[:, layout.FACE["centroid"]]),
            "edges": _f32(f.edge[:, layout.EDGE["centroid"]]),
            "vertices": _f32(f.vertex[:, layout.VERTEX["point"]]),
        },
        code={"faces": _i64(part.features.surfaces.code), "edges": _i64(part.features.edges.curves.code)},
        loop_face=_i64(g.loop_face),
        coedge_loop=_i64(g.coedge_loop),
        coedge_edge=_i64(g.coedge_edge),
        edge_vertices=_i64(g.edge_vertices).reshape(-1, 2),
        face_adjacency=_i64(g.face_adjacency[:, :2]).reshape(-1, 2),
    )


def pair_frame(original: Part, updated: Part) -> Frame:
    """The pair's common frame: the union of both parts' boxes."""
    return Frame.of_boxes(original.features.bbox(), updated.features.bbox())


def pair_arrays(original: Part, updated: Part) -> PairArrays:
    """Both parts' inputs in their common frame."""
    frame = pair_frame(original, updated)
    return PairArrays(part_arrays(original, frame), part_arrays(updated, frame))


__all__ = ["KINDS", "TYPES", "PairArrays", "PartArrays", "pair_arrays", "pair_frame", "part_arrays", "soft"]
