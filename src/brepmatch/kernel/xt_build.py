"""Build an OpenCASCADE solid from an XT body's plain records (:mod:`brepmatch.loading.xt.model`).

Topology is shared exactly as in the XT file: one ``TopoDS_Edge`` per XT edge and one
``TopoDS_Vertex`` per XT vertex. Curves and surfaces are made exactly where OpenCASCADE has
the same form (lines, conics, B-splines, analytic surfaces, offset, swept and spun surfaces);
intersection curves are interpolated through their chart points and SP-curves through points
of their surface curve; procedural blend surfaces are rebuilt as a filling surface on their
boundary. Parameter curves, seams, same-parameter and tolerances are then left to ShapeFix,
which runs with one context so shared edges stay shared. Lengths are mm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from OCP.BRep import BRep_Builder, BRep_Tool
from OCP.BRepBuilderAPI import BRepBuilderAPI_Sewing
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepGProp import BRepGProp
from OCP.BRepLib import BRepLib
from OCP.BRepOffsetAPI import BRepOffsetAPI_MakeFilling
from OCP.BRepTools import BRepTools
from OCP.collections import (
    Array1_double,
    Array1_gp_Pnt,
    Array1_gp_Pnt2d,
    Array1_int,
    Array2_double,
    Array2_gp_Pnt,
    HArray1_gp_Pnt,
)
from OCP.Geom import (
    Geom_BSplineCurve,
    Geom_BSplineSurface,
    Geom_Circle,
    Geom_ConicalSurface,
    Geom_CylindricalSurface,
    Geom_Ellipse,
    Geom_Line,
    Geom_OffsetCurve,
    Geom_OffsetSurface,
    Geom_Plane,
    Geom_RectangularTrimmedSurface,
    Geom_SphericalSurface,
    Geom_SurfaceOfLinearExtrusion,
    Geom_SurfaceOfRevolution,
    Geom_ToroidalSurface,
)
from OCP.Geom2d import Geom2d_BSplineCurve
from OCP.GeomAbs import GeomAbs_C0, GeomAbs_C2
from OCP.GeomAPI import GeomAPI_Interpolate, GeomAPI_ProjectPointOnCurve, GeomAPI_ProjectPointOnSurf
from OCP.GeomConvert import GeomConvert_ApproxCurve
from OCP.GeomFill import GeomFill_Pipe
from OCP.GeomLProp import GeomLProp_SLProps
from OCP.gp import gp_Ax1, gp_Ax2, gp_Ax3, gp_Circ, gp_Dir, gp_Elips, gp_Pnt, gp_Pnt2d
from OCP.GProp import GProp_GProps
from OCP.ShapeAnalysis import ShapeAnalysis_Surface
from OCP.ShapeFix import ShapeFix_Edge, ShapeFix_Shape
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE, TopAbs_FORWARD, TopAbs_REVERSED, TopAbs_SHELL, TopAbs_VERTEX
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS, TopoDS_Edge, TopoDS_Face, TopoDS_Shell, TopoDS_Solid, TopoDS_Vertex, TopoDS_Wire

from brepmatch.kernel import xt_records as R
from brepmatch.kernel.check import free_edges, invalid_report
from brepmatch.kernel.geometry import tight_bbox
from brepmatch.kernel.topology import entity_positions

if TYPE_CHECKING:
    from numpy.typing import ArrayLike
    from OCP.TopoDS import TopoDS_Shape

MM = 1000.0  # mm per metre: XT lengths (and length parameters) are in metres
TOL = 1e-4  # mm; XT's default linear resolution is 1e-8 m


class XtBuildError(Exception):
    """The body could not be turned into a valid solid; the message says why."""


@dataclass
class Built:
    """The solid and, per XT node, the kernel entity it became (before ShapeFix replacements)."""

    shape: TopoDS_Shape
    faces: dict[int, TopoDS_Shape] = field(default_factory=dict)
    edges: dict[int, TopoDS_Shape] = field(default_factory=dict)
    vertices: dict[int, TopoDS_Shape] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    valid: bool = False
    #: (id of the table, node) -> the entity as first built, where a repair replaced it
    before: dict[Any, Any] = field(default_factory=dict)
    #: XT face node -> the Geom_Surface made for it (one per face, so the surface object
    #: identifies the face even where a repair rebuilt its boundary)
    surfaces: dict[int, Any] = field(default_factory=dict)
    #: what BRepCheck still finds wrong when ``valid`` is False, in words (naming XT nodes)
    faults: list[str] = field(default_factory=list)
    #: XT face nodes of blend faces (rebuilt as pipes or filling surfaces)
    blends: list[int] = field(default_factory=list)
    #: the repair's ShapeBuild_ReShape (None if no repair ran): maps any built shape to its final one
    context: Any = None


def _p(a: TopoDS_Shape) -> gp_Pnt:
    return gp_Pnt(float(a[0]), float(a[1]), float(a[2]))


def _d(a: TopoDS_Shape) -> gp_Dir:
    return gp_Dir(float(a[0]), float(a[1]), float(a[2]))


def _ax3(origin: Any, z: Any, x: Any) -> gp_Ax3:
    return gp_Ax3(_p(origin), _d(z), _d(x))


def _reals(vals: Any) -> Array1_double:
    arr = Array1_double(1, len(vals))
    for i, v in enumerate(vals, 1):
        arr.SetValue(i, float(v))
    return arr


def _ints(vals: Any) -> Array1_int:
    arr = Array1_int(1, len(vals))
    for i, v in enumerate(vals, 1):
        arr.SetValue(i, int(v))
    return arr


def _bspline_curve(rec: R.BSplineCurve) -> Any:
    poles = rec.poles
    n, dim = poles.shape
    if dim == 3:
        arr = Array1_gp_Pnt(1, n)
        for i in range(n):
            arr.SetValue(i + 1, _p(poles[i]))
        cls = Geom_BSplineCurve
    else:
        arr = Array1_gp_Pnt2d(1, n)
        for i in range(n):
            arr.SetValue(i + 1, gp_Pnt2d(float(poles[i, 0]), float(poles[i, 1])))
        cls = Geom2d_BSplineCurve
    knots, mults = _reals(rec.knots), _ints(rec.mults)
    if rec.weights is not None:
        return cls(arr, _reals(rec.weights), knots, mults, rec.degree, False)
    return cls(arr, knots, mults, rec.degree, False)


def _interpolate(points: np.ndarray) -> Any:
    pts = [points[0]]
    for q in points[1:]:
        if np.linalg.norm(q - pts[-1]) > 1e-7:
            pts.append(q)
    if len(pts) < 2:
        raise XtBuildError("curve with fewer than two distinct points")
    closed = len(pts) > 3 and np.linalg.norm(pts[-1] - pts[0]) < 1e-6
    if closed:  # a ring: interpolate periodically so the curve is smooth where it closes
        pts = pts[:-1]
    arr = HArray1_gp_Pnt(1, len(pts))
    for i, q in enumerate(pts, 1):
        arr.SetValue(i, _p(q))
    interp = GeomAPI_Interpolate(arr, closed, 1e-7)
    interp.Perform()
    if not interp.IsDone():
        raise XtBuildError("could not interpolate a curve through its points")
    return interp.Curve()


def _canonical_x(axis: ArrayLike) -> np.ndarray:
    """A reference direction normal to ``axis`` that depends only on the axis line.

    Surfaces of revolution about one axis then share their seam half-plane, so the kernel's
    seams and ring vertices line up across coaxial faces; the XT x-axis is arbitrary there.
    """
    a = np.asarray(axis, dtype=float)
    e = np.eye(3)[int(np.argmin(np.abs(a)))]
    x = e - (e @ a) * a
    return x / np.linalg.norm(x)


def _u_shift(srec: R.Revolved) -> float:
    """XT u minus OpenCASCADE u for a revolved surface rebuilt on :func:`_canonical_x`."""
    a, x = np.asarray(srec.axis, dtype=float), np.asarray(srec.x_axis, dtype=float)
    c = _seam_x(srec)
    return math.atan2(float(c @ np.cross(a, x)), float(c @ x))


def seam_frame(srec: R.Surface) -> Any:
    """(point on axis, axis, reference direction) of the seam half-plane of a revolved surface."""
    if not isinstance(srec, R.Revolved):
        return None
    return np.asarray(srec.origin, dtype=float), np.asarray(srec.axis, dtype=float), _seam_x(srec)


def _seam_x(srec: R.Revolved) -> np.ndarray:
    return np.asarray(srec.seam_x) if srec.seam_x is not None else _canonical_x(srec.axis)


def _pin_seams(xbody: Any) -> None:
    """Choose one seam direction per axis line and give it to the faces' surfaces as ``seam_x``.

    Revolved faces about one axis line share it, so ring vertices and seams line up; where a
    face on that axis has a closed edge with a real vertex (a circle through a vertex), the
    seam goes through that vertex, since the kernel's seam must end there.
    """
    groups: list[tuple[np.ndarray, np.ndarray, list[Any], list[Any]]] = []
    for xf in xbody.faces:
        fr = seam_frame(xf.surface)
        if fr is None:
            continue
        o, a, _ = fr
        for go, ga, members, pins in groups:  # noqa: B007 - the group found is used after the loop
            d = o - go
            if abs(abs(float(a @ ga)) - 1.0) < 1e-9 and np.linalg.norm(d - (d @ ga) * ga) < 1e-6:
                break
        else:
            members, pins = [], []
            groups.append((o, a, members, pins))
            go, ga = o, a
        members.append(xf)
        for loop in xf.loops:
            for edge_node, _ in loop:
                e = xbody.edges[edge_node]
                if e.start is not None and e.start == e.end:
                    pins.append(xbody.vertices[e.start])
    for go, ga, members, pins in groups:
        x = None
        for q in pins:
            d = np.asarray(q) - go
            d = d - (d @ ga) * ga
            if np.linalg.norm(d) > 1e-6:
                x = d / np.linalg.norm(d)
                break
        for xf in members:
            xf.surface = replace(xf.surface, seam_x=x if x is not None else _canonical_x(xf.surface.axis))


def _occ_uv(srec: R.Surface, u: float, v: float) -> tuple[float, float]:
    """An XT surface parameter pair as OpenCASCADE's for the surface :func:`make_surface` builds.

    XT parameters are in metres where they are lengths (plane u, v; the axial v of cylinders,
    cones and swept surfaces); a cone's v runs along its axis in XT, along the generator in
    OpenCASCADE; a spun surface is (curve, angle) in XT, (angle, curve) in OpenCASCADE.
    """
    if isinstance(srec, R.Offset):
        return _occ_uv(srec.basis, u, v)
    if isinstance(srec, R.Revolved):
        u = u - _u_shift(srec)
    if isinstance(srec, R.Plane):
        return u * MM, v * MM
    if isinstance(srec, R.Cylinder):
        return u, v * MM
    if isinstance(srec, R.Cone):
        return u, v * MM / srec.cos
    if isinstance(srec, R.Swept):
        return (u * MM if srec.section.form == "line" else u), v * MM
    if isinstance(srec, R.Spun):
        return v, (u * MM if srec.profile.form == "line" else u)
    return u, v


def _project(sas: Any, q: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Closest point to ``q`` on the surface of ``sas`` (a ShapeAnalysis_Surface, which keeps
    its projection set-up between calls) and the unit normal there, or None."""
    uv = sas.ValueOfUV(_p(q), 1e-9)
    props = GeomLProp_SLProps(sas.Surface(), uv.X(), uv.Y(), 1, 1e-9)
    if not props.IsNormalDefined():
        return None
    c, nn = props.Value(), props.Normal()
    return np.array([c.X(), c.Y(), c.Z()]), np.array([nn.X(), nn.Y(), nn.Z()])


