"""The bodies of a part: which of its faces, edges and vertices each solid (or the sheet faces
outside every solid) holds, with the name, instance path and placement the file gives it.

Entity indices stay those of the whole part (the ``TopExp`` order of the whole shape): a body
lists the indices it holds, so every index means what it means without bodies.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from brepmatch.loading.graph import EntityGraph
from brepmatch.vocabulary import KINDS, Kind


@dataclass(frozen=True)
class Body:
    """One body: ``name`` (the product's, or ``solid N``), ``instance`` (instance names from the
    top of the file's product tree; empty without one), ``placement`` (4×4 row-major, mm: where
    the file puts the part; the identity without a product tree), ``solid`` (its index in the
    part's solids; -1 for the faces outside every solid), and the sorted indices of the faces,
    edges and vertices it holds (disjoint from every other body's)."""

    name: str
    instance: tuple[str, ...]
    placement: np.ndarray
    solid: int
    faces: np.ndarray
    edges: np.ndarray
    vertices: np.ndarray

    def of(self, kind: Kind) -> np.ndarray:
        """The indices of one entity type."""
        return {"faces": self.faces, "edges": self.edges, "vertices": self.vertices}[kind]

    @property
    def label(self) -> str:
        """How a person names it: the instance path where the file has one, else the name."""
        return "/".join(self.instance) if self.instance else self.name

    def describe(self) -> dict[str, Any]:
        """``inspect --json``'s entry: names, placement and entity counts."""
        return {
            "name": self.name,
            "instance": list(self.instance),
            "placement": [round(float(x), 9) for x in self.placement.reshape(-1)],
            "solid": self.solid,
            "counts": {k: int(len(self.of(k))) for k in KINDS},
        }


#: one body as the reader saw it: (name, instance path, placement, solid index)
Record = tuple[str, tuple[str, ...], np.ndarray, int]


def bodies_of(graph: EntityGraph, records: list[Record]) -> list[Body]:
    """The bodies of a part from its graph and the reader's records (one per solid, in solid
    order). Edges and vertices belong to the body of the first face that uses them; faces
    outside every solid (a sheet), and edges and vertices on no face, form one more body,
    ``sheet``."""
    n_solids = len(records)
    face_body = np.where(graph.face_solid >= 0, graph.face_solid, n_solids)
    fe = graph.face_edges()  # (k, 2) face, edge incidences
    edge_body = np.full(graph.n_edges, n_solids + 1, dtype=np.int64)
    if len(fe):
        np.minimum.at(edge_body, fe[:, 1], face_body[fe[:, 0]])
    vertex_body = np.full(graph.n_vertices, n_solids + 1, dtype=np.int64)
    ev = graph.edge_vertices
    for side in (0, 1):
        ok = ev[:, side] >= 0
        np.minimum.at(vertex_body, ev[ok, side], edge_body[ok])
    edge_body[edge_body > n_solids] = n_solids  # edges and vertices on no face: the sheet's too
    vertex_body[vertex_body > n_solids] = n_solids
    out = []
    sheet: Record = ("sheet", (), np.eye(4), -1)
    for b, (name, instance, placement, solid) in enumerate([*records, sheet]):
        faces, edges, vertices = (np.flatnonzero(x == b) for x in (face_body, edge_body, vertex_body))
        if solid < 0 and not (len(faces) or len(edges) or len(vertices)):
            continue
        placement = np.asarray(placement, dtype=float).reshape(4, 4)
        out.append(Body(name, tuple(instance), placement, int(solid), faces, edges, vertices))
    return out


def solid_records(n_solids: int) -> list[Record]:
    """The records of a part whose file says nothing of its bodies: ``solid N``, unmoved."""
    return [(f"solid {i + 1}", (), np.eye(4), i) for i in range(n_solids)]
