"""A loaded part: the file's identity, its entity graph, its features, and the kernel handles."""

from __future__ import annotations

import hashlib
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from brepmatch.errors import BadInputError
from brepmatch.features import layout
from brepmatch.features.compute import Features, moved_features, sub_features
from brepmatch.kernel import geometry as kg
from brepmatch.kernel import sampling
from brepmatch.kernel.assembly import solids_of
from brepmatch.kernel.ops import compound
from brepmatch.kernel.placement import moved_index
from brepmatch.kernel.topology import ShapeIndex, entity_counts, extract, sub_index
from brepmatch.loading.bodies import Body, Record, bodies_of, solid_records
from brepmatch.loading.graph import CONVEXITY_NAMES, EntityGraph, sub_graph
from brepmatch.loading.kernel_pass import kernel_pass_by_body
from brepmatch.loading.reader import ReadResult, read
from brepmatch.settings import DEFAULT_MAX_EXTENT_MM, ReadLimits
from brepmatch.threads import cpus

if TYPE_CHECKING:
    from brepmatch.recognition import Recognised


def sha256_of(path: str | os.PathLike[str]) -> str:
    """Hex SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


@dataclass
class Part:
    """One part: everything downstream reads parts through this object.

    ``graph`` and ``features`` are numpy-only; ``index`` holds the kernel handles for the few
    stages that must call the kernel again (overlap tests, tessellation, editing).
    """

    path: str
    sha256: str
    fmt: str
    index: ShapeIndex
    graph: EntityGraph
    features: Features
    warnings: list[str] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)
    #: per entity type, one dict of file attributes per entity (XT ``BTI/ExportId`` ...), or None
    attributes: dict[str, list[dict[str, Any]]] | None = None
    #: the bodies: one per solid (named and placed by the file's product tree where it has one),
    #: and one for faces outside every solid (:mod:`brepmatch.loading.bodies`)
    bodies: list[Body] = field(default_factory=list)
    #: bodies as parts of their own, made when first asked for (:func:`body_part`)
    body_parts: dict[int, BodyView] = field(default_factory=dict, repr=False)
    #: what recognition found on the part, made when first asked for (:meth:`recognised`)
    found: Recognised | None = field(default=None, init=False, repr=False, compare=False)

    def recognised(self) -> Recognised:
        """The part's holes, slots, bosses, pockets, fillet and chamfer chains and patterns
        (:func:`brepmatch.recognition.recognise`), found once per part and kept."""
        # recognition loads only where features are asked for (not for a plain ``inspect``)
        from brepmatch.recognition import recognise

        if self.found is None:
            self.found = recognise(self.graph, self.features)
        return self.found

    @property
    def solids(self) -> int:
        return self.index.solids

    @property
    def shape(self) -> Any:
        """The kernel shape (TopoDS_Shape)."""
        return self.index.shape

    def counts(self) -> dict[str, int]:
        return self.graph.counts()

    def size(self) -> float:
        """Diagonal of the part's bounding box, mm."""
        b = self.features.bbox()
        return float(np.linalg.norm(b[3:] - b[:3]))

    def describe(self, features: bool = False) -> dict[str, Any]:
        """``inspect --json``'s form (docs/formats.md: every entity with its geometry, plus graph
        details: loops, convexity, incidences); with ``features``, the holes, slots, bosses,
        pockets, fillet chains and patterns recognised on it too (:mod:`brepmatch.recognition`)."""
        head = Header(self.path, self.sha256, self.fmt, self.warnings, self.solids)
        return described(head, self.graph, self.features, self.attributes, self.bodies, features)


class Header(NamedTuple):
    """What ``inspect`` says of a file besides its entities."""

    path: str
    sha256: str
    fmt: str
    warnings: list[str]
    solids: int