def _onto_both(q: np.ndarray, surfs: list[Any]) -> np.ndarray | None:
    """Newton steps from ``q`` onto the intersection of two surfaces (None if it fails)."""
    for _ in range(12):
        a, b = _project(surfs[0], q), _project(surfs[1], q)
        if a is None or b is None:
            return None
        (p1, n1), (p2, n2) = a, b
        if np.linalg.norm(p1 - q) < 1e-8 and np.linalg.norm(p2 - q) < 1e-8:
            return q
        # the point nearest q on both tangent planes: q + l1 n1 + l2 n2
        g = np.array([[n1 @ n1, n1 @ n2], [n1 @ n2, n2 @ n2]])
        r = np.array([n1 @ (p1 - q), n2 @ (p2 - q)])
        if abs(np.linalg.det(g)) < 1e-10:  # tangent surfaces: no well-defined crossing
            return None
        lam = np.linalg.solve(g, r)
        q = q + lam[0] * n1 + lam[1] * n2
    a, b = _project(surfs[0], q), _project(surfs[1], q)
    if a is None or b is None or max(np.linalg.norm(a[0] - q), np.linalg.norm(b[0] - q)) > 1e-5:
        return None
    return q


def _on_intersection(points: np.ndarray, surfs: list[Any], start: Any, end: Any, per_span: int = 6) -> np.ndarray:
    """Points of an intersection curve: its chart points and ``per_span - 1`` more per chart
    span, each moved onto both surfaces, ending at its limit points. Where a refinement fails
    (blend-adjacent curves, tangent surfaces) a chart point stays as it is and a new point
    is dropped."""

    surfs = [ShapeAnalysis_Surface(sf) for sf in surfs]
    pts = np.asarray(points, dtype=float)
    if start is not None:
        pts = np.vstack([start, pts[1:]]) if np.linalg.norm(pts[0] - start) < 1e-3 else np.vstack([start, pts])
    if end is not None:
        pts = np.vstack([pts[:-1], end]) if np.linalg.norm(pts[-1] - end) < 1e-3 else np.vstack([pts, end])
    out = [pts[0]]
    last = len(pts) - 2
    for i, (a, b) in enumerate(zip(pts[:-1], pts[1:])):
        for t in np.linspace(0.0, 1.0, per_span + 1)[1:]:
            if i == last and t == 1.0:
                out.append(b)  # the limit point: the curve ends exactly there
                continue
            q = _onto_both(a + t * (b - a), surfs)
            if q is not None:
                out.append(q)
            elif t == 1.0:
                out.append(b)  # a chart point stays; a midpoint off the curve is dropped
    return np.array(out)


