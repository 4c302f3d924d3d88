"""From an XT node graph to plain data: topology, geometry records in mm, and attributes.

Conventions (XT Format Reference, "Model structure"), checked on the sample files: an edge
runs along its curve's natural direction times the curve's ``sense``; ``EDGE.fin`` is the
edge's positive fin; a fin ends at ``FIN.vertex`` and starts where its ``backward`` fin ends;
a face's normal is its surface's natural normal times the surface's and the face's senses.
XT lengths are metres; every length here is converted to millimetres.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from brepmatch.kernel import xt_records as R
from brepmatch.loading.xt.parser import Node, XtFile, XtFormatError

#: millimetres per XT unit (metre)
MM = 1000.0


@dataclass
class XtFace:
    node: int
    surface: R.Surface
    reversed: bool
    #: loops, each a list of (edge node, forward?) in loop order
    loops: list[list[tuple[int, bool]]]


@dataclass
class XtEdge:
    node: int
    curve: R.Curve | None
    start: int | None  # vertex node; None for a ring edge with no vertex
    end: int | None


@dataclass
class XtBody:
    """One solid body: its faces, edges and vertices (by XT node index) and their attributes."""

    faces: list[XtFace]
    edges: dict[int, XtEdge]
    vertices: dict[int, np.ndarray]  # node -> point (mm)
    vertex_tolerance: dict[int, float]
    attributes: dict[int, dict[str, object]] = field(default_factory=dict)
    #: vertices of vertex loops (no edge): the kernel represents them on degenerate edges
    isolated: list[int] = field(default_factory=list)
    #: the BODY node
    node: int = 1

    def counts(self) -> dict[str, int]:
        return {"faces": len(self.faces), "edges": len(self.edges), "vertices": len(self.vertices)}


def _v(x: Any) -> np.ndarray:
    if any(c is None for c in x):
        raise XtFormatError("unset vector in geometry")
    return np.array(x, dtype=float)


def _nurbs_curve(x: XtFile, n: Node, dim_space: int) -> R.BSplineCurve:
    verts = np.array(x.node(n["bspline_vertices"], expect="BSPLINE_VERTICES")["vertices"], dtype=float)
    vdim = int(n["vertex_dim"])
    rational = bool(n["rational"])
    verts = verts.reshape(-1, vdim)
    weights = None
    if rational:
        weights = verts[:, -1].copy()
        verts = verts[:, :-1] / weights[:, None]
    if dim_space == 3:
        verts = verts * MM
    nk = int(n["n_knots"])  # the arrays may hold unused slots past n_knots
    mults = [int(m) for m in x.node(n["knot_mult"], expect="KNOT_MULT")["mult"][:nk]]
    knots = [float(k) for k in x.node(n["knots"], expect="KNOT_SET")["knots"][:nk]]
    return R.BSplineCurve(
        degree=int(n["degree"]), poles=verts, weights=weights, knots=knots, mults=mults, periodic=bool(n["periodic"])
    )


def _nurbs_surface(x: XtFile, n: Node, sensed: dict[str, Any]) -> R.BSplineSurface:
    verts = np.array(x.node(n["bspline_vertices"], expect="BSPLINE_VERTICES")["vertices"], dtype=float)
    vdim = int(n["vertex_dim"])
    nu, nv = int(n["n_u_vertices"]), int(n["n_v_vertices"])
    if verts.size != nu * nv * vdim:
        raise XtFormatError("B-surface vertex count does not match its size")
    verts = verts.reshape(nu, nv, vdim)
    weights = None
    if n["rational"]:
        weights = verts[:, :, -1].copy()
        verts = verts[:, :, :-1] / weights[:, :, None]
    nku, nkv = int(n["n_u_knots"]), int(n["n_v_knots"])
    return R.BSplineSurface(
        u_degree=int(n["u_degree"]),
        v_degree=int(n["v_degree"]),
        poles=verts * MM,
        weights=weights,
        u_knots=[float(k) for k in x.node(n["u_knots"])["knots"][:nku]],
        v_knots=[float(k) for k in x.node(n["v_knots"])["knots"][:nkv]],
        u_mults=[int(m) for m in x.node(n["u_knot_mult"])["mult"][:nku]],
        v_mults=[int(m) for m in x.node(n["v_knot_mult"])["mult"][:nkv]],
        u_periodic=bool(n["u_periodic"]),
        v_periodic=bool(n["v_periodic"]),
        **sensed,
    )


def _intersection(x: XtFile, n: Node, sensed: dict[str, Any]) -> R.Intersection:
    chart = x.node(n["chart"], expect="CHART")
    surfaces: list[R.Surface] = []
    for sp in n["surface"]:
        try:
            surfaces.append(surface_record(x, sp))
        except XtFormatError:
            surfaces.append(R.Unsupported())
    return R.Intersection(
        points=np.array([p for p in chart["hvec"]], dtype=float) * MM,
        surfaces=surfaces,
        start=_limit_point(x, n["start"]),
        end=_limit_point(x, n["end"]),
        **sensed,
    )


def _sp_curve(x: XtFile, n: Node, sensed: dict[str, Any]) -> R.SpCurve:
    bc = x.node(n["b_curve"], expect="B_CURVE")
    return R.SpCurve(
        surface=surface_record(x, n["surface"]),
        curve2d=_nurbs_curve(x, x.node(bc["nurbs"], expect="NURBS_CURVE"), 2),
        curve2d_reversed=bc["sense"] == "-",
        **sensed,
    )


def _trimmed(x: XtFile, n: Node, sensed: dict[str, Any]) -> R.Trimmed:
    basis = curve_record(x, n["basis_curve"])
    # a trimmed curve runs along its basis as the basis is sensed: on a reversed basis its
    # parameters decrease from parm_1 to parm_2
    sensed = {**sensed, "reversed": sensed["reversed"] != basis.reversed}
    return R.Trimmed(basis=basis, parms=(n["parm_1"], n["parm_2"]), **sensed)


#: curve node name -> its record (mm), given the node's sense and type
_CURVES: dict[str, Callable[[XtFile, Node, dict[str, Any]], R.Curve]] = {
    "LINE": lambda x, n, s: R.Line(point=_v(n["pvec"]) * MM, direction=_v(n["direction"]), **s),
    "CIRCLE": lambda x, n, s: R.Circle(
        centre=_v(n["centre"]) * MM, normal=_v(n["normal"]), x_axis=_v(n["x_axis"]), radius=n["radius"] * MM, **s
    ),
    "ELLIPSE": lambda x, n, s: R.Ellipse(
        centre=_v(n["centre"]) * MM,
        normal=_v(n["normal"]),
        x_axis=_v(n["x_axis"]),
        major=n["major_radius"] * MM,
        minor=n["minor_radius"] * MM,
        **s,
    ),
    "B_CURVE": lambda x, n, s: replace(_nurbs_curve(x, x.node(n["nurbs"], expect="NURBS_CURVE"), 3), **s),
    "TRIMMED_CURVE": _trimmed,
    "SP_CURVE": _sp_curve,
    "INTERSECTION": _intersection,
}


def _sensed(n: Node) -> dict[str, Any]:
    return {"reversed": n.get("sense") == "-", "type": n.name}


def curve_record(x: XtFile, index: int) -> R.Curve:
    """A curve node as a record in mm, in its natural direction, with ``reversed``."""
    n = x.node(index)
    make = _CURVES.get(n.name)
    if make is None:
        raise XtFormatError(f"curve type {n.name} is not supported")
    return make(x, n, _sensed(n))


def _limit_point(x: XtFile, index: int) -> np.ndarray | None:
    if not index:
        return None
    lim = x.node(index, expect="LIMIT")
    h = lim["hvec"]
    return np.array(h[0], dtype=float) * MM if h else None


def _frame(n: Node, at: str) -> dict[str, Any]:
    """A placed analytic surface's frame: its point (mm), axis and x axis."""
    return {at: _v(n["pvec" if at == "point" else "centre"]) * MM, "axis": _v(n["axis"]), "x_axis": _v(n["x_axis"])}


