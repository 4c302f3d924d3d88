"""Geometry read from the kernel into arrays: surface and curve descriptors, mass properties,
bounding boxes, parameter-space boundaries, and point evaluation for free-form geometry.

Analytic geometry is handed over as descriptors (a frame and radii) so that everything else can
be computed in numpy (:mod:`brepmatch.features.surfaces`); only free-form surfaces and curves
need per-point kernel calls, which are here. Lengths in mm, angles in radians.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from OCP.Bnd import Bnd_Box
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Curve2d, BRepAdaptor_Surface
from OCP.BRepAlgoAPI import BRepAlgoAPI_Common
from OCP.BRepBndLib import BRepBndLib
from OCP.BRepClass import BRepClass_FaceClassifier
from OCP.BRepGProp import BRepGProp
from OCP.BRepTools import BRepTools
from OCP.GCPnts import GCPnts_UniformAbscissa
from OCP.GeomAbs import GeomAbs_CurveType, GeomAbs_SurfaceType
from OCP.gp import (
    gp_Circ,
    gp_Cone,
    gp_Cylinder,
    gp_Dir,
    gp_Elips,
    gp_Lin,
    gp_Pln,
    gp_Pnt,
    gp_Pnt2d,
    gp_Sphere,
    gp_Vec,
    gp_Vec2d,
)
from OCP.GProp import GProp_GProps
from OCP.ShapeAnalysis import ShapeAnalysis_CanonicalRecognition, ShapeAnalysis_Surface
from OCP.TopAbs import TopAbs_IN, TopAbs_ON
from OCP.TopExp import TopExp

from brepmatch.kernel.ops import built_boolean
from brepmatch.kernel.samples import CurveData, SurfaceData

if TYPE_CHECKING:
    from OCP.TopoDS import TopoDS_Edge, TopoDS_Face, TopoDS_Shape

#: Surface names (SPEC order); the integer code of a surface type is its position here.
SURFACE_TYPES = (
    "plane",
    "cylinder",
    "cone",
    "sphere",
    "torus",
    "bspline",
    "bezier",
    "revolution",
    "extrusion",
    "offset",
    "other",
)
#: Curve names (SPEC order); the integer code of a curve type is its position here.
CURVE_TYPES = ("line", "circle", "ellipse", "hyperbola", "parabola", "bspline", "bezier", "offset", "other")

_ST = GeomAbs_SurfaceType
_SURFACE_CODE = {
    _ST.GeomAbs_Plane: 0,
    _ST.GeomAbs_Cylinder: 1,
    _ST.GeomAbs_Cone: 2,
    _ST.GeomAbs_Sphere: 3,
    _ST.GeomAbs_Torus: 4,
    _ST.GeomAbs_BSplineSurface: 5,
    _ST.GeomAbs_BezierSurface: 6,
    _ST.GeomAbs_SurfaceOfRevolution: 7,
    _ST.GeomAbs_SurfaceOfExtrusion: 8,
    _ST.GeomAbs_OffsetSurface: 9,
    _ST.GeomAbs_OtherSurface: 10,
}
_CT = GeomAbs_CurveType
_CURVE_CODE = {
    _CT.GeomAbs_Line: 0,
    _CT.GeomAbs_Circle: 1,
    _CT.GeomAbs_Ellipse: 2,
    _CT.GeomAbs_Hyperbola: 3,
    _CT.GeomAbs_Parabola: 4,
    _CT.GeomAbs_BSplineCurve: 5,
    _CT.GeomAbs_BezierCurve: 6,
    _CT.GeomAbs_OffsetCurve: 7,
    _CT.GeomAbs_OtherCurve: 8,
}


def _xyz(p: gp_Pnt | gp_Vec | gp_Dir) -> tuple[float, float, float]:
    return p.Coord()


def _frame(ax: Any) -> list[tuple[float, float, float]]:
    return [_xyz(ax.Location()), _xyz(ax.XDirection()), _xyz(ax.YDirection()), _xyz(ax.Direction())]


def _analytic_surface(a: TopoDS_Shape, c: int) -> tuple[list[Any], tuple[float, float], float]:
    """(frame rows, radii, cone angle) of an analytic adaptor or gp surface of code ``c``."""
    s = {0: a.Plane, 1: a.Cylinder, 2: a.Cone, 3: a.Sphere, 4: a.Torus}[c]() if hasattr(a, "GetType") else a
    if c == 0:
        return _frame(s.Position()), (0.0, 0.0), 0.0
    if c == 2:
        return _frame(s.Position()), (s.RefRadius(), 0.0), s.SemiAngle()
    if c == 4:
        return _frame(s.Position()), (s.MajorRadius(), s.MinorRadius()), 0.0
    return _frame(s.Position()), (s.Radius(), 0.0), 0.0


def _recognise(shape: TopoDS_Shape, tol: float, tests: Any) -> tuple[int, object] | None:
    """The first (code, gp object) of ``tests`` ((code, gp class, recogniser method name)) that
    OCCT's canonical recognition finds ``shape`` lies on within ``tol`` mm, or None."""
    cr = ShapeAnalysis_CanonicalRecognition(shape)
    for code, make, name in tests:
        g = make()
        try:
            if getattr(cr, name)(tol, g):
                return code, g
        except Exception:  # noqa: BLE001 - the kernel gives up on odd geometry: not recognised
            return None
    return None


