"""Tessellation for display: faces as triangle meshes, edges as polylines, vertices as points,
each tagged with its entity index (the order of :class:`~brepmatch.kernel.topology.ShapeIndex`).

Meshing writes triangulations into the shape's faces; it runs on a copy so a loaded part is
never altered. Units are the part's (mm).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve
from OCP.BRepBuilderAPI import BRepBuilderAPI_Copy
from OCP.BRepMesh import BRepMesh_IncrementalMesh
from OCP.GCPnts import GCPnts_TangentialDeflection
from OCP.TopAbs import TopAbs_REVERSED
from OCP.TopLoc import TopLoc_Location

from brepmatch.kernel.topology import entity_lists

if TYPE_CHECKING:
    from OCP.TopoDS import TopoDS_Shape


@dataclass
class Mesh:
    """Triangles (float32 positions, int32 triangle corners) grouped by face; polylines by edge."""

    positions: np.ndarray  # (P, 3) float32
    triangles: np.ndarray  # (T, 3) int32, indices into positions, outward winding
    triangle_face: np.ndarray  # (T,) int32 face index of each triangle
    edge_points: np.ndarray  # (Q, 3) float32
    edge_offsets: np.ndarray  # (E + 1,) int32: edge e is edge_points[off[e]:off[e+1]]
    vertices: np.ndarray  # (V, 3) float32


def _rotation(loc: TopLoc_Location) -> np.ndarray:
    t = loc.Transformation()
    return np.array([[t.Value(r, c) for c in (1, 2, 3)] for r in (1, 2, 3)])


def _translation(loc: TopLoc_Location) -> np.ndarray:
    return np.array(loc.Transformation().TranslationPart().Coord())


def tessellate(shape: TopoDS_Shape, size: float, quality: float = 1.0, angle: float = 0.3) -> Mesh:
    """Mesh ``shape`` with a linear deflection of ``size / 1000 / quality`` (``size``: the part's
    diagonal, mm) and an angular deflection of ``angle`` (radians). Faces the mesher cannot
    handle get no triangles."""
    work = BRepBuilderAPI_Copy(shape, True, False).Shape()
    lin = max(size, 1e-6) / 1000.0 / max(quality, 1e-3)
    BRepMesh_IncrementalMesh(work, lin, False, angle, True)
    faces, edges, vertices = entity_lists(work)
    pos, tris, owner = [], [], []
    base = 0
    for i, face in enumerate(faces):
        loc = TopLoc_Location()
        tri = BRep_Tool.Triangulation_s(face, loc)
        if tri is None:
            continue
        n = tri.NbNodes()
        pts = np.array([tri.Node(k).Coord() for k in range(1, n + 1)], dtype=float).reshape(-1, 3)
        if not loc.IsIdentity():
            pts = pts @ _rotation(loc).T + _translation(loc)
        t = np.array([tri.Triangle(k).Get() for k in range(1, tri.NbTriangles() + 1)], dtype=np.int64)
        t = t.reshape(-1, 3) - 1
        if face.Orientation() == TopAbs_REVERSED:
            t = t[:, ::-1]
        pos.append(pts)
        tris.append(t + base)
        owner.append(np.full(t.shape[0], i))
        base += n
    epts, offs = [], [0]
    for edge in edges:
        pts = np.zeros((0, 3))
        if not BRep_Tool.Degenerated_s(edge):
            try:
                curve = BRepAdaptor_Curve(edge)
                d = GCPnts_TangentialDeflection(curve, angle, lin, 2)
                pts = np.array([d.Value(k).Coord() for k in range(1, d.NbPoints() + 1)], dtype=float)
            except Exception:  # noqa: BLE001 - an edge without a 3D curve is drawn as nothing
                pts = np.zeros((0, 3))
        epts.append(pts.reshape(-1, 3))
        offs.append(offs[-1] + len(epts[-1]))
    verts = np.array([BRep_Tool.Pnt_s(v).Coord() for v in vertices], dtype=float).reshape(-1, 3)
    cat = lambda xs, w: np.concatenate(xs) if xs else np.zeros((0, w))  # noqa: E731
    return Mesh(
        positions=cat(pos, 3).astype(np.float32),
        triangles=cat(tris, 3).astype(np.int32),
        triangle_face=(np.concatenate(owner) if owner else np.zeros(0)).astype(np.int32),
        edge_points=cat(epts, 3).astype(np.float32),
        edge_offsets=np.asarray(offs, dtype=np.int32),
        vertices=verts.astype(np.float32),
    )