def _constant_blend(n: Node) -> bool:
    """A rolling-ball blend of constant radius (the envelope of a ball whose centre runs along
    the spine: a pipe of that radius round the spine)."""
    r = n["range"]
    return n["blend_type"] == "R" and bool(n["spine"]) and r[0] is not None and abs(abs(r[0]) - abs(r[1])) < 1e-12


def _blend(x: XtFile, n: Node, s: dict[str, Any]) -> R.Surface:
    if _constant_blend(n):
        return R.Pipe(spine=curve_record(x, n["spine"]), radius=abs(n["range"][0]) * MM, **s)
    return R.Unsupported(**s)


#: surface node name -> its record (mm), given the node's sense and type
_SURFACES: dict[str, Callable[[XtFile, Node, dict[str, Any]], R.Surface]] = {
    "PLANE": lambda x, n, s: R.Plane(point=_v(n["pvec"]) * MM, normal=_v(n["normal"]), x_axis=_v(n["x_axis"]), **s),
    "CYLINDER": lambda x, n, s: R.Cylinder(**_frame(n, "point"), radius=n["radius"] * MM, **s),
    "CONE": lambda x, n, s: R.Cone(
        **_frame(n, "point"), radius=n["radius"] * MM, sin=n["sin_half_angle"], cos=n["cos_half_angle"], **s
    ),
    "SPHERE": lambda x, n, s: R.Sphere(**_frame(n, "centre"), radius=n["radius"] * MM, **s),
    "TORUS": lambda x, n, s: R.Torus(
        **_frame(n, "centre"), major=n["major_radius"] * MM, minor=n["minor_radius"] * MM, **s
    ),
    "B_SURFACE": lambda x, n, s: _nurbs_surface(x, x.node(n["nurbs"], expect="NURBS_SURF"), s),
    "OFFSET_SURF": lambda x, n, s: R.Offset(basis=surface_record(x, n["surface"]), offset=n["offset"] * MM, **s),
    "SWEPT_SURF": lambda x, n, s: R.Swept(section=curve_record(x, n["section"]), direction=_v(n["sweep"]), **s),
    "SPUN_SURF": lambda x, n, s: R.Spun(
        profile=curve_record(x, n["profile"]), point=_v(n["base"]) * MM, axis=_v(n["axis"]), **s
    ),
    "BLENDED_EDGE": _blend,
}


