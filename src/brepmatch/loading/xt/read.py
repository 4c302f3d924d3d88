"""Read a Parasolid text file into a kernel solid, with its entities' XT attributes."""

from __future__ import annotations

from dataclasses import dataclass, field

from brepmatch.loading.xt import model
from brepmatch.loading.xt.parser import XtFormatError, parse


class XtReadError(Exception):
    """The file could not become a valid solid; the message says why, in one line."""


@dataclass
class XtRead:
    """The solid, per-entity attributes by entity type (aligned with entity indices), notes."""

    shape: object
    attributes: dict[str, list[dict]]
    xt_counts: dict[str, int]
    notes: list[str] = field(default_factory=list)
    #: XT node index of each entity (None where the kernel added it: seams, ring vertices;
    #: the pieces of an XT edge that a repair split all carry its node)
    nodes: dict[str, list[int | None]] = field(default_factory=dict)


def _match_split(built, col: list) -> None:
    """Edges a repair split (a seam added across them): every piece is traced to the XT edge."""
    from OCP.TopAbs import TopAbs_EDGE
    from OCP.TopExp import TopExp_Explorer

    from brepmatch.kernel.topology import entity_positions

    def final_edges(shape, depth: int = 0) -> list:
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


def _match_by_surface(built, col: list, faces: list) -> None:
    """Faces a repair rebuilt: the XT face whose surface the kernel face lies on.

    First by identity (the repair kept the surface object, perhaps wrapped in a trimmed
    surface), then by geometry: the same surface class, and a point inside the kernel face
    lying on the XT face's surface; a geometric match must be unique among the free faces.
    """
    from OCP.BRep import BRep_Tool
    from OCP.BRepTools import BRepTools
    from OCP.Geom import Geom_OffsetSurface, Geom_RectangularTrimmedSurface
    from OCP.GeomAPI import GeomAPI_ProjectPointOnSurf
    from OCP.TopoDS import TopoDS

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


def _match_by_edges(xb, col: list, faces: list, edges: list, edge_nodes: list) -> None:
    """Faces a repair rebuilt (a seam added): the XT face with the same traced boundary edges."""
    from brepmatch.kernel.topology import face_edge_shapes, positions_in

    edge_pos = positions_in(edges)
    want = {xf.node: {e for loop in xf.loops for e, _ in loop} for xf in xb.faces}
    placed = {node for node in col if node is not None}
    for i, f in enumerate(faces):
        if col[i] is not None:
            continue
        have = {edge_nodes[j] for j in edge_pos(face_edge_shapes(f)) if edge_nodes[j] is not None}
        best, score = None, 0.0
        for node, ws in want.items():
            if node in placed or not ws:
                continue
            s = len(have & ws) / len(have | ws)
            if s > score:
                best, score = node, s
        if best is not None and score >= 0.5:
            col[i] = best
            placed.add(best)


def _match_replaced(built, table: dict, col: list, entities: list) -> None:
    """Entities a repair replaced: pair each with the free entity nearest its first centre."""
    import numpy as np

    from brepmatch.kernel.xt_build import centre

    placed = {node for node in col if node is not None}
    missing = [node for node in table if node not in placed]
    free = [i for i, node in enumerate(col) if node is None]
    if not missing or not free:
        return
    centres = np.array([centre(entities[i]) for i in free])
    for node in missing:
        first = built.before.get((id(table), node), table[node])
        d = np.linalg.norm(centres - centre(first), axis=1)
        k = int(np.argmin(d))
        if d[k] < 0.05 and col[free[k]] is None:
            col[free[k]] = node
            centres[k] = np.inf


def read_xt_text(text: str) -> XtRead:
    """Parse, build and check; raises :class:`XtReadError` for any failure."""
    from brepmatch.kernel.topology import entity_lists, entity_positions
    from brepmatch.kernel.xt_build import XtBuildError, build

    try:
        x = parse(text)
        xb = model.body(x)
        built = build(xb)
    except (XtFormatError, XtBuildError) as exc:
        raise XtReadError(str(exc)) from None
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise XtReadError(f"inconsistent XT data ({type(exc).__name__}: {exc})") from None
    if not built.valid:
        raise XtReadError(
            "the rebuilt solid is not valid (BRepCheck); " + ("; ".join(built.notes[:3]) or "no repair helped")
        )
    faces, edges, vertices = entity_lists(built.shape)
    n = {"faces": len(faces), "edges": len(edges), "vertices": len(vertices)}
    nodes: dict[str, list[int | None]] = {}
    lists = {"faces": faces, "edges": edges, "vertices": vertices}
    for kind, table in (("edges", built.edges), ("vertices", built.vertices), ("faces", built.faces)):
        pos = entity_positions(built.shape, table)
        col: list[int | None] = [None] * n[kind]
        for node, i in pos.items():
            col[i] = node
        if kind == "edges":
            _match_split(built, col)
        if kind == "faces":
            _match_by_surface(built, col, faces)
            _match_by_edges(xb, col, faces, edges, nodes["edges"])
        _match_replaced(built, table, col, lists[kind])
        nodes[kind] = col
    counts = xb.counts()
    if n["faces"] != counts["faces"] or sum(c is not None for c in nodes["faces"]) != counts["faces"]:
        raise XtReadError(
            f"the rebuilt solid has {n['faces']} faces ({sum(c is not None for c in nodes['faces'])} "
            f"traced to the file), the XT body {counts['faces']}"
        )
    attrs = {
        kind: [dict(xb.attributes.get(node, {})) if node is not None else {} for node in col]
        for kind, col in nodes.items()
    }
    notes = list(built.notes)
    extra_e = n["edges"] - sum(c is not None for c in nodes["edges"])
    extra_v = n["vertices"] - sum(c is not None for c in nodes["vertices"])
    if extra_e or extra_v:
        notes.append(
            f"the kernel added {extra_e} seam/degenerate edge(s) and {extra_v} vertex(es) that XT does not need"
        )
    return XtRead(built.shape, attrs, counts, notes, nodes)