def _offset_extrusion(srec: R.Swept, off: float) -> Any:
    """The offset of an extrusion C(u) + v D as an extrusion itself, or None.

    Its normal C'(u) x D does not depend on v, so the offset surface is the extrusion of the
    offset curve C(u) + off (C' x D)/|C' x D|; that curve is approximated by a B-spline
    (within 1e-7 mm) for a bounded section, since STEP readers drop offset surfaces of
    extrusions. Parameters are kept: u of the curve, v along D.
    """

    section = make_curve(srec.section)
    t0, t1 = section.FirstParameter(), section.LastParameter()
    if not (math.isfinite(t0) and math.isfinite(t1)):
        return None
    approx = GeomConvert_ApproxCurve(Geom_OffsetCurve(section, off, _d(srec.direction)), 1e-7, GeomAbs_C2, 200, 9)
    if not approx.HasResult() or approx.MaxError() > 1e-6:
        return None
    return Geom_SurfaceOfLinearExtrusion(approx.Curve(), _d(srec.direction))


def _periodic_where_closed(surf: Any, want: tuple[bool, bool]) -> Any:
    """Make a B-spline surface periodic in u and/or v (as ``want`` says) where it is closed."""
    if not isinstance(surf, Geom_BSplineSurface):
        return surf
    for wanted, closed, periodic, make in (
        (want[0], "IsUClosed", "IsUPeriodic", "SetUPeriodic"),
        (want[1], "IsVClosed", "IsVPeriodic", "SetVPeriodic"),
    ):
        if wanted and getattr(surf, closed)() and not getattr(surf, periodic)():
            try:
                getattr(surf, make)()
            except Exception:  # not smooth enough across the closure: leave it
                pass
    return surf