def surface_record(x: XtFile, index: int) -> R.Surface:
    """A surface node as a record in mm, with ``reversed`` from its sense. Other procedural
    blends (variable radius, BLEND_BOUND) and the rest are ``unsupported``: rebuilt from their
    boundary."""
    n = x.node(index)
    make = _SURFACES.get(n.name)
    return make(x, n, _sensed(n)) if make is not None else R.Unsupported(**_sensed(n))


def _fin_start(x: XtFile, fin: Node) -> int | None:
    back = x.node(fin["backward"], expect="FIN")
    return back["vertex"] or None


def _string_of(x: XtFile, index: int) -> Any:
    n = x.node(index)
    if n.name == "CHAR_VALUES":
        return n["values"]
    if n.name == "UNICODE_VALUES":
        return "".join(chr(int(c)) for c in n["values"])
    vals = n.get("values")
    if isinstance(vals, list) and len(vals) == 1:
        return vals[0]
    return vals


def attributes(x: XtFile) -> dict[int, dict[str, object]]:
    """String, number and list attributes by owner node: ``{owner: {name: value}}``."""
    out: dict[int, dict[str, object]] = {}
    for a in x.of_type("ATTRIBUTE"):
        try:
            d = x.node(a["definition"], expect="ATTRIB_DEF")
            name = x.node(d["identifier"], expect="ATT_DEF_ID")["string"]
        except XtFormatError:
            continue
        values = [_string_of(x, p) for p in a["fields"] if p]
        out.setdefault(a["owner"], {})[name] = values[0] if len(values) == 1 else values
    return out


def body(x: XtFile) -> XtBody:
    """The file's one solid body; raises :class:`XtFormatError` for none, several, or a broken graph."""
    found = bodies(x)
    if len(found) > 1:
        raise XtFormatError(f"{len(found)} bodies in the file; one solid was expected")
    return found[0]


def _face_body(x: XtFile, face: Node) -> int:
    shell = x.node(face["shell"], expect="SHELL")
    return int(x.node(shell["region"], expect="REGION")["body"])


def bodies(x: XtFile) -> list[XtBody]:
    """Every body of the file that has faces, in node order, each with its own faces, edges
    and vertices; raises :class:`XtFormatError` for no such body or a broken graph."""
    owners = {b.index: [] for b in x.of_type("BODY")}  # type: dict[int, list[Node]]
    if not owners:
        raise XtFormatError("no body in the file")
    for fnode in x.of_type("FACE"):
        owner = _face_body(x, fnode)
        if owner not in owners:
            raise XtFormatError(f"face {fnode.index} belongs to node {owner}, which is not a body")
        owners[owner].append(fnode)
    found = [_body(x, index, faces) for index, faces in owners.items() if faces]
    if not found:
        raise XtFormatError("the body has no faces")
    return found