def described(
    head: Header,
    graph: EntityGraph,
    feats: Features,
    attributes: dict[str, list[dict[str, Any]]] | None,
    bodies: list[Body],
    features: bool = False,
) -> dict[str, Any]:
    """``inspect --json``'s form of a part from its arrays (:meth:`Part.describe`)."""
    faces, edges = _face_items(graph, feats), _edge_items(graph, feats)
    # geometry recognised as analytic says what it was written as
    for items, native, names in (
        (faces, feats.surfaces.native, kg.SURFACE_TYPES),
        (edges, feats.edges.curves.native, kg.CURVE_TYPES),
    ):
        for item, written in zip(items, native.tolist()):
            name = names[written]
            if name != item.get("surface", item.get("curve")):
                item["written_as"] = name
    v, V = feats.vertex, layout.VERTEX
    vertices = [{"index": i, "point": p} for i, p in enumerate(_rounded(v[: graph.n_vertices, V["point"]]))]
    if attributes:
        for key, items in (("faces", faces), ("edges", edges), ("vertices", vertices)):
            for item, attrs in zip(items, attributes.get(key, [])):
                if attrs:
                    item["attributes"] = attrs
    out = {
        "path": head.path,
        "units": "mm",
        "solids": head.solids,
        "sha256": head.sha256,
        "format": head.fmt,
        "warnings": head.warnings,
        "counts": graph.counts(),
        "bodies": [b.describe() for b in bodies],
        "faces": faces,
        "edges": edges,
        "vertices": vertices,
    }
    if features:
        # recognition loads only where features are asked for (not for a plain ``inspect``)
        from brepmatch.recognition import recognise

        out.update(recognise(graph, feats).describe())
    return out


def _rounded(a: np.ndarray) -> list[Any]:
    """``a`` rounded to 9 decimals as (nested) lists of Python floats."""
    return np.round(np.asarray(a, dtype=float), 9).tolist()


def _face_items(graph: EntityGraph, feats: Features) -> list[dict[str, Any]]:
    """``inspect --json``'s face entries (mm, mm²)."""
    f, F, code = feats.face, layout.FACE, feats.surfaces.code
    face_edges: list[list[int]] = [[] for _ in range(graph.n_faces)]
    for fi, ei in graph.face_edges().tolist():
        face_edges[fi].append(ei)
    area, centroid, bbox = (_rounded(f[:, F[k]]) for k in ("area", "centroid", "bbox"))
    reversed_, solid, loops = graph.face_reversed.tolist(), graph.face_solid.tolist(), f[:, F["loops"]][:, 0]
    return [
        {
            "index": i,
            "surface": kg.SURFACE_TYPES[c],
            "area": area[i][0],
            "centroid": centroid[i],
            "bbox": bbox[i],
            "reversed": reversed_[i],
            "solid": solid[i],
            "loops": int(loops[i]),
            "edges": face_edges[i],
        }
        for i, c in enumerate(code.tolist())
    ]


def _edge_items(g: EntityGraph, feats: Features) -> list[dict[str, Any]]:
    """``inspect --json``'s edge entries (mm)."""
    e, E, ccode = feats.edge, layout.EDGE, feats.edges.curves.code
    length, centroid, bbox = (_rounded(e[:, E[k]]) for k in ("length", "centroid", "bbox"))
    ends, convex = g.edge_vertices.tolist(), g.edge_convexity.tolist()
    degenerate, seam = g.edge_degenerate.tolist(), g.edge_seam.tolist()
    return [
        {
            "index": i,
            "curve": kg.CURVE_TYPES[c],
            "length": length[i][0],
            "centroid": centroid[i],
            "bbox": bbox[i],
            "vertices": ends[i],
            "convexity": CONVEXITY_NAMES[convex[i]],
            "degenerate": degenerate[i],
            "seam": seam[i],
        }
        for i, c in enumerate(ccode.tolist())
    ]