def make_surface(rec: R.Surface) -> Any:
    """A ``Geom_Surface`` in its natural parametrisation, or None for an unsupported form."""
    if isinstance(rec, R.Plane):
        return Geom_Plane(_ax3(rec.point, rec.normal, rec.x_axis))
    if isinstance(rec, R.Cylinder):
        return Geom_CylindricalSurface(_ax3(rec.point, rec.axis, _seam_x(rec)), rec.radius)
    if isinstance(rec, R.Cone):
        angle = math.atan2(rec.sin, rec.cos)
        return Geom_ConicalSurface(_ax3(rec.point, rec.axis, _seam_x(rec)), angle, rec.radius)
    if isinstance(rec, R.Sphere):
        return Geom_SphericalSurface(_ax3(rec.centre, rec.axis, _seam_x(rec)), rec.radius)
    if isinstance(rec, R.Torus):
        return Geom_ToroidalSurface(_ax3(rec.centre, rec.axis, _seam_x(rec)), rec.major, rec.minor)
    if isinstance(rec, R.BSplineSurface):
        return _bspline_surface(rec)
    if isinstance(rec, R.Offset):
        basis = make_surface(rec.basis)
        if basis is None:
            return None
        off = rec.offset * (-1.0 if rec.basis.reversed else 1.0)
        if isinstance(rec.basis, R.Swept):
            swept = _offset_extrusion(rec.basis, off)
            if swept is not None:
                return swept
        return Geom_OffsetSurface(basis, off)
    if isinstance(rec, R.Swept):
        return Geom_SurfaceOfLinearExtrusion(make_curve(rec.section), _d(rec.direction))
    if isinstance(rec, R.Pipe):
        return _pipe_surface(rec)
    if isinstance(rec, R.Spun):
        return Geom_SurfaceOfRevolution(make_curve(rec.profile), gp_Ax1(_p(rec.point), _d(rec.axis)))
    return None


def _bspline_surface(rec: R.BSplineSurface) -> Any:
    """A B-spline surface record (poles in mm) as a ``Geom_BSplineSurface``, periodic where XT
    marks it so and the surface closes."""
    poles = rec.poles
    nu, nv = poles.shape[:2]
    arr = Array2_gp_Pnt(1, nu, 1, nv)
    for i in range(nu):
        for j in range(nv):
            arr.SetValue(i + 1, j + 1, _p(poles[i, j]))
    args = [
        _reals(rec.u_knots),
        _reals(rec.v_knots),
        _ints(rec.u_mults),
        _ints(rec.v_mults),
        rec.u_degree,
        rec.v_degree,
        False,
        False,
    ]
    if rec.weights is not None:
        w = Array2_double(1, nu, 1, nv)
        for i in range(nu):
            for j in range(nv):
                w.SetValue(i + 1, j + 1, float(rec.weights[i, j]))
        surf = Geom_BSplineSurface(arr, w, *args)
    else:
        surf = Geom_BSplineSurface(arr, *args)
    # XT marks periodic B-surfaces; their seam must be where OpenCASCADE can add one
    return _periodic_where_closed(surf, (rec.u_periodic, rec.v_periodic))


def _pipe_surface(rec: R.Pipe) -> Any:
    """A constant-radius rolling-ball blend as a pipe round its spine; None when the
    approximation misses by more than 1e-3 mm."""
    pipe = GeomFill_Pipe(make_curve(rec.spine), float(rec.radius))
    pipe.Perform(1e-6, False)
    if not pipe.IsDone() or pipe.ErrorOnSurf() > 1e-3:
        return None
    # the ball's section circle is closed but not periodic in the approximation: make
    # it periodic so a blend across the section's start is one face, as in XT
    return _periodic_where_closed(pipe.Surface(), (True, True))


