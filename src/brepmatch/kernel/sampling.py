"""The kernel pass over a part: everything the features need, read in two calls.

``describe`` reads what each entity is; the features then plan, in numpy, which points only
the kernel can give (:class:`~brepmatch.kernel.samples.SamplePlan`), and ``sample`` reads them
all at once. Nothing else asks the kernel while features are computed, except ``tight_boxes``
for a face whose samples give no box at all (none in the corpus: a face without edges).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from brepmatch.kernel import geometry as kg
from brepmatch.kernel.samples import CurveData, Description, RawTopology, SamplePlan, Samples
from brepmatch.kernel.topology import ShapeIndex

#: free-form faces and edges within this share of the part's size (vertex box diagonal) of a
#: plane, cylinder, cone, sphere, line, circle or ellipse are described as that analytic
#: geometry: the default exact-match distance, so "the same surface" means the same to both
RECOGNITION_FRACTION = 1e-5


def recognition_tolerance(vertex_xyz: np.ndarray) -> float:
    """The recognition tolerance in mm for a part with these vertices (at least 1e-7 mm)."""
    diag = float(np.linalg.norm(np.ptp(vertex_xyz, axis=0))) if len(vertex_xyz) else 0.0
    return max(RECOGNITION_FRACTION * diag, 1e-7)


def body_tolerances(vertex_xyz: np.ndarray, raw: RawTopology) -> tuple[np.ndarray, np.ndarray] | None:
    """Per face and per edge, the recognition tolerance of the body holding it (each solid, and
    the faces outside every solid together), so that a body is described in a file of several
    as it is in a file of its own; None for a part of one body (one tolerance for all)."""
    n_solids = int(raw.face_solid.max()) + 1 if len(raw.face_solid) else 0
    face_body = np.where(raw.face_solid >= 0, raw.face_solid, n_solids)
    if len(np.unique(face_body)) < 2:
        return None
    edge_body = np.full(len(raw.edge_vertices), n_solids + 1, dtype=np.int64)
    np.minimum.at(edge_body, raw.coedge_edge, face_body[raw.loop_face[raw.coedge_loop]])
    vertex_body = np.full(len(vertex_xyz), n_solids + 1, dtype=np.int64)
    for side in (0, 1):
        ok = raw.edge_vertices[:, side] >= 0
        np.minimum.at(vertex_body, raw.edge_vertices[ok, side], edge_body[ok])
    tol = np.full(n_solids + 2, recognition_tolerance(vertex_xyz))  # edges on no face: the whole's
    for b in np.unique(face_body):
        tol[b] = recognition_tolerance(vertex_xyz[vertex_body == b])
    return tol[face_body], tol[edge_body]


def describe(index: ShapeIndex, raw: RawTopology) -> Description:
    """Vertex points, curve and surface descriptors and mass properties of every entity,
    free-form geometry recognised as analytic within :func:`recognition_tolerance` of its
    body (:func:`body_tolerances`)."""
    vxyz = kg.vertex_points(index.vertices)
    tol = recognition_tolerance(vxyz)
    per_body = body_tolerances(vxyz, raw)
    face_tol, edge_tol = per_body if per_body is not None else (tol, tol)
    curves = kg.curve_data(index.edges, raw.edge_degenerate, edge_tol)
    return Description(vxyz, curves, kg.surface_data(index.faces, face_tol), tol)


def _normals(index: ShapeIndex, plan: SamplePlan, mid: dict[int, float]) -> np.ndarray:
    out = np.zeros((len(plan.normal_faces), 3))
    for row, (f, c, e, t) in enumerate(
        zip(plan.normal_faces, plan.normal_coedges, plan.normal_edges, plan.normal_params)
    ):
        param = mid[int(e)] if np.isnan(t) else float(t)
        try:
            out[row] = kg.pcurve_point_and_normal(index.coedges[c], index.faces[f], param)[1]
        except Exception:  # noqa: BLE001 - no pcurve: the normal stays undefined (0)
            out[row] = 0.0
    return out


def sample(index: ShapeIndex, curves: CurveData, plan: SamplePlan) -> Samples:
    """Read what ``plan`` asks for, in one pass: edges first (their middle samples' parameters
    place the boundary normals), then normals, parameter-space boundaries and UV grids."""
    pts, tan, prm = kg.sample_curves(index.edges, plan.edges, curves.trange, plan.edge_count)
    mid = {int(e): float(prm[row, plan.edge_count // 2]) for row, e in enumerate(plan.edges)}
    pcurves = [
        kg.pcurve_samples(index.coedges[c], index.faces[f], plan.pcurve_count)
        for f, c in zip(plan.pcurve_faces, plan.pcurve_coedges)
    ]
    grid_pts, grid_nrm = np.zeros((0, 0, 3)), np.zeros((0, 0, 3))
    if len(plan.grid_faces):
        grid_pts, grid_nrm = kg.evaluate_faces(index.faces, plan.grid_faces, plan.grid_uv)
    return Samples(pts, tan, prm, _normals(index, plan, mid), pcurves, grid_pts, grid_nrm)


def tight_boxes(faces: list[Any], which: np.ndarray) -> np.ndarray:
    """(k, 6) the kernel's optimal boxes of the faces ``which`` (NaN where it has none)."""
    return np.array([kg.tight_bbox(faces[f]) for f in which], dtype=float).reshape(len(which), 6)