def check_in_range(feats: Features, path: str | None, limit: float = DEFAULT_MAX_EXTENT_MM) -> None:
    """Refuse (:class:`BadInputError`) geometry that is not finite or reaches further than
    ``limit`` (mm) from the origin or across: a garbled coordinate (``9e99``) would otherwise
    load as a quietly different part. Names the first entity out of range."""
    for name, m in (
        ("face", feats.face),
        ("edge", feats.edge),
        ("loop", feats.loop),
        ("vertex", feats.vertex),
        ("face", feats.face_grid.reshape(len(feats.face_grid), -1)),
        ("edge", feats.edge_samples.reshape(len(feats.edge_samples), -1)),
    ):
        bad = np.flatnonzero(~np.isfinite(m).all(axis=1)) if m.size else np.zeros(0, dtype=np.int64)
        if len(bad):
            raise BadInputError(f"{name} {bad[0]} has geometry that is not finite (the file is probably damaged)", path)
    box = feats.bbox()
    extent = float(np.max(box[3:] - box[:3])) if len(box) else 0.0
    far = float(np.max(np.abs(box))) if len(box) else 0.0
    if max(extent, far) > limit:
        raise BadInputError(
            f"geometry reaches {max(extent, far):.3g} mm from the origin or across, over the "
            f"{limit:.3g} mm limit (a damaged coordinate?; set BREPMATCH_MAX_EXTENT_MM to allow it)",
            path,
        )


def _analysed(
    shape: Any, path: str | None, max_extent_mm: float = DEFAULT_MAX_EXTENT_MM, workers: int = 1
) -> tuple[EntityGraph, Features, ShapeIndex | None]:
    """(entity graph, features) of a shape: the kernel pass over every entity (body by body in
    ``workers`` processes where that pays: :mod:`brepmatch.loading.kernel_pass`), and the whole
    part's index where the pass walked it whole (None otherwise). Refuses a shape with no
    faces, or with geometry out of range (``max_extent_mm``, :func:`check_in_range`), in one
    line (:class:`BadInputError`)."""
    counts = entity_counts(shape)
    n_faces, n_edges, n_vertices = counts
    if n_faces == 0:
        what = f"{n_edges} edges and {n_vertices} vertices" if n_edges else "nothing"
        raise BadInputError(f"the file holds no faces (no surface geometry; it has {what})", path)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # checked just below
        graph, feats, index = kernel_pass_by_body(shape, workers, counts)
    check_in_range(feats, path, max_extent_mm)
    return graph, feats, index


def _in_child(path: str, max_extent_mm: float, workers: int) -> Callable[[Any], tuple[Any, ...]]:
    """What the reading child computes after the read: ("ok", graph, features, seconds, solids)
    or ("bad", message) for a shape refused as such."""

    def run(shape: Any) -> tuple[Any, ...]:
        t = time.perf_counter()
        try:
            graph, feats, _ = _analysed(shape, None, max_extent_mm, workers)
        except BadInputError as exc:
            return ("bad", str(exc))  # named without the path: the caller adds it
        return ("ok", graph, feats, time.perf_counter() - t, len(solids_of(shape)))

    return run


def from_shape(
    shape: Any,
    path: str = "<shape>",
    sha256: str = "",
    fmt: str = "shape",
    warnings: list[str] | None = None,
    derived: tuple[Any, ...] | None = None,
    records: list[Record] | None = None,
) -> Part:
    """Build a :class:`Part` from a kernel shape already in memory (tests, the generator).
    ``derived``: its graph and features already computed (by :func:`load`'s reading child);
    ``records``: its bodies as the reader named and placed them (default: one per solid)."""
    t0 = time.perf_counter()
    if derived is None:
        graph, feats, walked = _analysed(shape, path)
        index = walked if walked is not None else extract(shape)[0]
        timings = {"features": time.perf_counter() - t0}
    else:
        graph, feats, seconds = derived[:3]
        index = extract(shape)[0]  # the kernel handles, in the order the child numbered them
        timings = {"features": seconds, "index": time.perf_counter() - t0}
    part = Part(
        path=path,
        sha256=sha256,
        fmt=fmt,
        index=index,
        graph=graph,
        features=feats,
        warnings=list(warnings or []),
        timings=timings,
        bodies=bodies_of(graph, records if records is not None else solid_records(index.solids)),
    )
    part.warnings += _sheet_warning(index.solids, graph)
    return part