def make_curve(rec: R.Curve) -> Any:
    """A 3D ``Geom_Curve`` for a curve record, in its natural direction."""
    if isinstance(rec, R.Line):
        return Geom_Line(_p(rec.point), _d(rec.direction))
    if isinstance(rec, R.Circle):
        return Geom_Circle(gp_Circ(gp_Ax2(_p(rec.centre), _d(rec.normal), _d(rec.x_axis)), rec.radius))
    if isinstance(rec, R.Ellipse):
        n, x = np.asarray(rec.normal), np.asarray(rec.x_axis)
        major, minor = rec.major, rec.minor
        if major < minor:
            x = np.cross(n, x)
            major, minor = minor, major
        return Geom_Ellipse(gp_Elips(gp_Ax2(_p(rec.centre), _d(n), _d(x)), major, minor))
    if isinstance(rec, R.BSplineCurve):
        return _bspline_curve(rec)
    if isinstance(rec, R.Trimmed):
        return make_curve(rec.basis)
    if isinstance(rec, R.SpCurve):
        surf = make_surface(rec.surface)
        c2 = _bspline_curve(rec.curve2d)
        if surf is None:
            raise XtBuildError("SP-curve on an unsupported surface")
        steps = max(24, 6 * int(rec.curve2d.poles.shape[0]))
        t0, t1 = c2.FirstParameter(), c2.LastParameter()
        on: list[tuple[float, float, float]] = []
        for t in np.linspace(t0, t1, steps):
            uv = c2.Value(float(t))
            u, v = _occ_uv(rec.surface, uv.X(), uv.Y())
            q = surf.Value(u, v)
            on.append((q.X(), q.Y(), q.Z()))
        return _interpolate(np.array(on))
    if isinstance(rec, R.Intersection):
        surfs = [make_surface(r) for r in rec.surfaces]
        pts = rec.points
        if len(surfs) == 2 and all(s is not None for s in surfs):
            pts = _on_intersection(pts, surfs, rec.start, rec.end)
        return _interpolate(pts)
    raise XtBuildError(f"curve form {rec.form} is not supported")


def _param(curve: Any, point: np.ndarray) -> tuple[float, float]:
    best: tuple[float, float] | None = None
    proj = GeomAPI_ProjectPointOnCurve(_p(point), curve)
    if proj.NbPoints() > 0:
        best = (proj.LowerDistanceParameter(), proj.LowerDistance())
    for t in (curve.FirstParameter(), curve.LastParameter()):
        if math.isfinite(t):
            d = curve.Value(t).Distance(_p(point))
            if best is None or d < best[1] - 1e-9:
                best = (t, d)
    if best is None:
        raise XtBuildError("a vertex does not project onto its edge's curve")
    return best


def _edge(b: BRep_Builder, curve: Any, v1: Any, v2: Any, p1: float, p2: float) -> TopoDS_Edge:
    e = TopoDS_Edge()
    b.MakeEdge(e, curve, TOL)
    b.Add(e, v1.Oriented(TopAbs_FORWARD))
    b.Add(e, v2.Oriented(TopAbs_REVERSED))
    b.Range(e, p1, p2)
    return e


def _on_half_plane(curve: Any, t0: float, t1: float, frame: Any, n: int = 720) -> float | None:
    """A parameter in [t0, t1) where the curve crosses the half-plane of ``frame`` (see
    :func:`seam_frame`), or None if it does not go round the axis."""
    origin, axis, x = frame
    y = np.cross(axis, x)

    def angle(t: float) -> float:
        q = curve.Value(t)
        d = np.array([q.X(), q.Y(), q.Z()]) - origin
        return math.atan2(float(d @ y), float(d @ x))

    ts = np.linspace(t0, t1, n + 1)
    th = [angle(float(t)) for t in ts]
    for i in range(n):
        a, b = th[i], th[i + 1]
        if (a <= 0.0) != (b <= 0.0) and abs(b - a) < math.pi:  # crossing zero, not the jump at +-pi
            lo, hi, low_side = float(ts[i]), float(ts[i + 1]), a <= 0.0
            for _ in range(50):
                mid = 0.5 * (lo + hi)
                if (angle(mid) <= 0.0) == low_side:
                    lo = mid
                else:
                    hi = mid
            return 0.5 * (lo + hi)
    return None


def _make_edge(
    b: BRep_Builder, xe: Any, vertices: dict[Any, Any], vmap: dict[Any, Any], notes: list[Any], frame: Any = None
) -> TopoDS_Edge:
    rec = xe.curve
    if rec is None:
        raise XtBuildError(f"edge {xe.node} has no curve")
    curve = make_curve(rec)
    if rec.reversed and curve.IsPeriodic():
        curve = curve.Reversed()
    periodic = curve.IsPeriodic()
    period = curve.Period() if periodic else 0.0
    if xe.start is None:  # ring edge: the kernel needs one vertex on it
        if rec.form == "trimmed" and rec.basis.form not in ("sp", "points"):
            # (an interpolated basis has its own parameters: the XT ones do not apply)
            p1, p2 = rec.parms
            if rec.reversed and curve.IsPeriodic():  # parameters of the basis, run backwards
                p1, p2 = curve.ReversedParameter(p1), curve.ReversedParameter(p2)
            if p2 <= p1 and curve.IsPeriodic():
                p2 += curve.Period() * math.ceil((p1 - p2) / curve.Period() + 1e-12)
        else:
            p1, p2 = curve.FirstParameter(), curve.LastParameter()
        if not (math.isfinite(p1) and math.isfinite(p2)):
            raise XtBuildError(f"ring edge {xe.node} on an unbounded curve")
        if frame is not None and periodic:
            t = _on_half_plane(curve, p1, p2, frame)
            if t is not None:
                p1, p2 = t, t + period
        q = curve.Value(p1)
        v = TopoDS_Vertex()
        b.MakeVertex(v, q, TOL)
        return _edge(b, curve, v, v, p1, p2)
    v1, v2 = vmap[xe.start], vmap[xe.end]
    p1, d1 = _param(curve, vertices[xe.start])
    p2, d2 = _param(curve, vertices[xe.end])
    if periodic:
        if xe.start == xe.end:
            p2 = p1 + period
        else:
            while p2 <= p1 + 1e-12:
                p2 += period
            while p2 - p1 > period:
                p2 -= period
    elif p2 < p1:
        curve = curve.Reversed()
        p1, d1 = _param(curve, vertices[xe.start])
        p2, d2 = _param(curve, vertices[xe.end])
    _check_exact(xe, ((v1, d1), (v2, d2)))
    for v, d in ((v1, d1), (v2, d2)):
        if d > BRep_Tool.Tolerance_s(v):
            b.UpdateVertex(v, d * 1.01 + 1e-7)
    if max(d1, d2) > 0.05:
        notes.append(f"edge {xe.node}: vertex {max(d1, d2):.3g} mm off its curve")
    return _edge(b, curve, v1, v2, p1, p2)