def _loop_fins(
    x: XtFile,
    lp: int,
    edges: dict[int, XtEdge],
    vertices: dict[int, np.ndarray],
    vtol: dict[int, float],
    isolated: list[int],
) -> list[tuple[int, bool]]:
    loop = x.node(lp, expect="LOOP")
    fins = []
    first = loop["fin"]
    fi = first
    guard = 0
    while True:
        fin = x.node(fi, expect="FIN")
        if fin["edge"]:
            fins.append((fin["edge"], fin["sense"] == "+"))
            _add_edge(x, fin["edge"], edges, vertices, vtol)
        elif fin["vertex"]:  # a vertex loop (a cone apex, a sphere pole)
            _add_vertex(x, fin["vertex"], vertices, vtol)
            isolated.append(fin["vertex"])
        fi = fin["forward"]
        guard += 1
        if fi == first:
            return fins
        if guard > 100000 or not fi:
            raise XtFormatError(f"loop {lp} does not close")


def _body(x: XtFile, index: int, face_nodes: list[Node]) -> XtBody:
    faces: list[XtFace] = []
    edges: dict[int, XtEdge] = {}
    vertices: dict[int, np.ndarray] = {}
    vtol: dict[int, float] = {}
    isolated: list[int] = []
    for fnode in face_nodes:
        surf = surface_record(x, fnode["surface"])
        loops = []
        lp = fnode["loop"]
        seen_loops = 0
        while lp:
            fins = _loop_fins(x, lp, edges, vertices, vtol, isolated)
            if fins:
                loops.append(fins)
            lp = x.node(lp, expect="LOOP")["next"]
            seen_loops += 1
            if seen_loops > 100000:
                raise XtFormatError(f"face {fnode.index} has a cyclic loop list")
        reversed_ = (fnode["sense"] == "-") != surf.reversed
        faces.append(XtFace(fnode.index, surf, reversed_, loops))
    return XtBody(faces, edges, vertices, vtol, attributes(x), isolated, index)


def _transform(x: XtFile, index: int) -> np.ndarray:
    """A TRANSFORM node as a 4×4 rigid motion in mm (x' = R x + t, R as written row by row)."""
    t = x.node(index, expect="TRANSFORM")
    r = np.array(t["rotation_matrix"], dtype=float).reshape(3, 3)
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = _v(t["translation_vector"]) * MM
    scale, persp = t["scale"], t["perspective_vector"]
    if scale is not None and abs(float(scale) - 1.0) > 1e-9:
        raise XtFormatError(f"transform {index} scales by {scale}; only rigid instances are read")
    if persp is not None and any(c not in (None, 0.0) for c in persp):
        raise XtFormatError(f"transform {index} is a perspective transform; only rigid instances are read")
    if not np.isfinite(m).all() or np.abs(r @ r.T - np.eye(3)).max() > 1e-6 or np.linalg.det(r) < 0:
        raise XtFormatError(f"transform {index} is not a rotation and a translation")
    return m


def placements(x: XtFile, part: int, depth: int = 0) -> list[np.ndarray]:
    """Where a part (body or assembly) lies, once per chain of instances from a top part
    (4×4 matrices, mm); a part no instance places lies where it is written (the identity)."""
    if depth > 64:
        raise XtFormatError("assembly instances nested more than 64 deep (a cycle?)")
    uses = [n for n in x.of_type("INSTANCE") if n["part"] == part]
    if not uses:
        return [np.eye(4)]
    out = []
    for inst in uses:
        own = _transform(x, inst["transform"]) if inst["transform"] else np.eye(4)
        outers = [np.eye(4)]
        if inst["assembly"]:
            outers = placements(x, x.node(inst["assembly"], expect="ASSEMBLY").index, depth + 1)
        out += [outer @ own for outer in outers]
    return out


def _add_vertex(x: XtFile, v: int, vertices: dict[int, Any], vtol: dict[int, Any]) -> None:
    if v not in vertices:
        vn = x.node(v, expect="VERTEX")
        vertices[v] = _v(x.node(vn["point"], expect="POINT")["pvec"]) * MM
        tol = vn["tolerance"]
        vtol[v] = float(tol) * MM if tol is not None else 0.0


def _add_edge(x: XtFile, index: int, edges: dict[int, Any], vertices: dict[int, Any], vtol: dict[int, Any]) -> None:
    if index in edges:
        return
    e = x.node(index, expect="EDGE")
    fin = x.node(e["fin"], expect="FIN")
    end = fin["vertex"] or None
    start = _fin_start(x, fin) if end else None
    if fin["sense"] != "+":
        start, end = end, start
    for v in (start, end):
        if v:
            _add_vertex(x, v, vertices, vtol)
    curve = None
    if e["curve"]:
        curve = curve_record(x, e["curve"])
    elif fin["curve"]:
        curve = curve_record(x, fin["curve"])
        if fin["sense"] != "+":
            curve = replace(curve, reversed=not curve.reversed)
    edges[index] = XtEdge(index, curve, start, end)
