"""Walk a shape's topology once and hand back plain arrays (the only OCCT objects kept are the
sub-shape handles in :class:`ShapeIndex`, for later kernel calls by index).

Index order (SPEC, "Entities and their indices"):

* faces, edges, vertices: the order of ``TopExp::MapShapes`` over the whole shape, one entry per
  distinct sub-shape (orientation ignored); this is what ``brepmatch inspect`` lists;
* loops: faces in index order, then the face's wires in ``TopoDS_Iterator`` order;
* coedges: loops in index order, then the wire's edges in ``BRepTools_WireExplorer`` order
  (connected order; the iterator's order where the explorer cannot walk the wire).

An edge's own direction is its curve's natural parameter direction; its ``start`` vertex is the
one at the first parameter. A coedge is ``reversed`` when it runs against that direction.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepTools import BRepTools, BRepTools_WireExplorer
from OCP.collections import IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher as ShapeMap
from OCP.TopAbs import (
    TopAbs_EDGE,
    TopAbs_FACE,
    TopAbs_FORWARD,
    TopAbs_REVERSED,
    TopAbs_SHELL,
    TopAbs_SOLID,
    TopAbs_VERTEX,
)
from OCP.TopExp import TopExp
from OCP.TopoDS import TopoDS, TopoDS_Face, TopoDS_Iterator, TopoDS_Shape, TopoDS_Vertex

from brepmatch.kernel.samples import RawTopology

if TYPE_CHECKING:
    from OCP.TopoDS import TopoDS_Wire


@dataclass
class ShapeIndex:
    """The kernel handles of a shape's entities, in index order (see module docstring)."""

    shape: TopoDS_Shape
    faces: list[Any] = field(default_factory=list)
    edges: list[Any] = field(default_factory=list)
    vertices: list[Any] = field(default_factory=list)
    loops: list[Any] = field(default_factory=list)  # TopoDS_Wire, oriented as used in its face
    coedges: list[Any] = field(default_factory=list)  # TopoDS_Edge, oriented as used in its loop
    solids: int = 0
    shells: int = 0


def _map(shape: TopoDS_Shape, kind: Any) -> ShapeMap:
    m = ShapeMap()
    TopExp.MapShapes_s(shape, kind, m)
    return m


def _edges_in_order(wire: TopoDS_Wire, face: TopoDS_Face) -> list[Any]:
    """The wire's edges as oriented uses, in connected order where the kernel can walk it."""
    listed = []
    it = TopoDS_Iterator(wire)
    while it.More():
        listed.append(TopoDS.Edge(it.Value()))
        it.Next()
    walked = []
    explorer = BRepTools_WireExplorer(TopoDS.Wire(wire), face)
    while explorer.More():
        walked.append(explorer.Current())
        explorer.Next()
    return walked if len(walked) == len(listed) else listed


class EntityLists(NamedTuple):
    """A shape's faces, edges and vertices (kernel handles) in index order."""

    faces: list[Any]
    edges: list[Any]
    vertices: list[Any]


def entity_lists(shape: TopoDS_Shape) -> EntityLists:
    """Faces, edges and vertices of ``shape`` in index order (the order every part uses)."""
    return _lists(_map(shape, TopAbs_FACE), _map(shape, TopAbs_EDGE), _map(shape, TopAbs_VERTEX))


def entity_counts(shape: TopoDS_Shape) -> tuple[int, int, int]:
    """How many faces, edges and vertices ``shape`` holds (each once, as :func:`entity_lists`)."""
    return _map(shape, TopAbs_FACE).Extent(), _map(shape, TopAbs_EDGE).Extent(), _map(shape, TopAbs_VERTEX).Extent()


def _lists(fmap: Any, emap: Any, vmap: Any) -> EntityLists:
    return EntityLists(
        [TopoDS.Face(fmap.FindKey(i)) for i in range(1, fmap.Extent() + 1)],
        [TopoDS.Edge(emap.FindKey(i)) for i in range(1, emap.Extent() + 1)],
        [TopoDS.Vertex(vmap.FindKey(i)) for i in range(1, vmap.Extent() + 1)],
    )