#: curve forms made exactly as the file gives them (the rest are approximations of ours)
EXACT_CURVES = ("line", "circle", "ellipse", "bspline")
#: how far (mm) a vertex may lie off an exact curve beyond its own tolerance (on the samples
#: the largest is 3e-4 mm; an approximated curve is off by up to 0.03 mm)
EXACT_SLACK = 0.01


def _check_exact(xe: Any, ends: Any) -> None:
    """Raise :class:`XtBuildError` when an end vertex lies off an exactly made curve by more
    than the file's tolerance allows: the file contradicts itself (damage), and enlarging the
    vertex tolerance would load a quietly different solid."""
    rec = xe.curve
    form = rec.basis.form if rec.form == "trimmed" else rec.form
    if form not in EXACT_CURVES:
        return
    for v, d in ends:
        allowed = 3 * BRep_Tool.Tolerance_s(v) + EXACT_SLACK
        if d > allowed:
            raise XtBuildError(
                f"edge {xe.node}: a vertex lies {d:.3g} mm off its {form}, beyond the "
                f"{allowed:.3g} mm its tolerance allows (the file is damaged or inconsistent)"
            )


def _fill_surface(wires: list[TopoDS_Wire]) -> Any:
    fill = BRepOffsetAPI_MakeFilling()
    exp = TopExp_Explorer(wires[0], TopAbs_EDGE)
    while exp.More():
        fill.Add(TopoDS.Edge(exp.Current()), GeomAbs_C0)
        exp.Next()
    fill.Build()
    if not fill.IsDone():
        raise XtBuildError("could not rebuild a blend surface from its boundary")
    return BRep_Tool.Surface_s(TopoDS.Face(fill.Shape()))


def _ring_frames(xbody: Any) -> dict[int, tuple[Any, ...]]:
    """Per ring edge (closed, no vertex in XT): the seam half-plane of its first revolved face."""
    frames: dict[int, tuple[Any, ...]] = {}
    for xf in xbody.faces:
        fr = seam_frame(xf.surface)
        if fr is not None:
            for loop in xf.loops:
                for edge_node, _ in loop:
                    if xbody.edges[edge_node].start is None:
                        frames.setdefault(edge_node, fr)
    return frames


def _make_face(b: BRep_Builder, xf: Any, out: Built) -> bool:
    """Build one XT face on its surface with its loops into ``out.faces``; True when its
    surface had to be rebuilt as a filling surface on its boundary."""
    wires = []
    for loop in xf.loops:
        w = TopoDS_Wire()
        b.MakeWire(w)
        for edge_node, forward in loop:
            b.Add(w, out.edges[edge_node].Oriented(TopAbs_FORWARD if forward != xf.reversed else TopAbs_REVERSED))
        wires.append(w)
    surf = make_surface(xf.surface)
    filled = surf is None
    if filled:
        surf = _fill_surface(wires)
    if xf.surface.form in ("pipe", "unsupported"):
        out.blends.append(xf.node)
    out.surfaces[xf.node] = surf
    f = TopoDS_Face()
    b.MakeFace(f, surf, TOL)
    for w in wires:
        b.Add(f, w)
    fixer = ShapeFix_Edge()
    exp = TopExp_Explorer(f, TopAbs_EDGE)
    while exp.More():
        fixer.FixAddPCurve(TopoDS.Edge(exp.Current()), f, False, TOL)
        exp.Next()
    if xf.reversed:
        f.Reverse()
    out.faces[xf.node] = f
    return filled


def _repaired(solid: TopoDS_Shape, out: Built) -> None:
    """ShapeFix the solid (never splitting a face: XT loops are right as they are) and follow
    every built entity to its repaired self (``out.before`` keeps the originals)."""
    sfs = ShapeFix_Shape(solid)
    sfs.SetPrecision(TOL)
    sfs.SetMaxTolerance(1.0)
    sfs.FixFaceTool().FixSplitFaceMode = 0
    sfs.Perform()
    ctx = sfs.Context()
    out.context = ctx
    for table in (out.faces, out.edges, out.vertices):
        for node, s in list(table.items()):
            out.before[id(table), node] = s
            table[node] = ctx.Value(s)
    out.shape = sfs.Shape()
    out.valid = BRepCheck_Analyzer(out.shape).IsValid()


