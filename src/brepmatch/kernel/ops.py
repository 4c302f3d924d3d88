"""Modelling operations for the variation generator, each returning the new shape and the
operation's history (a ``modified(sub_shape) -> list`` function). Points and vectors are
numpy-like (3,) in mm. Failures raise :class:`OpFailed` with a short reason.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from OCP.BOPAlgo import BOPAlgo_CheckerSI, BOPAlgo_GlueOff
from OCP.BRep import BRep_Builder
from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Surface
from OCP.BRepAlgoAPI import BRepAlgoAPI_Common, BRepAlgoAPI_Cut, BRepAlgoAPI_Defeaturing, BRepAlgoAPI_Fuse
from OCP.BRepBuilderAPI import (
    BRepBuilderAPI_Copy,
    BRepBuilderAPI_MakeEdge,
    BRepBuilderAPI_MakeFace,
    BRepBuilderAPI_MakePolygon,
    BRepBuilderAPI_MakeSolid,
    BRepBuilderAPI_MakeWire,
    BRepBuilderAPI_Transform,
)
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepFilletAPI import BRepFilletAPI_MakeChamfer, BRepFilletAPI_MakeFillet
from OCP.BRepGProp import BRepGProp
from OCP.BRepOffset import BRepOffset_MakeOffset, BRepOffset_Skin
from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox, BRepPrimAPI_MakeCylinder, BRepPrimAPI_MakePrism
from OCP.collections import IndexedDataMap_TopoDS_Shape_List_TopoDS_Shape_TopTools_ShapeMapHasher as Ancestors
from OCP.collections import List_TopoDS_Shape
from OCP.GC import GC_MakeCircle
from OCP.GeomAbs import GeomAbs_CurveType, GeomAbs_Intersection, GeomAbs_SurfaceType
from OCP.gp import gp_Ax2, gp_Circ, gp_Dir, gp_Pln, gp_Pnt, gp_Trsf, gp_Vec
from OCP.GProp import GProp_GProps
from OCP.ShapeUpgrade import ShapeUpgrade_UnifySameDomain
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE, TopAbs_SHELL, TopAbs_SOLID, TopAbs_VERTEX
from OCP.TopExp import TopExp, TopExp_Explorer
from OCP.TopoDS import TopoDS, TopoDS_Compound

from brepmatch.kernel.history import shape_map

if TYPE_CHECKING:
    from collections.abc import Callable

    from OCP.TopoDS import TopoDS_Edge, TopoDS_Shape

FUZZY = 1e-5  # mm: booleans treat gaps this small as contact


class OpFailed(Exception):
    """The kernel refused or botched an operation."""


#: a point or direction: three numbers (mm where it is a point)
Vector = np.ndarray | Sequence[float]


def _pnt(p: Vector) -> gp_Pnt:
    return gp_Pnt(float(p[0]), float(p[1]), float(p[2]))


def _dir(d: Vector) -> gp_Dir:
    return gp_Dir(float(d[0]), float(d[1]), float(d[2]))


def _vec(v: Vector) -> gp_Vec:
    return gp_Vec(float(v[0]), float(v[1]), float(v[2]))


def _listed(fn: Callable[..., Any]) -> Any:
    def modified(s: TopoDS_Shape) -> Any:
        return list(fn(s))

    return modified


def built_boolean(cls: type[Any], a: TopoDS_Shape, b: TopoDS_Shape, fuzzy: float = FUZZY) -> Any:
    """The boolean ``cls`` (a ``BRepAlgoAPI_*`` class) of ``a`` and ``b``, built on one thread,
    gaps under ``fuzzy`` mm treated as contact (0: the kernel's own 1e-7 mm), and never touching
    its arguments: a destructive boolean raises their tolerances, and the next operation on the
    same shapes then answers differently."""
    op = cls()
    args, tools = List_TopoDS_Shape(), List_TopoDS_Shape()
    args.Append(a)
    tools.Append(b)
    op.SetArguments(args)
    op.SetTools(tools)
    if fuzzy > 0:
        op.SetFuzzyValue(fuzzy)
    op.SetGlue(BOPAlgo_GlueOff)
    op.SetNonDestructive(True)
    op.SetRunParallel(False)
    op.Build()
    return op


def _boolean(cls: type[Any], a: TopoDS_Shape, b: TopoDS_Shape) -> TopoDS_Shape:
    op = built_boolean(cls, a, b)
    if not op.IsDone() or op.Shape().IsNull():
        raise OpFailed(f"{cls.__name__.removeprefix('BRepAlgoAPI_').lower()} failed")
    return op.Shape(), _listed(op.Modified)


def fuse(a: TopoDS_Shape, b: TopoDS_Shape) -> TopoDS_Shape:
    """Boolean union; returns (shape, modified)."""
    return _boolean(BRepAlgoAPI_Fuse, a, b)


def cut(a: TopoDS_Shape, b: TopoDS_Shape) -> TopoDS_Shape:
    """Boolean difference a − b; returns (shape, modified)."""
    return _boolean(BRepAlgoAPI_Cut, a, b)


def common(a: TopoDS_Shape, b: TopoDS_Shape) -> TopoDS_Shape:
    """Boolean intersection; returns (shape, modified)."""
    return _boolean(BRepAlgoAPI_Common, a, b)


def compound(*shapes: Any) -> TopoDS_Shape:
    """One compound holding the shapes (sub-shapes stay the same)."""

    c = TopoDS_Compound()
    b = BRep_Builder()
    b.MakeCompound(c)
    for s in shapes:
        b.Add(c, s)
    return c


def box(corner: Vector, size: Vector) -> TopoDS_Shape:
    """Axis-aligned box solid from ``corner`` with sides ``size`` (3,)."""

    return BRepPrimAPI_MakeBox(_pnt(corner), float(size[0]), float(size[1]), float(size[2])).Shape()


def planar_faces_at(shape: TopoDS_Shape, normal: Vector, offset: float, tol: float) -> list[Any]:
    """Faces of ``shape`` lying in the plane {x : x·normal = offset} (within ``tol`` mm)."""

    n = np.asarray(normal, float)
    out, ex = [], TopExp_Explorer(shape, TopAbs_FACE)
    while ex.More():
        face = TopoDS.Face(ex.Current())
        a = BRepAdaptor_Surface(face)
        if a.GetType() == GeomAbs_SurfaceType.GeomAbs_Plane:
            pl = a.Plane()
            d = pl.Axis().Direction()
            loc = pl.Location()
            dn = np.array([d.X(), d.Y(), d.Z()])
            if abs(abs(dn @ n) - 1) < 1e-9 and abs(np.array([loc.X(), loc.Y(), loc.Z()]) @ n - offset) < tol:
                out.append(face)
        ex.Next()
    return out


def unify(shape: TopoDS_Shape) -> TopoDS_Shape:
    """Merge faces lying on one surface and edges on one curve; returns (shape, modified)."""
    u = ShapeUpgrade_UnifySameDomain(shape, True, True, True)
    u.Build()
    hist = u.History()
    return u.Shape(), _listed(hist.Modified)


def prism(shape: TopoDS_Shape, vector: Vector) -> TopoDS_Shape:
    """Sweep a face (or any shape) along ``vector``; returns (solid, top) where ``top(s)`` is
    the image at the far end of a sub-shape ``s`` of the swept shape."""
    mk = BRepPrimAPI_MakePrism(shape, _vec(vector), True)
    mk.Build()
    if not mk.IsDone():
        raise OpFailed("prism failed")
    return mk.Shape(), mk.LastShape


def cylinder(base: Vector, axis: Vector, radius: float, height: float) -> TopoDS_Shape:
    """Solid cylinder from ``base`` along unit ``axis``; returns the solid."""
    if radius <= 0 or height <= 0:
        raise OpFailed("degenerate cylinder")
    return BRepPrimAPI_MakeCylinder(gp_Ax2(_pnt(base), _dir(axis)), float(radius), float(height)).Shape()


def sketch_axes(normal: Vector) -> tuple[np.ndarray, np.ndarray]:
    """The unit in-plane axes (x, y) :func:`sketch_face` lays a sketch out in (angle 0 = x)."""
    n = np.asarray(normal, float)
    n = n / np.linalg.norm(n)
    ref = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(n, ref)
    x /= np.linalg.norm(x)
    return x, np.cross(n, x)


def sketch_face(
    centre: Vector, normal: Vector, kind: str, size: float, aspect: float = 1.0, angle: float = 0.0
) -> TopoDS_Shape:
    """A planar face in the plane through ``centre`` with ``normal``: ``circle`` (radius
    ``size``), ``rectangle`` (half-sides size and size·aspect) or ``hexagon`` (circumradius)."""
    n = np.asarray(normal, float)
    n = n / np.linalg.norm(n)
    x, y = sketch_axes(n)
    c = np.asarray(centre, float)
    if kind == "circle":
        circ = gp_Circ(gp_Ax2(_pnt(c), _dir(n), _dir(x)), float(size))
        edge = BRepBuilderAPI_MakeEdge(GC_MakeCircle(circ).Value()).Edge()
        wire = BRepBuilderAPI_MakeWire(edge).Wire()
        face = BRepBuilderAPI_MakeFace(gp_Pln(_pnt(c), _dir(n)), wire, True)
    else:
        if kind == "rectangle":
            corners = [(size, size * aspect), (-size, size * aspect), (-size, -size * aspect), (size, -size * aspect)]
        elif kind == "hexagon":
            corners = [(size * math.cos(k * math.pi / 3), size * math.sin(k * math.pi / 3)) for k in range(6)]
        else:
            raise ValueError(kind)
        ca, sa = math.cos(angle), math.sin(angle)
        poly = BRepBuilderAPI_MakePolygon()
        for u, v in corners:
            ru, rv = ca * u - sa * v, sa * u + ca * v
            poly.Add(_pnt(c + ru * x + rv * y))
        poly.Close()
        face = BRepBuilderAPI_MakeFace(poly.Wire(), True)
    if not face.IsDone():
        raise OpFailed("sketch face failed")
    return face.Face()


def _round_edges(maker: Any, shape: TopoDS_Shape, edges: list[Any], size: float, name: str) -> Any:
    mk = maker(shape)
    for e in edges:
        mk.Add(float(size), e)
    try:
        mk.Build()
    except Exception as exc:  # noqa: BLE001 - the kernel throws on impossible roundings
        raise OpFailed(f"{name} failed ({type(exc).__name__})") from None
    if not mk.IsDone():
        raise OpFailed(f"{name} failed")
    return mk.Shape(), _listed(mk.Modified)


def fillet(shape: TopoDS_Shape, edges: list[Any], radius: float) -> TopoDS_Shape:
    """Round edges (and their tangent chains) with ``radius``; returns (shape, modified)."""
    return _round_edges(BRepFilletAPI_MakeFillet, shape, edges, radius, "fillet")


def chamfer(shape: TopoDS_Shape, edges: list[Any], distance: float) -> TopoDS_Shape:
    """Chamfer edges by ``distance``; returns (shape, modified)."""
    return _round_edges(BRepFilletAPI_MakeChamfer, shape, edges, distance, "chamfer")


def defeature(shape: TopoDS_Shape, faces: list[Any]) -> TopoDS_Shape:
    algo = BRepAlgoAPI_Defeaturing()
    algo.SetShape(shape)
    for f in faces:
        algo.AddFaceToRemove(f)
    algo.SetRunParallel(False)
    algo.SetToFillHistory(True)
    algo.Build()
    if not algo.IsDone() or algo.Shape().IsNull():
        raise OpFailed("defeaturing failed")
    return algo.Shape(), _listed(algo.Modified)


def offset_faces(shape: TopoDS_Shape, faces: list[Any], distances: list[float]) -> TopoDS_Shape:
    """Move ``faces`` (sub-shapes of ``shape``) along their material normals by ``distances``
    (mm; positive adds material), every other face staying on its surface: the neighbours
    stretch or shrink to meet them, as a direct-editing "offset face" does. Returns (shape,
    modified); every sub-shape is rebuilt, so ``modified`` maps faces and edges through the
    offset's images and a vertex to the one vertex its edges' images share."""

    mk = BRepOffset_MakeOffset()
    mk.Initialize(shape, 0.0, 1e-6, BRepOffset_Skin, False, False, GeomAbs_Intersection, False, False)
    for f, d in zip(faces, distances):
        mk.SetOffsetOnFace(TopoDS.Face(f), float(d))
    mk.MakeOffsetShape()
    if not mk.IsDone() or mk.Shape().IsNull():
        raise OpFailed(f"offset failed ({mk.Error().name.removeprefix('BRepOffset_')})")
    images = (mk.OffsetFacesFromShapes(), mk.OffsetEdgesFromShapes())
    ancestors = Ancestors()
    TopExp.MapShapesAndAncestors_s(shape, TopAbs_VERTEX, TopAbs_EDGE, ancestors)

    def image(s: TopoDS_Shape) -> list[Any]:
        for im in images:
            if im.HasImage(s):
                out = List_TopoDS_Shape()
                im.LastImage(s, out)
                return list(out)
        return []

    def modified(s: TopoDS_Shape) -> list[Any]:
        if s.ShapeType() != TopAbs_VERTEX:
            return image(s)
        if not ancestors.Contains(s):
            return []
        shared: list[Any] | None = None
        for e in ancestors.FindFromKey(s):
            ends = [v for img in image(e) for v in _vertices(img)]
            shared = ends if shared is None else [v for v in shared if any(v.IsSame(w) for w in ends)]
        return shared[:1] if shared and _distinct(shared) == 1 else []

    return _as_solid(mk.Shape()), modified


def _as_solid(shape: TopoDS_Shape) -> TopoDS_Shape:
    """The solid of a closed shell (what an offset of a solid's skin returns); a solid as is."""

    if solid_count(shape):
        return shape
    ex = TopExp_Explorer(shape, TopAbs_SHELL)
    if not ex.More():
        raise OpFailed("offset gave no shell")
    mk = BRepBuilderAPI_MakeSolid(TopoDS.Shell(ex.Current()))
    if not mk.IsDone() or volume(mk.Solid()) <= 0:
        raise OpFailed("offset result is not a closed solid")
    return mk.Solid()


def _vertices(shape: TopoDS_Shape) -> list[Any]:

    out, ex = [], TopExp_Explorer(shape, TopAbs_VERTEX)
    while ex.More():
        out.append(ex.Current())
        ex.Next()
    return out


def _distinct(shapes: list[Any]) -> int:
    """How many different sub-shapes (``IsSame``) the list holds."""
    seen: list[Any] = []
    for s in shapes:
        if not any(s.IsSame(t) for t in seen):
            seen.append(s)
    return len(seen)


def translate(shape: TopoDS_Shape, vector: Vector) -> TopoDS_Shape:
    t = gp_Trsf()
    t.SetTranslation(_vec(vector))
    mk = BRepBuilderAPI_Transform(shape, t, True)
    return mk.Shape(), _listed(mk.Modified)


def scale(shape: TopoDS_Shape, factor: float) -> TopoDS_Shape:
    """``shape`` scaled by ``factor`` about the origin, as a new shape with the same topology
    in the same order (every sub-shape copied); returns the shape."""
    t = gp_Trsf()
    t.SetScale(gp_Pnt(0.0, 0.0, 0.0), float(factor))
    return BRepBuilderAPI_Transform(shape, t, True).Shape()


def copy(shape: TopoDS_Shape) -> TopoDS_Shape:
    """A deep copy (new sub-shapes, copied geometry), so edits can never alter ``shape``;
    returns (copy, modified)."""

    mk = BRepBuilderAPI_Copy(shape, True, False)
    return mk.Shape(), _listed(mk.Modified)


def volume(shape: TopoDS_Shape) -> float:
    p = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, p)
    return p.Mass()


def solid_count(shape: TopoDS_Shape) -> int:
    n, ex = 0, TopExp_Explorer(shape, TopAbs_SOLID)
    while ex.More():
        n += 1
        ex.Next()
    return n


def self_intersects(shape: TopoDS_Shape) -> bool:
    """True when faces of ``shape`` cut through each other (the boolean argument check; BRepCheck
    does not look for this)."""

    check = BOPAlgo_CheckerSI()
    args = List_TopoDS_Shape()
    args.Append(shape)
    check.SetArguments(args)
    check.SetRunParallel(False)
    check.Perform()
    return bool(check.HasErrors())


def is_valid(shape: TopoDS_Shape) -> bool:
    return BRepCheck_Analyzer(shape).IsValid()


def first_vertex(edge: TopoDS_Edge) -> TopoDS_Shape:
    """The first vertex of ``edge`` (a circle's own vertex)."""
    return TopExp.FirstVertex_s(TopoDS.Edge(edge))


def cylinder_parts(cyl_solid: TopoDS_Shape) -> tuple[object, dict[Any, Any]]:
    """The lateral face of a primitive cylinder (from :func:`cylinder`) and its edges by role:
    ``"bottom"`` and ``"top"`` circles (in order along the axis) and the ``"seam"``."""
    lateral = _lateral_face(cyl_solid)
    axis = np.array(BRepAdaptor_Surface(lateral).Cylinder().Axis().Direction().Coord())
    em = shape_map(lateral, "edges")
    circles, rims = [], {}
    for i in range(1, em.Extent() + 1):
        e = em.FindKey(i)
        c = BRepAdaptor_Curve(TopoDS.Edge(e))
        if c.GetType() == GeomAbs_CurveType.GeomAbs_Circle:
            circles.append((float(np.dot(c.Circle().Location().Coord(), axis)), i, e))
        else:
            rims["seam"] = e
    if len(circles) == 2:
        circles.sort(key=lambda t: (t[0], t[1]))
        rims["bottom"], rims["top"] = circles[0][2], circles[1][2]
    return lateral, rims


def _lateral_face(cyl_solid: TopoDS_Shape) -> TopoDS_Shape:
    ex = TopExp_Explorer(cyl_solid, TopAbs_FACE)
    while ex.More():
        face = TopoDS.Face(ex.Current())
        if BRepAdaptor_Surface(face).GetType() == GeomAbs_SurfaceType.GeomAbs_Cylinder:
            return face
        ex.Next()
    raise OpFailed("cylinder without a lateral face")