def recognise_surface(face: TopoDS_Face, tol: float) -> tuple[int, object] | None:
    """(code, gp surface) of the plane, cylinder, cone or sphere a free-form face lies on within
    ``tol`` mm, or None (tori are not recognised)."""
    return _recognise(
        face,
        tol,
        ((0, gp_Pln, "IsPlane"), (1, gp_Cylinder, "IsCylinder"), (2, gp_Cone, "IsCone"), (3, gp_Sphere, "IsSphere")),
    )


def surface_data(faces: list[Any], tol: float | np.ndarray | None = None) -> SurfaceData:
    """Read surface descriptors, area, centroid and inertia of every face; with ``tol`` (mm, one
    for all or one per face), free-form faces that lie within it of an analytic surface are
    described as that surface."""
    n = len(faces)
    code = np.full(n, 10, dtype=np.int64)
    frame = np.zeros((n, 4, 3))
    radii = np.zeros((n, 2))
    angle = np.zeros(n)
    area = np.zeros(n)
    centroid = np.zeros((n, 3))
    inertia = np.zeros((n, 3, 3))
    uvb = np.zeros((n, 4))
    probe = np.zeros((n, 2, 3))
    p, du, dv = gp_Pnt(), gp_Vec(), gp_Vec()
    for i, face in enumerate(faces):
        a = BRepAdaptor_Surface(face, False)
        c = _SURFACE_CODE.get(a.GetType(), 10)
        code[i] = c
        uvb[i] = BRepTools.UVBounds_s(face)
        if c <= 4:
            frame[i], radii[i], angle[i] = _analytic_surface(a, c)
        a.D1((uvb[i, 0] + uvb[i, 1]) / 2, (uvb[i, 2] + uvb[i, 3]) / 2, p, du, dv)
        probe[i] = (_xyz(p), _xyz(du.Crossed(dv)))
        props = GProp_GProps()
        BRepGProp.SurfaceProperties_s(face, props)
        area[i] = props.Mass()
        centroid[i] = _xyz(props.CentreOfMass())
        m = props.MatrixOfInertia()
        inertia[i] = [[m.Value(r, k) for k in (1, 2, 3)] for r in (1, 2, 3)]
    native = code.copy()
    tols = np.broadcast_to(np.asarray(tol if tol is not None else 0.0, dtype=float), n)
    for i in np.flatnonzero((code > 4) & (tols > 0)).tolist():
        got = recognise_surface(faces[i], float(tols[i]))
        if got is None:
            continue
        rows, r, a_ = _analytic_surface(got[1], got[0])
        # (a cone's reference radius is no curvature: recognised cones are kept as they are)
        if got[0] in (0, 2) or well_determined(float(np.sqrt(area[i])), r[0], float(tols[i])):
            code[i] = got[0]
            frame[i], radii[i], angle[i] = rows, r, a_
    norm = np.linalg.norm(probe[:, 1], axis=1, keepdims=True)
    probe[:, 1] = np.divide(probe[:, 1], norm, out=np.zeros_like(probe[:, 1]), where=norm > 1e-300)
    return SurfaceData(code, frame, radii, angle, area, centroid, inertia, uvb, native, probe)