def build(xbody: Any) -> Built:
    """Build the solid for an :class:`~brepmatch.loading.xt.model.XtBody`.

    Raises :class:`XtBuildError` when a piece cannot be made. ``Built.valid`` reports the
    final BRepCheck verdict.
    """
    b = BRep_Builder()
    out = Built(shape=None)
    for node, q in xbody.vertices.items():
        v = TopoDS_Vertex()
        b.MakeVertex(v, _p(q), max(TOL, xbody.vertex_tolerance.get(node, 0.0)))
        out.vertices[node] = v
    _pin_seams(xbody)
    frames = _ring_frames(xbody)
    for node, xe in xbody.edges.items():
        out.edges[node] = _make_edge(b, xe, xbody.vertices, out.vertices, out.notes, frames.get(node))
    shell = TopoDS_Shell()
    b.MakeShell(shell)
    filled = 0
    for xf in xbody.faces:
        filled += _make_face(b, xf, out)
        b.Add(shell, out.faces[xf.node])
    if filled:
        out.notes.append(f"{filled} blend face(s) rebuilt as filling surfaces on their boundary")
    solid = TopoDS_Solid()
    b.MakeSolid(solid)
    b.Add(solid, shell)
    BRepLib.OrientClosedSolid_s(solid)
    if BRepCheck_Analyzer(solid).IsValid():
        out.shape, out.valid = solid, True
    else:
        _repaired(solid, out)
    if not out.valid:
        _sewn(out, sewing_tolerance(xbody))
    if out.valid:
        check_faces(out)
    else:
        out.faults = invalid_report(out.shape, _labeller(out))
    return out


def sewing_tolerance(xbody: Any) -> float:
    """How far apart (mm) sewing may join boundaries: the file's own largest vertex tolerance,
    at least 10× the build tolerance and at most 0.1 mm (a wider gap is a fault, not noise)."""
    own = max(xbody.vertex_tolerance.values(), default=0.0)
    return min(max(10 * TOL, own), 0.1)


def _sewn(out: Built, tol: float) -> None:
    """The last repair: sew the faces at ``tol`` (mm) into one shell, make it a solid and
    ShapeFix it again; every built entity follows to its sewn self. Leaves ``out`` as it was
    when sewing does not give one closed shell that makes a valid solid."""
    sew = BRepBuilderAPI_Sewing(tol)
    exp = TopExp_Explorer(out.shape, TopAbs_FACE)
    while exp.More():
        sew.Add(exp.Current())
        exp.Next()
    sew.Perform()
    shells = []
    exp = TopExp_Explorer(sew.SewedShape(), TopAbs_SHELL)
    while exp.More():
        shells.append(exp.Current())
        exp.Next()
    if len(shells) != 1 or free_edges(shells[0]):
        return  # pieces, or still open: sewing did not close it
    b = BRep_Builder()
    solid = TopoDS_Solid()
    b.MakeSolid(solid)
    b.Add(solid, shells[0])
    BRepLib.OrientClosedSolid_s(solid)
    saved = (dict(out.faces), dict(out.edges), dict(out.vertices), out.context, out.shape)
    for table in (out.faces, out.edges, out.vertices):
        for node, s in list(table.items()):
            if sew.IsModifiedSubShape(s):
                table[node] = sew.ModifiedSubShape(s)
    _repaired(solid, out)
    if out.valid:
        out.context = None  # the tables already hold the final entities
        out.notes.append(f"faces sewn at {tol:.3g} mm (the last repair)")
        return
    out.faces, out.edges, out.vertices, out.context, out.shape = saved
    out.valid = False


def _labeller(out: Built) -> Any:
    """A sub-shape's name for messages: its XT node where it traces to one."""

    def label(s: TopoDS_Shape) -> str:
        for what, table in (("face", out.faces), ("edge", out.edges), ("vertex", out.vertices)):
            for node, t in table.items():
                if t.IsSame(s):
                    return f"{what} {node}"
        return "an entity the repair made"

    return label


def check_faces(out: Built) -> None:
    """Raise :class:`XtBuildError` if a face is not where its boundary says it is.

    Every face's boundary must lie in its surface's parameter range (see
    :func:`_check_in_domain`), and a rebuilt blend face must stay near its boundary.

    A blend lies within a ball's reach of its edges; a surface that does not fit the XT
    boundary gives a face far larger than it (BRepCheck does not see that), which would
    corrupt every size-relative tolerance downstream.
    """

    for node in out.blends:
        f = out.faces[node]
        fb = np.array(tight_bbox(f))
        boxes = []
        exp = TopExp_Explorer(f, TopAbs_EDGE)
        while exp.More():
            boxes.append(tight_bbox(exp.Current()))
            exp.Next()
        if not boxes or not np.all(np.isfinite(fb)):
            raise XtBuildError(f"blend face {node} could not be rebuilt")
        eb = np.array(boxes)
        lo, hi = eb[:, :3].min(axis=0), eb[:, 3:].max(axis=0)
        slack = 0.5 * float(np.linalg.norm(hi - lo)) + 1e-3
        if np.any(fb[:3] < lo - slack) or np.any(fb[3:] > hi + slack):
            raise XtBuildError(f"blend face {node} does not fit its boundary when rebuilt")
    for node, f in out.faces.items():
        _check_in_domain(node, f)