def _sheet_warning(solids: int, graph: EntityGraph) -> list[str]:
    return [f"no solid in the file: {graph.n_faces} faces read as a sheet"] if solids == 0 else []


def load(
    path: str | os.PathLike[str],
    *,
    isolate: bool = True,
    limits: ReadLimits = ReadLimits(),
    timeout: float | None = None,
    strict: bool | None = None,
    workers: int | None = None,
) -> Part:
    """Read a STEP/IGES/BREP/Parasolid text file (mm) and build its entity graph and features.

    ``isolate`` reads in a child process, and builds the graph and features there too (the
    kernel's whole pass over an untrusted shape), so a kernel crash or hang is a clear error.
    ``limits``: the largest file, the longest read, the farthest geometry, and whether a file
    the reader reports losses or repairs for is refused (``strict``) instead of warned about;
    ``timeout`` (seconds) and ``strict`` override those two fields. Raises
    :class:`BadInputError` for bad input. ``workers``: processes for the kernel pass of a part
    of several solids (default: every CPU this process may use; 1 reads in one process).
    """
    if timeout is not None or strict is not None:
        limits = replace(
            limits,
            timeout_s=limits.timeout_s if timeout is None else timeout,
            strict=limits.strict if strict is None else strict,
        )
    t0 = time.perf_counter()
    res = _read_checked(path, isolate, limits, workers)
    t1 = time.perf_counter()
    part = from_shape(
        res.shape,
        path=str(path),
        sha256=sha256_of(path),
        fmt=res.fmt,
        warnings=res.warnings,
        derived=res.derived[1:],
        records=list(res.bodies) or None,
    )
    part.attributes = res.attributes
    part.timings = {"read": t1 - t0, **part.timings}
    return part


def _read_checked(
    path: str | os.PathLike[str], isolate: bool, limits: ReadLimits, workers: int | None, ship_shape: bool = True
) -> ReadResult:
    """The file read (in a child where ``isolate``) with its graph and features derived there,
    refused under ``limits`` as :func:`load` says."""
    then = _in_child(str(path), limits.max_extent_mm, cpus() if workers is None else max(1, workers))
    res = read(
        path, isolate=isolate, timeout=limits.timeout_s, max_mb=limits.max_file_mb, then=then, ship_shape=ship_shape
    )
    if res.warnings and limits.strict:
        raise BadInputError(f"{res.warnings[0]} (refused under --strict)", str(path))
    if res.derived[0] != "ok":
        raise BadInputError(res.derived[1], str(path))
    return res


def describe_file(
    path: str | os.PathLike[str],
    *,
    limits: ReadLimits = ReadLimits(),
    workers: int | None = None,
    features: bool = False,
) -> dict[str, Any]:
    """``load(path, limits=limits).describe(features)``, equal to it (tested), without taking the
    shape over from the reading child: what ``inspect`` needs, read at nearly the kernel's own speed."""
    res = _read_checked(path, True, limits, workers, ship_shape=False)
    graph, feats, _, solids = res.derived[1:]
    head = Header(str(path), sha256_of(path), res.fmt, res.warnings + _sheet_warning(solids, graph), solids)
    bodies = bodies_of(graph, list(res.bodies) or solid_records(solids))
    return described(head, graph, feats, res.attributes, bodies, features)


def placed(part: Part, matrix: np.ndarray) -> Part:
    """``part`` moved rigidly by ``matrix`` (4×4 row-major, mm): the same entities in the same
    order, its kernel shape moved and its features turned in numpy
    (:func:`~brepmatch.features.compute.moved_features`); path, hash, format and attributes kept."""

    t0 = time.perf_counter()
    index = moved_index(part.index, matrix)
    boxes = lambda which: sampling.tight_boxes(index.faces, which)  # noqa: E731
    feats = moved_features(part.features, part.graph, boxes, np.asarray(matrix, dtype=float))
    return Part(
        path=part.path,
        sha256=part.sha256,
        fmt=part.fmt,
        index=index,
        graph=part.graph,
        features=feats,
        warnings=list(part.warnings),
        timings={"placed": time.perf_counter() - t0},
        attributes=part.attributes,
        bodies=[replace(b, placement=np.asarray(matrix, dtype=float) @ b.placement) for b in part.bodies],
    )


