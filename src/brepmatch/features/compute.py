"""Compute the entity graph and every feature of a part from the kernel pass's arrays.

The kernel is read in one pass (:mod:`brepmatch.kernel.sampling`): ``describe``, then
:func:`plan` here says what else only the kernel can give, ``sample`` reads it, and
:func:`compute` makes the graph and features from the arrays in numpy alone."""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import TypeVar

import numpy as np

from brepmatch.features import faces as ff
from brepmatch.features import layout, surfaces
from brepmatch.features.convexity import edge_convexity, normal_requests
from brepmatch.features.edges import (
    EDGE_SAMPLES,
    EdgeGeometry,
    edge_boxes,
    edge_geometry,
    edge_matrix,
    kernel_sampled,
    mid_params,
)
from brepmatch.features.frame import Frame
from brepmatch.features.loops import loop_matrix, vertex_matrix
from brepmatch.kernel.samples import CurveData, Description, RawTopology, SamplePlan, Samples, SurfaceData
from brepmatch.loading.graph import EntityGraph, SubGraph, raw_graph


@dataclass
class Features:
    """Per-entity features of one part in the file's units (mm), laid out as in
    :mod:`brepmatch.features.layout`. ``ref`` is the point canonical parameters refer to (the
    part's box centre unless re-referenced by :meth:`in_frame`)."""

    face: np.ndarray  # (F, FACE.width)
    edge: np.ndarray  # (E, EDGE.width)
    loop: np.ndarray  # (L, LOOP.width)
    vertex: np.ndarray  # (V, VERTEX.width)
    face_grid: np.ndarray  # (F, G, G, 7) float32: x, y, z, nx, ny, nz, inside
    edge_samples: np.ndarray  # (E, S, 6): x, y, z, tx, ty, tz, equal arc-length steps
    surfaces: SurfaceData
    edges: EdgeGeometry
    ref: np.ndarray  # (3,)

    def bbox(self) -> np.ndarray:
        """(6,) box of the whole part (union of its face boxes; vertices if it has no face)."""
        if len(self.face):
            b = self.face[:, layout.FACE["bbox"]]
        elif len(self.vertex):
            p = self.vertex[:, layout.VERTEX["point"]]
            b = np.concatenate([p, p], axis=1)
        else:
            return np.zeros(6)
        return np.r_[b[:, :3].min(axis=0), b[:, 3:].max(axis=0)]

    def in_frame(self, frame: Frame) -> Features:
        """These features in a pair's common frame, canonical points re-referenced to its centre."""
        s, c = self.surfaces, self.edges.curves
        face = self.face.copy()
        canon = surfaces.canonical_surface_params(s.code, s.frame, s.radii, s.angle, frame.centre)
        face[:, layout.FACE["origin"]] = canon[:, 3:6]
        edge = self.edge.copy()
        canon = surfaces.canonical_curve_params(c.code, c.frame, c.radii, frame.centre)
        edge[:, layout.EDGE["origin"]] = canon[:, 3:6]
        samples = self.edge_samples.copy()
        samples[..., :3] = frame.points(samples[..., :3])
        return replace(
            self,
            face=frame.matrix(face, layout.FACE),
            edge=frame.matrix(edge, layout.EDGE),
            loop=frame.matrix(self.loop, layout.LOOP),
            vertex=frame.matrix(self.vertex, layout.VERTEX),
            face_grid=frame.grid(self.face_grid),
            edge_samples=samples,
            ref=frame.centre,
        )


def plan(desc: Description, raw: RawTopology) -> SamplePlan:
    """What the kernel pass must read besides the descriptors (see :mod:`brepmatch.kernel.sampling`):
    free-form edges' arc-length samples, free-form faces' normals along two-face edges, curved
    faces' parameter-space boundaries and free-form faces on the UV grid. Pure numpy."""
    curves, surf, degenerate = desc.curves, desc.surfaces, raw.edge_degenerate
    coedge_face = _coedge_face(raw)
    nf, nc, ne = normal_requests(surf, coedge_face, raw.coedge_edge, degenerate, len(degenerate))
    pf, pc = ff.pcurve_requests(surf, coedge_face)
    grid = ff.kernel_grid_faces(surf)
    return SamplePlan(
        edges=kernel_sampled(curves, degenerate),
        edge_count=EDGE_SAMPLES,
        normal_faces=nf,
        normal_coedges=nc,
        normal_edges=ne,
        normal_params=mid_params(curves, degenerate)[ne],
        pcurve_faces=pf,
        pcurve_coedges=pc,
        pcurve_count=ff.PCURVE_SAMPLES,
        grid_faces=grid,
        grid_uv=ff.grid_uv(surf)[grid],
    )