def _check_in_domain(node: int, f: Any, samples: int = 9) -> None:
    """A face's parameter-space boundary must stay inside its surface's parameter range in
    every direction that is not periodic (BRepCheck does not look; the face would then cover
    a wrong region while looking valid). The pcurves are sampled: ``BRepTools.UVBounds``
    clips to the surface's range and would hide it."""
    face = TopoDS.Face(f)
    surf = BRep_Tool.Surface_s(face)
    u0, u1, v0, v1 = surf.Bounds()
    on: list[tuple[float, float]] = []
    exp = TopExp_Explorer(face, TopAbs_EDGE)
    while exp.More():
        e = TopoDS.Edge(exp.Current())
        c2 = BRep_Tool.CurveOnSurface_s(e, face, 0.0, 0.0)
        if c2 is not None:
            a, b = BRep_Tool.Range_s(e, face)
            for t in np.linspace(a, b, samples):
                q = c2.Value(float(t))
                on.append((q.X(), q.Y()))
        exp.Next()
    if not on:
        return
    uv = np.array(on)
    for k, (lo, hi, periodic) in enumerate(((u0, u1, surf.IsUPeriodic()), (v0, v1, surf.IsVPeriodic()))):
        # a projection may overshoot the edge of the range a little; a face on the wrong
        # region overshoots by a large share of it
        slack = 1e-2 * (hi - lo) if math.isfinite(hi - lo) else 0.0
        if not periodic and (uv[:, k].min() < lo - slack or uv[:, k].max() > hi + slack):
            raise XtBuildError(f"face {node}: its boundary runs off its surface ({'uv'[k]})")


def centre(s: TopoDS_Shape) -> np.ndarray:
    """Centre of mass of a face (area), edge (length) or vertex (its point), mm."""

    if s.ShapeType() == TopAbs_VERTEX:
        q = BRep_Tool.Pnt_s(TopoDS.Vertex(s))
        return np.array([q.X(), q.Y(), q.Z()])
    g = GProp_GProps()
    if s.ShapeType() == TopAbs_FACE:
        BRepGProp.SurfaceProperties_s(s, g)
    else:
        BRepGProp.LinearProperties_s(s, g)
    c = g.CentreOfMass()
    return np.array([c.X(), c.Y(), c.Z()])


def trace_split_edges(built: Built, col: list[Any]) -> None:
    """Edges a repair split (a seam added across them): every piece is traced to the XT edge."""

    def final_edges(shape: TopoDS_Shape, depth: int = 0) -> list[Any]:
        if built.context is not None and depth < 8:
            value = built.context.Value(shape)
            if not value.IsSame(shape):
                shape = value
                if shape.ShapeType() == TopAbs_EDGE:
                    return final_edges(shape, depth + 1)
        if shape.ShapeType() == TopAbs_EDGE:
            return [shape]
        out = []
        exp = TopExp_Explorer(shape, TopAbs_EDGE)
        while exp.More():
            out += final_edges(exp.Current(), depth + 1)
            exp.Next()
        return out

    placed = {node for node in col if node is not None}
    pieces = {}
    for node, s in built.edges.items():
        if node in placed:
            continue
        for k, piece in enumerate(final_edges(built.before.get((id(built.edges), node), s))):
            pieces[(node, k)] = piece
    for (node, _), i in entity_positions(built.shape, pieces).items():
        if col[i] is None:
            col[i] = node


def match_by_surface(built: Built, col: list[Any], faces: list[Any]) -> None:
    """Faces a repair rebuilt: the XT face whose surface the kernel face lies on.

    First by identity (the repair kept the surface object, perhaps wrapped in a trimmed
    surface), then by geometry: the same surface class, and a point inside the kernel face
    lying on the XT face's surface; a geometric match must be unique among the free faces.
    """
    placed = {node for node in col if node is not None}
    free = {node: s for node, s in built.surfaces.items() if node not in placed}
    by_id = {id(s): node for node, s in free.items()}
    pending = []
    for i, f in enumerate(faces):
        if col[i] is not None:
            continue
        surf = BRep_Tool.Surface_s(TopoDS.Face(f))
        while isinstance(surf, Geom_RectangularTrimmedSurface) and id(surf) not in by_id:
            surf = surf.BasisSurface()  # a repair may wrap the surface it was given
        node = by_id.pop(id(surf), None)
        if node is not None:
            col[i] = node
            free.pop(node)
        else:
            pending.append((i, surf))
    for i, surf in pending:
        u0, u1, v0, v1 = BRepTools.UVBounds_s(TopoDS.Face(faces[i]))
        q = surf.Value(0.5 * (u0 + u1), 0.5 * (v0 + v1))
        hits = []
        for node, s in free.items():
            if type(s) is not type(surf) or isinstance(s, Geom_OffsetSurface):
                continue
            proj = GeomAPI_ProjectPointOnSurf(q, s)
            if proj.NbPoints() and proj.LowerDistance() < 1e-3:
                hits.append(node)
        if len(hits) == 1:
            col[i] = hits[0]
            free.pop(hits[0])