def rescaled(part: Part, factor: float) -> Part:
    """``part`` scaled by ``factor`` about the origin (a file read in the wrong unit, put
    right): the same entities in the same order, its features computed anew; path, hash,
    format, attributes and bodies kept (the bodies' placements scaled)."""
    # the kernel's scaling: only a rescale needs it
    from brepmatch.kernel.ops import scale

    out = from_shape(scale(part.shape, factor), part.path, part.sha256, part.fmt, list(part.warnings))
    if out.counts() != part.counts():
        raise BadInputError(f"scaling by {factor:g} changed the part's topology", part.path)
    out.attributes = part.attributes
    grow = np.diag([factor, factor, factor, 1.0])
    out.bodies = [replace(b, placement=grow @ b.placement) for b in part.bodies]
    return out


def example_pair() -> tuple[Path, Path]:
    """Paths of the bundled example pair (a bracket before and after an edit)."""
    here = Path(__file__).resolve().parent.parent / "examples"
    return here / "bracket_v1.step", here / "bracket_v2.step"


class BodyView(NamedTuple):
    """One body of a part as a part of its own (:func:`body_part`): ``part``, and per entity
    type the index in the whole part of each of its entities (``faces[i]``: whole-part index
    of the body part's face ``i``)."""

    part: Part
    faces: np.ndarray
    edges: np.ndarray
    vertices: np.ndarray

    def of(self, kind: str) -> np.ndarray:
        """The whole-part indices of one entity type."""
        return {"faces": self.faces, "edges": self.edges, "vertices": self.vertices}[kind]


def body_part(part: Part, k: int) -> BodyView:
    """Body ``k`` of ``part`` (its solid, or its sheet faces) as a part of its own, for matching
    body by body, with where each of its entities sits in ``part``: its graph and features are
    cut from the whole part's (:func:`~brepmatch.loading.graph.sub_graph`,
    :func:`~brepmatch.features.compute.sub_features`), in the whole part's order, without
    reading the kernel again. Path, hash, format and attributes kept; the body's placement and
    name kept as its one body. Cached on ``part``."""
    if k in part.body_parts:
        return part.body_parts[k]
    t0 = time.perf_counter()
    body = part.bodies[k]
    if body.solid >= 0:
        shape = solids_of(part.index.shape)[body.solid]
    else:
        shape = compound(*(part.index.faces[i] for i in body.faces))
    cut = sub_graph(part.graph, body.faces, body.edges, body.vertices, 0 if body.solid >= 0 else -1)
    picks = {
        "faces": cut.faces,
        "edges": cut.edges,
        "vertices": cut.vertices,
        "loops": cut.loops,
        "coedges": cut.coedges,
    }
    index = sub_index(part.index, shape, picks)
    feats = sub_features(part.features, cut, lambda which: sampling.tight_boxes(index.faces, which))
    record: Record = (body.name, body.instance, body.placement, 0)
    sub = Part(
        path=part.path,
        sha256=part.sha256,
        fmt=part.fmt,
        index=index,
        graph=cut.graph,
        features=feats,
        timings={"cut": time.perf_counter() - t0},
        bodies=bodies_of(cut.graph, [record] if body.solid >= 0 else []),
    )
    if part.attributes:
        kinds = ("faces", "edges", "vertices")
        sub.attributes = {
            kind: [part.attributes[kind][i] for i in at.tolist()]
            for kind, at in zip(kinds, (cut.faces, cut.edges, cut.vertices))
            if kind in part.attributes
        }
    view = BodyView(sub, cut.faces, cut.edges, cut.vertices)
    part.body_parts[k] = view
    return view