#: a recognised circle, ellipse, cylinder or sphere is kept only where it bends this many
#: tolerances away from its chord over the entity: below that its centre and radius are not
#: determined by the geometry (a 5 mm B-spline fits an ellipse of radius 111 m as well as one
#: of 112 m) and would differ between two encodings of the same shape
SAGITTA_TOLERANCES = 10.0


def well_determined(size: float, radius: float, tol: float) -> bool:
    """Whether a recognised conic of ``radius`` (mm) over an entity of ``size`` (mm: an edge's
    length, the square root of a face's area) bends far enough from its chord to fix its
    parameters: sagitta R (1 - cos(θ / 2)), θ = size / R (at most a half turn)."""
    if not radius > 0.0:
        return False
    theta = min(size / radius, np.pi)
    return radius * (1.0 - np.cos(theta / 2.0)) >= SAGITTA_TOLERANCES * tol


def recognise_curve(edge: TopoDS_Edge, tol: float) -> tuple[int, object] | None:
    """(code, gp curve) of the line, circle or ellipse a free-form edge lies on within ``tol``
    mm, or None."""
    return _recognise(edge, tol, ((0, gp_Lin, "IsLine"), (1, gp_Circ, "IsCircle"), (2, gp_Elips, "IsEllipse")))


def _analytic_curve(c: Any, code: int) -> tuple[np.ndarray, tuple[float, float]]:
    """(frame rows, radii) of an analytic adaptor or gp curve of ``code``."""
    s = {0: c.Line, 1: c.Circle, 2: c.Ellipse}[code]() if hasattr(c, "GetType") else c
    frame = np.zeros((4, 3))
    if code == 0:
        frame[0], frame[3] = _xyz(s.Location()), _xyz(s.Direction())
        return frame, (0.0, 0.0)
    frame[:] = _frame(s.Position())
    return frame, ((s.Radius(), 0.0) if code == 1 else (s.MajorRadius(), s.MinorRadius()))


def curve_data(edges: list[Any], degenerate: np.ndarray, tol: float | np.ndarray | None = None) -> CurveData:
    """Read curve descriptors, parameter range, length and centroid of every edge; with ``tol``
    (mm, one for all or one per edge), free-form curves within it of a line, circle or ellipse
    are described as that curve."""
    n = len(edges)
    code = np.full(n, 8, dtype=np.int64)
    frame = np.zeros((n, 4, 3))
    radii = np.zeros((n, 2))
    trange = np.zeros((n, 2))
    length = np.zeros(n)
    centroid = np.zeros((n, 3))
    for i, edge in enumerate(edges):
        if degenerate[i]:
            centroid[i] = _xyz(BRep_Tool.Pnt_s(_first_vertex(edge)))
            continue
        a = BRepAdaptor_Curve(edge)
        c = _CURVE_CODE.get(a.GetType(), 8)
        code[i] = c
        trange[i] = (a.FirstParameter(), a.LastParameter())
        if c <= 2:
            frame[i], radii[i] = _analytic_curve(a, c)
        props = GProp_GProps()
        BRepGProp.LinearProperties_s(edge, props)
        length[i] = props.Mass()
        centroid[i] = _xyz(props.CentreOfMass())
    native = code.copy()
    tols = np.broadcast_to(np.asarray(tol if tol is not None else 0.0, dtype=float), n)
    for i in np.flatnonzero((code >= 5) & (code <= 7) & ~degenerate & (tols > 0)).tolist():
        got = recognise_curve(edges[i], float(tols[i]))
        if got is None:
            continue
        rows, r = _analytic_curve(got[1], got[0])
        if got[0] == 0 or well_determined(float(length[i]), r[0], float(tols[i])):
            code[i] = got[0]
            frame[i], radii[i] = rows, r
    return CurveData(code, frame, radii, trange, length, centroid, native)


def _first_vertex(edge: TopoDS_Edge) -> TopoDS_Shape:
    return TopExp.FirstVertex_s(edge)


