"""Read a Parasolid text file into a kernel solid, with its entities' XT attributes."""

from __future__ import annotations

from typing import Any

from dataclasses import dataclass, field

from brepmatch.kernel import xt_build
from brepmatch.loading.xt import model
from brepmatch.loading.xt.parser import XtFormatError, parse
from brepmatch.kernel.topology import face_edge_shapes, positions_in
from brepmatch.kernel.xt_build import centre
from brepmatch.kernel.topology import entity_lists, entity_positions
from brepmatch.kernel.xt_build import XtBuildError, build
import numpy as np


class XtReadError(Exception):
    """The file could not become a valid solid; the message says why, in one line."""


@dataclass
class XtRead:
    """The solid, per-entity attributes by entity type (aligned with entity indices), notes."""

    shape: object
    attributes: dict[str, list[dict[str, Any]]]
    xt_counts: dict[str, int]
    notes: list[str] = field(default_factory=list)
    #: XT node index of each entity (None where the kernel added it: seams, ring vertices;
    #: the pieces of an XT edge that a repair split all carry its node)
    nodes: dict[str, list[int | None]] = field(default_factory=dict)


def _match_by_edges(xb: Any, col: list[Any], faces: list[Any], edges: list[Any], edge_nodes: list[Any]) -> None:
    """Faces a repair rebuilt (a seam added): the XT face with the same traced boundary edges."""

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


def _match_replaced(built: Any, table: dict[Any, Any], col: list[Any], entities: list[Any]) -> None:
    """Entities a repair replaced: pair each with the free entity nearest its first centre."""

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
            xt_build.trace_split_edges(built, col)
        if kind == "faces":
            xt_build.match_by_surface(built, col, faces)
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
