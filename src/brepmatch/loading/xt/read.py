"""Read a Parasolid text file into a kernel solid, with its entities' XT attributes."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from brepmatch.kernel import xt_build
from brepmatch.kernel.ops import compound
from brepmatch.kernel.placement import moved
from brepmatch.kernel.topology import entity_lists, entity_positions, face_edge_shapes, positions_in
from brepmatch.kernel.xt_build import XtBuildError, build, centre
from brepmatch.loading.xt import model
from brepmatch.loading.xt.parser import XtFormatError, parse, parse_bytes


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
    #: where each solid was placed by the file's instances (4×4, mm; None: one body, unmoved)
    placements: list[np.ndarray] | None = None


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


def _trace(built: Any, xb: Any) -> tuple[list[Any], dict[str, list[int | None]]]:
    """The solid's faces, edges and vertices traced to the XT nodes they came from."""
    faces, edges, vertices = entity_lists(built.shape)
    lists = {"faces": faces, "edges": edges, "vertices": vertices}
    nodes: dict[str, list[int | None]] = {}
    for kind, table in (("edges", built.edges), ("vertices", built.vertices), ("faces", built.faces)):
        pos = entity_positions(built.shape, table)
        col: list[int | None] = [None] * len(lists[kind])
        for node, i in pos.items():
            col[i] = node
        if kind == "edges":
            xt_build.trace_split_edges(built, col)
        if kind == "faces":
            xt_build.match_by_surface(built, col, faces)
            _match_by_edges(xb, col, faces, edges, nodes["edges"])
        _match_replaced(built, table, col, lists[kind])
        nodes[kind] = col
    return faces, nodes


def _read_body(xb: Any) -> XtRead:
    """One XT body built, checked and traced; raises :class:`XtReadError` for any failure."""
    try:
        built = build(xb)
    except XtBuildError as exc:
        raise XtReadError(str(exc)) from None
    if not built.valid:
        why = "; ".join(built.faults) or "no repair helped"
        tried = f" (after: {'; '.join(built.notes[:3])})" if built.notes else ""
        raise XtReadError(f"the rebuilt solid is not valid (BRepCheck: {why}){tried}")
    faces, nodes = _trace(built, xb)
    counts = xb.counts()
    traced = sum(c is not None for c in nodes["faces"])
    if len(faces) != counts["faces"] or traced != counts["faces"]:
        raise XtReadError(
            f"the rebuilt solid has {len(faces)} faces ({traced} traced to the file), the XT body {counts['faces']}"
        )
    attrs = {
        kind: [dict(xb.attributes.get(node, {})) if node is not None else {} for node in col]
        for kind, col in nodes.items()
    }
    notes = list(built.notes)
    extra_e = sum(c is None for c in nodes["edges"])
    extra_v = sum(c is None for c in nodes["vertices"])
    if extra_e or extra_v:
        notes.append(
            f"the kernel added {extra_e} seam/degenerate edge(s) and {extra_v} vertex(es) that XT does not need"
        )
    return XtRead(built.shape, attrs, counts, notes, nodes)


def _placed(x: Any) -> list[tuple[Any, np.ndarray]]:
    """Each body of the file with each place its instances put it (the identity without any)."""
    return [(xb, m) for xb in model.bodies(x) for m in model.placements(x, xb.node)]


def _assembled(pieces: list[tuple[XtRead, np.ndarray]]) -> XtRead:
    """One compound of the bodies, each moved to its place; entity lists concatenated."""
    shape = compound(*(moved(r.shape, m) for r, m in pieces))
    kinds = ("faces", "edges", "vertices")
    nodes = {k: [n for r, _ in pieces for n in r.nodes[k]] for k in kinds}
    attrs = {k: [a for r, _ in pieces for a in r.attributes[k]] for k in kinds}
    counts = {k: sum(r.xt_counts[k] for r, _ in pieces) for k in kinds}
    got = entity_lists(shape)
    if [len(v) for v in got] != [len(nodes[k]) for k in kinds]:
        raise XtReadError("the bodies share entities once placed; cannot tell their entities apart")
    moved_n = sum(not np.allclose(m, np.eye(4)) for _, m in pieces)
    notes = [f"{len(pieces)} bodies read as one part, one solid each ({moved_n} placed by instance transforms)"]
    notes += [f"body {i + 1}: {n}" for i, (r, _) in enumerate(pieces) for n in r.notes]
    return XtRead(shape, attrs, counts, notes, nodes, [np.asarray(m, dtype=float) for _, m in pieces])


def read_xt(data: bytes | str) -> XtRead:
    """Parse (text or neutral binary), build and check every body; raises :class:`XtReadError`
    for any failure. A file of several bodies, or bodies placed by assembly instances, becomes
    one compound with a solid per body instance, in node order (as a multi-solid STEP file)."""
    try:
        x = parse_bytes(data) if isinstance(data, bytes) else parse(data)
        pieces = _placed(x)
        built = {id(xb): _read_body(xb) for xb, _ in pieces}
    except (XtFormatError, XtBuildError) as exc:
        raise XtReadError(str(exc)) from None
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise XtReadError(f"inconsistent XT data ({type(exc).__name__}: {exc})") from None
    if len(pieces) == 1 and np.allclose(pieces[0][1], np.eye(4)):
        return built[id(pieces[0][0])]
    return _assembled([(built[id(xb)], m) for xb, m in pieces])


def read_xt_text(text: str) -> XtRead:
    """:func:`read_xt` of a text part."""
    return read_xt(text)