def extract(shape: TopoDS_Shape) -> tuple[ShapeIndex, RawTopology]:
    """Index the shape's entities and read every incidence relation into arrays."""
    fmap, emap, vmap = _map(shape, TopAbs_FACE), _map(shape, TopAbs_EDGE), _map(shape, TopAbs_VERTEX)
    smap = _map(shape, TopAbs_SOLID)
    index = ShapeIndex(shape=shape, solids=smap.Extent(), shells=_map(shape, TopAbs_SHELL).Extent())
    index.faces, index.edges, index.vertices = _lists(fmap, emap, vmap)

    face_solid = np.full(len(index.faces), -1, dtype=np.int64)
    for s in range(smap.Extent(), 0, -1):  # first solid wins
        sub = _map(smap.FindKey(s), TopAbs_FACE)
        for k in range(1, sub.Extent() + 1):
            face_solid[fmap.FindIndex(sub.FindKey(k)) - 1] = s - 1

    face_reversed = np.array([f.Orientation() == TopAbs_REVERSED for f in index.faces], dtype=bool)
    loop_face, loop_outer = [], []
    co_loop, co_edge, co_rev = [], [], []
    for fi, face in enumerate(index.faces):
        outer = BRepTools.OuterWire_s(face)
        it = TopoDS_Iterator(face)
        while it.More():
            wire = it.Value()
            it.Next()
            if wire.ShapeType().name != "TopAbs_WIRE":
                continue
            li = len(index.loops)
            index.loops.append(wire)
            loop_face.append(fi)
            loop_outer.append(bool(not outer.IsNull() and wire.IsSame(outer)))
            for e in _edges_in_order(wire, face):
                index.coedges.append(e)
                co_loop.append(li)
                co_edge.append(emap.FindIndex(e) - 1)
                co_rev.append(e.Orientation() == TopAbs_REVERSED)

    edge_vertices = np.full((len(index.edges), 2), -1, dtype=np.int64)
    degenerate = np.zeros(len(index.edges), dtype=bool)
    for ei, e in enumerate(index.edges):
        fwd = TopoDS.Edge(e.Oriented(TopAbs_FORWARD))
        v1, v2 = TopoDS_Vertex(), TopoDS_Vertex()
        TopExp.Vertices_s(fwd, v1, v2)
        edge_vertices[ei, 0] = vmap.FindIndex(v1) - 1 if not v1.IsNull() else -1
        edge_vertices[ei, 1] = vmap.FindIndex(v2) - 1 if not v2.IsNull() else -1
        degenerate[ei] = BRep_Tool.Degenerated_s(e)

    raw = RawTopology(
        face_reversed=face_reversed,
        loop_face=np.asarray(loop_face, dtype=np.int64),
        loop_outer=np.asarray(loop_outer, dtype=bool),
        coedge_loop=np.asarray(co_loop, dtype=np.int64),
        coedge_edge=np.asarray(co_edge, dtype=np.int64),
        coedge_reversed=np.asarray(co_rev, dtype=bool),
        edge_vertices=edge_vertices,
        edge_degenerate=degenerate,
        face_solid=face_solid,
    )
    return index, raw


def entity_positions(shape: TopoDS_Shape, subshapes: dict[Any, Any]) -> dict[Any, Any]:
    """For ``{key: sub-shape}``, the sub-shape's entity index in ``shape`` (key absent if none).

    Sub-shapes are found by identity (orientation ignored); one that is not a face, edge or
    vertex of ``shape`` (replaced or split by a repair) is left out.
    """
    maps = {
        TopAbs_FACE: _map(shape, TopAbs_FACE),
        TopAbs_EDGE: _map(shape, TopAbs_EDGE),
        TopAbs_VERTEX: _map(shape, TopAbs_VERTEX),
    }
    out = {}
    for key, s in subshapes.items():
        m = maps.get(s.ShapeType())
        if m is not None:
            i = m.FindIndex(s)
            if i > 0:
                out[key] = i - 1
    return out


def face_edge_shapes(face: TopoDS_Face) -> list[Any]:
    """The edges of one face (each once)."""
    m = _map(face, TopAbs_EDGE)
    return [m.FindKey(i) for i in range(1, m.Extent() + 1)]


def positions_in(entities: list[Any]) -> Any:
    """A function giving, for sub-shapes, their positions in ``entities`` (identity, any orientation)."""
    m = ShapeMap()
    for e in entities:
        m.Add(e)

    def find(shapes: list[Any]) -> list[int]:
        return [i - 1 for i in (m.FindIndex(s) for s in shapes) if i > 0]

    return find


def sub_index(index: ShapeIndex, shape: TopoDS_Shape, picks: dict[str, np.ndarray]) -> ShapeIndex:
    """The index of ``shape``, a part of ``index.shape``, from the whole index without walking
    the topology again: ``picks`` gives, per list (``faces``, ``edges``, ``vertices``, ``loops``,
    ``coedges``), the whole-index positions of the entities ``shape`` holds, in their order."""
    sub = ShapeIndex(shape=shape, solids=_map(shape, TopAbs_SOLID).Extent(), shells=_map(shape, TopAbs_SHELL).Extent())
    for name, at in picks.items():
        whole = getattr(index, name)
        setattr(sub, name, [whole[i] for i in at.tolist()])
    return sub