def vertex_points(vertices: list[Any]) -> np.ndarray:
    """(V, 3) vertex positions in mm."""
    out = np.empty((len(vertices), 3))
    for i, v in enumerate(vertices):
        out[i] = _xyz(BRep_Tool.Pnt_s(v))
    return out


def tight_bbox(shape: TopoDS_Shape) -> tuple[float, ...]:
    """Tight axis-aligned box of a face or edge: (xmin, ymin, zmin, xmax, ymax, zmax)."""
    box = Bnd_Box()
    BRepBndLib.AddOptimal_s(shape, box, False, False)
    if box.IsVoid():
        return (np.nan,) * 6
    return _xyz(box.CornerMin()) + _xyz(box.CornerMax())


def sample_curves(
    edges: list[Any], which: np.ndarray, trange: np.ndarray, count: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sample the edges listed in ``which`` at ``count`` points equally spaced in arc length.

    Returns (points (k, count, 3), unit tangents (k, count, 3), parameters (k, count)).
    Falls back to equal parameter steps where the kernel cannot space by arc length.
    """
    k = len(which)
    pts = np.zeros((k, count, 3))
    tan = np.zeros((k, count, 3))
    prm = np.zeros((k, count))
    p, d = gp_Pnt(), gp_Vec()
    for row, ei in enumerate(which):
        a = BRepAdaptor_Curve(edges[ei])
        t0, t1 = trange[ei]
        ts = None
        try:
            ua = GCPnts_UniformAbscissa(a, count, t0, t1)
            if ua.IsDone() and ua.NbPoints() == count:
                ts = [ua.Parameter(j) for j in range(1, count + 1)]
        except Exception:  # noqa: BLE001 - kernel refuses odd curves; fall back below
            ts = None
        if ts is None:
            ts = list(np.linspace(t0, t1, count))
        prm[row] = ts
        for j, t in enumerate(ts):
            a.D1(t, p, d)
            pts[row, j] = _xyz(p)
            tan[row, j] = _xyz(d)
    norm = np.linalg.norm(tan, axis=-1, keepdims=True)
    tan = np.divide(tan, norm, out=np.zeros_like(tan), where=norm > 1e-300)
    return pts, tan, prm


def evaluate_faces(faces: list[Any], which: np.ndarray, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Evaluate free-form faces at parameter points: ``uv`` (k, m, 2) for the k faces in ``which``.

    Returns points (k, m, 3) and natural unit normals (D1U x D1V, before face orientation).
    """
    k, m = uv.shape[:2]
    pts = np.zeros((k, m, 3))
    nrm = np.zeros((k, m, 3))
    p, du, dv = gp_Pnt(), gp_Vec(), gp_Vec()
    for row, fi in enumerate(which):
        a = BRepAdaptor_Surface(faces[fi], False)
        for j in range(m):
            try:
                a.D1(float(uv[row, j, 0]), float(uv[row, j, 1]), p, du, dv)
            except Exception:  # noqa: BLE001 - evaluation outside a trimmed surface's domain
                continue
            pts[row, j] = _xyz(p)
            nrm[row, j] = _xyz(du.Crossed(dv))
    norm = np.linalg.norm(nrm, axis=-1, keepdims=True)
    nrm = np.divide(nrm, norm, out=np.zeros_like(nrm), where=norm > 1e-300)
    return pts, nrm


def pcurve_samples(edge_use: TopoDS_Edge, face: TopoDS_Face, count: int) -> np.ndarray:
    """Parameter-space polyline (n, 2) of an edge use on a face: 2 points for a straight pcurve,
    ``count`` otherwise. Empty when the edge has no curve on the face."""
    try:
        c = BRepAdaptor_Curve2d(edge_use, face)
    except Exception:  # noqa: BLE001
        return np.zeros((0, 2))
    t0, t1 = c.FirstParameter(), c.LastParameter()
    n = 2 if c.GetType() == _CT.GeomAbs_Line else count
    out = []
    for j in range(n):
        q = c.Value(t0 + (t1 - t0) * j / (n - 1))
        out.append((q.X(), q.Y()))
    return np.array(out)


def pcurve_point_and_normal(edge_use: TopoDS_Edge, face: TopoDS_Face, t: float) -> tuple[np.ndarray, np.ndarray]:
    """Point and natural unit normal of ``face`` where the edge use passes at parameter ``t``."""
    c = BRepAdaptor_Curve2d(edge_use, face)
    uv, d2 = gp_Pnt2d(), gp_Vec2d()
    c.D1(t, uv, d2)
    a = BRepAdaptor_Surface(face, False)
    p, du, dv = gp_Pnt(), gp_Vec(), gp_Vec()
    a.D1(uv.X(), uv.Y(), p, du, dv)
    n = np.array(_xyz(du.Crossed(dv)))
    ln = np.linalg.norm(n)
    return np.array(_xyz(p)), (n / ln if ln > 1e-300 else n)


def distance_to_surface(face: TopoDS_Face, points: np.ndarray) -> np.ndarray:
    """Distance (m,) from points (m, 3) to the (untrimmed) surface of ``face``, mm."""

    sas = ShapeAnalysis_Surface(BRep_Tool.Surface_s(face))
    out = np.empty(len(points))
    for k, p in enumerate(points):
        sas.ValueOfUV(gp_Pnt(float(p[0]), float(p[1]), float(p[2])), 1e-9)
        out[k] = sas.Gap()
    return out


def common_area(face_a: TopoDS_Face, face_b: TopoDS_Face, fuzzy: float = 0.0) -> float:
    """Area (mm²) of the region two faces on one surface share (0 when the kernel finds none).
    ``fuzzy`` (mm): when the kernel finds none, ask again with faces that far apart counted as
    on one surface (two faces 10⁻⁶ mm apart, as two files round one plane, share nothing at the
    kernel's own 10⁻⁷ mm; asked first, the fuzzy boolean also lost some exact overlaps). Neither
    face is touched: a boolean may otherwise raise its arguments' tolerances and add curves to
    them, and the next call on the same faces would answer differently."""
    area = _common_area(face_a, face_b, 0.0)
    return area if area > 0 or fuzzy <= 0 else _common_area(face_a, face_b, fuzzy)


def _common_area(face_a: TopoDS_Face, face_b: TopoDS_Face, fuzzy: float) -> float:
    op = built_boolean(BRepAlgoAPI_Common, face_a, face_b, fuzzy)
    if not op.IsDone() or op.Shape().IsNull():
        return 0.0
    props = GProp_GProps()
    BRepGProp.SurfaceProperties_s(op.Shape(), props)
    return max(0.0, props.Mass())


def _into_range(x: float, lo: float, hi: float, period: float | None) -> float:
    """``x`` moved by whole periods to within half a period of the middle of [lo, hi] (a
    periodic parameter: the projection may return it one period away from the face's range;
    a face spans at most one period, so a point in its range stays there)."""
    if not period:
        return x
    return x + period * round((0.5 * (lo + hi) - x) / period)


def inside_face(face: TopoDS_Face, points: np.ndarray, tol: float) -> np.ndarray:
    """(m,) bool: does each point (m, 3, mm) lie on the *bounded* ``face``, within ``tol`` mm of
    its surface and inside (or on) its boundary? The point is projected onto the surface and
    classified in parameter space against the face's trimming loops, its parameters first
    moved by whole periods into the face's range on a periodic surface."""

    surface = BRep_Tool.Surface_s(face)
    sas = ShapeAnalysis_Surface(surface)
    u0, u1, v0, v1 = BRepTools.UVBounds_s(face)
    pu = surface.UPeriod() if surface.IsUPeriodic() else None
    pv = surface.VPeriod() if surface.IsVPeriodic() else None
    out = np.zeros(len(points), dtype=bool)
    for k, p in enumerate(points):
        uv = sas.ValueOfUV(gp_Pnt(float(p[0]), float(p[1]), float(p[2])), 1e-9)
        if sas.Gap() > tol:
            continue
        uv = gp_Pnt2d(_into_range(uv.X(), u0, u1, pu), _into_range(uv.Y(), v0, v1, pv))
        state = BRepClass_FaceClassifier(face, uv, tol).State()
        out[k] = state in (TopAbs_IN, TopAbs_ON)
    return out