def _coedge_face(raw: RawTopology) -> np.ndarray:
    return raw.loop_face[raw.coedge_loop] if len(raw.coedge_loop) else np.zeros(0, np.int64)


def compute(
    desc: Description, samples: Samples, raw: RawTopology, kernel_boxes: ff.KernelBoxes
) -> tuple[EntityGraph, Features]:
    """The entity graph (with convexity) and all feature matrices from the kernel pass's
    arrays (``samples`` answering :func:`plan`); pure numpy. Recognised faces' frames in
    ``desc.surfaces`` are turned in place to agree with the written surfaces' normals."""
    surf, vxyz = desc.surfaces, desc.vertex_xyz
    ff.orient_recognised(surf)
    geo = edge_geometry(desc.curves, raw.edge_degenerate, vxyz, raw.edge_vertices, samples)
    convexity = edge_convexity(
        surf,
        raw.face_reversed,
        _coedge_face(raw),
        raw.coedge_edge,
        raw.coedge_reversed,
        geo.mid,
        geo.tangents[:, geo.points.shape[1] // 2],
        raw.edge_degenerate,
        samples.normals,
    )
    graph = raw_graph(raw, len(vxyz), convexity)
    straight = (geo.curves.code == surfaces.LINE) | raw.edge_degenerate
    grid = ff.uv_grid(surf, raw.face_reversed, graph.coedge_face, graph.coedge_edge, geo.points, straight, samples)
    return graph, assemble(graph, surf, geo, grid, vxyz, kernel_boxes)


def assemble(
    graph: EntityGraph,
    surf: SurfaceData,
    geo: EdgeGeometry,
    grid: np.ndarray,
    vxyz: np.ndarray,
    kernel_boxes: ff.KernelBoxes,
) -> Features:
    """The feature matrices from what was read of the geometry (``kernel_boxes`` asked only
    for a face whose samples give no box)."""
    bbox = ff.face_bbox(surf, graph.face_edges(), geo.bbox, grid, kernel_boxes)
    part_box = np.r_[bbox[:, :3].min(axis=0), bbox[:, 3:].max(axis=0)] if len(bbox) else np.zeros(6)
    if len(bbox) == 0 and len(vxyz):
        part_box = np.r_[vxyz.min(axis=0), vxyz.max(axis=0)]
    ref = (part_box[:3] + part_box[3:]) / 2.0
    length = geo.curves.length
    perimeter = np.bincount(graph.coedge_face, weights=length[graph.coedge_edge], minlength=graph.n_faces)
    n_loops = np.bincount(graph.loop_face, minlength=graph.n_faces)
    n_co = np.bincount(graph.coedge_face, minlength=graph.n_faces)
    return Features(
        face=ff.face_matrix(surf, graph.face_reversed, bbox, perimeter, n_loops, n_co, ref),
        edge=edge_matrix(geo, graph.edge_convexity, graph.edge_degenerate, graph.edge_seam, graph.edge_vertices, ref),
        loop=loop_matrix(graph.loop_outer, graph.coedge_loop, graph.coedge_edge, length, geo.curves.centroid, geo.bbox),
        vertex=vertex_matrix(vxyz, graph.vertex_degree()),
        face_grid=grid,
        edge_samples=np.concatenate([geo.points, geo.tangents], axis=-1),
        surfaces=surf,
        edges=geo,
        ref=ref,
    )


def moved_features(f: Features, graph: EntityGraph, kernel_boxes: ff.KernelBoxes, matrix: np.ndarray) -> Features:
    """The features of the part moved rigidly by ``matrix`` (4×4 row-major, mm), in numpy: what
    :func:`compute` gives for the moved shape (``kernel_boxes``: of its kernel faces), without
    reading the kernel again. Sizes, parameters and types are kept; points, directions, frames and second
    moments turn; boxes are taken again from the turned samples."""
    r, t = matrix[:3, :3], matrix[:3, 3]
    pt = lambda p: np.asarray(p) @ r.T + t  # noqa: E731
    dr = lambda d: np.asarray(d) @ r.T  # noqa: E731

    def frames(fr: np.ndarray) -> np.ndarray:
        return np.concatenate([pt(fr[:, :1]), dr(fr[:, 1:])], axis=1)

    s, c, g = f.surfaces, f.edges.curves, f.edges
    surf = replace(
        s,
        frame=frames(s.frame),
        centroid=pt(s.centroid),
        inertia=r @ s.inertia @ r.T,
        probe=np.stack([pt(s.probe[:, 0]), dr(s.probe[:, 1])], axis=1),
    )
    curves = replace(c, frame=frames(c.frame), centroid=pt(c.centroid))
    points = pt(g.points)
    geo = replace(
        g, curves=curves, points=points, tangents=dr(g.tangents), bbox=edge_boxes(curves, points, graph.edge_degenerate)
    )
    grid = f.face_grid.copy()
    grid[..., :3] = pt(grid[..., :3].astype(float))
    grid[..., 3:6] = dr(grid[..., 3:6].astype(float))
    return assemble(graph, surf, geo, grid, pt(f.vertex[:, layout.VERTEX["point"]]), kernel_boxes)


_Rows = TypeVar("_Rows", SurfaceData, CurveData)


def _rows(data: _Rows, keep: np.ndarray) -> _Rows:
    """The rows ``keep`` of every per-entity array of ``data``."""
    return replace(data, **{f.name: getattr(data, f.name)[keep] for f in fields(data)})


def sub_features(f: Features, sub: SubGraph, kernel_boxes: ff.KernelBoxes) -> Features:
    """The features of part of a part (``sub``, :func:`~brepmatch.loading.graph.sub_graph`),
    from the whole part's in numpy: what :func:`compute` gives for those entities read alone
    (``kernel_boxes``: of the kept kernel faces), the reference point that of the kept faces'
    box. Free-form geometry stays recognised as it was in the whole part."""
    g = f.edges
    geo = replace(
        g,
        curves=_rows(g.curves, sub.edges),
        points=g.points[sub.edges],
        tangents=g.tangents[sub.edges],
        params=g.params[sub.edges],
        bbox=g.bbox[sub.edges],
    )
    vxyz = f.vertex[sub.vertices][:, layout.VERTEX["point"]]
    return assemble(sub.graph, _rows(f.surfaces, sub.faces), geo, f.face_grid[sub.faces], vxyz, kernel_boxes)


def _joined(items: list[_Rows]) -> _Rows:
    """Rows of several per-entity data, one after another."""
    first = items[0]
    return replace(first, **{f.name: np.concatenate([getattr(x, f.name) for x in items]) for f in fields(first)})


def joined_features(pieces: list[Features], graph: EntityGraph, kernel_boxes: ff.KernelBoxes) -> Features:
    """The features of a part from those of its pieces (disjoint, each read alone, whose
    entities follow one another in the part's order; ``graph``: the part's, with the pieces'
    convexity): what :func:`compute` gives for the whole part, its reference point the whole's."""
    geo = [p.edges for p in pieces]
    edges = replace(
        geo[0],
        curves=_joined([g.curves for g in geo]),
        **{k: np.concatenate([getattr(g, k) for g in geo]) for k in ("points", "tangents", "params", "bbox")},
    )
    vxyz = np.concatenate([p.vertex[:, layout.VERTEX["point"]] for p in pieces])
    grid = np.concatenate([p.face_grid for p in pieces])
    return assemble(graph, _joined([p.surfaces for p in pieces]), edges, grid, vxyz, kernel_boxes)
