"""The updated part as another exporter might hand it back, with the pair's truth carried over
(training pairs for parts handed back in another encoding, and the registration benchmark's variants).

Training and the registration benchmark use the same re-encodings:

* ``bspline``: every curve and surface rewritten by ``BRepBuilderAPI_NurbsConvert``; entities
  keep their order (checked through the conversion's history), so the truth holds as it is;
* ``split``: every closed face and edge (a full cylinder, a circle) cut in two
  (``ShapeUpgrade_ShapeDivideClosed``); entities are carried over by exact matching of the part
  and its split copy (faces whose boundary alone was cut: by type, area and centroid), which
  must account for every entity of the part: a true pair becomes the original entity and its
  largest piece, the other pieces in ``also``; the cut's new vertices are left unjudged;
* ``turned``: the part turned by a uniformly random rotation and moved up to twice its size,
  then put back by registration, as ``match`` would (``aligned``): what the learned matcher
  sees of a turned part (entity order kept in memory, so the truth holds).

Each returns None when the kernel cannot make it, makes it invalid (``BRepCheck``: one
NURBS-converted cylinder of 728 mm² came out with an area of 4e-11 mm² and a centroid 1e14 mm
away), or the truth cannot be carried.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from brepmatch.features import layout
from brepmatch.kernel.ops import is_valid
from brepmatch.kernel.placement import closed_faces_split, nurbs_converted
from brepmatch.loading.part import Part, from_shape, placed
from brepmatch.matching.alignment import random_motion
from brepmatch.matching.exact import exact_match
from brepmatch.matching.pieces import with_pieces
from brepmatch.matching.prepare import aligned
from brepmatch.matching.result import Matches
from brepmatch.vocabulary import KINDS

if TYPE_CHECKING:
    from brepmatch.kernel.types import Shape

Encoding = Literal["bspline", "split", "turned"]
ENCODINGS: tuple[Encoding, ...] = ("bspline", "split", "turned")

#: per entity type, for each entity of the part, its entities in the re-encoded part (the
#: first one takes its matches, the others are pieces)
Images = dict[str, list[tuple[int, ...]]]


@dataclass(frozen=True)
class Reencoded:
    """A pair whose updated part was re-encoded: the parts as the learned matcher would see
    them, the truth for them, and the truth file's raw form with its unjudged entities
    renumbered (what :func:`brepmatch.learning.inputs.pair_tensors` reads)."""

    original: Part
    updated: Part
    truth: Matches
    raw: dict[str, Any]
    encoding: Encoding


def same_order(part: Part, other: Part, image: Shape) -> Images | None:
    """The identity per entity type when ``other`` lists the images (``image``: a kernel
    history) of ``part``'s entities in order; None otherwise."""
    if part.counts() != other.counts():
        return None
    for kind in KINDS:
        mine, theirs = getattr(part.index, kind), getattr(other.index, kind)
        if not all((im := image(x)) is not None and im.IsSame(y) for x, y in zip(mine, theirs)):
            return None
    return {kind: [(i,) for i in range(part.counts()[kind])] for kind in KINDS}


def _same_place(part: Part, other: Part, faces: list[int], free: list[int]) -> dict[int, int]:
    """Faces of ``part`` and unclaimed faces of ``other`` of one surface type, area (1e-6
    relative) and centroid (1e-5 of the size): a face whose boundary edges alone were cut
    (exact matching also compares coedge counts)."""
    fa, fb = part.features, other.features
    area = layout.FACE["area"]
    cent = layout.FACE["centroid"]
    out: dict[int, int] = {}
    for i in faces:
        hits = [
            j
            for j in free
            if fa.surfaces.code[i] == fb.surfaces.code[j]
            and abs(fa.face[i, area][0] - fb.face[j, area][0]) <= 1e-6 * max(fa.face[i, area][0], 1e-12)
            and np.linalg.norm(fa.face[i, cent] - fb.face[j, cent]) <= 1e-5 * part.size()
            and j not in out.values()
        ]
        if len(hits) == 1:
            out[i] = hits[0]
    return out


def _on_polyline(points: np.ndarray, line: np.ndarray) -> np.ndarray:
    """Distance (n,) from each of ``points`` (n, 3) to the polyline through ``line`` (m, 3)."""
    a, b = line[:-1], line[1:]
    ab = b - a
    t = np.clip(
        np.einsum("nmk,mk->nm", points[:, None, :] - a[None], ab) / np.maximum((ab * ab).sum(axis=1), 1e-300), 0, 1
    )
    near = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(points[:, None, :] - near, axis=2).min(axis=1)


def _edge_pieces(part: Part, other: Part, edges: list[int], free: list[int]) -> dict[int, tuple[int, ...]]:
    """Edges of ``part`` and the unclaimed edges of ``other`` of its curve type that lie on it
    (samples within 1e-3 of the size of its sampled curve) with lengths adding up to its
    length (1e-3 relative), longest first: an arc or ellipse a cut divided."""
    ea, eb = part.features, other.features
    length = layout.EDGE["length"]
    tol = 1e-3 * part.size()
    out: dict[int, tuple[int, ...]] = {}
    taken: set[int] = set()
    for i in edges:
        line = ea.edge_samples[i, :, :3]
        on = [
            j
            for j in free
            if j not in taken
            and ea.edges.curves.code[i] == eb.edges.curves.code[j]
            and _on_polyline(eb.edge_samples[j, :, :3], line).max() <= tol
        ]
        whole = ea.edge[i, length][0]
        if on and abs(sum(eb.edge[j, length][0] for j in on) - whole) <= 1e-3 * whole:
            out[i] = tuple(sorted(on, key=lambda j: -eb.edge[j, length][0]))
            taken.update(on)
    return out


def by_exact_match(part: Part, other: Part) -> tuple[Images, dict[str, list[int]]] | None:
    """Each entity of ``part`` and its pieces in ``other`` by exact matching (with closed faces
    and edges found in pieces, faces whose boundary alone was cut by :func:`_same_place`, and
    arcs and ellipses cut in pieces by :func:`_edge_pieces`),
    and the entities of ``other`` no entity of ``part`` accounts for (the new vertices of a
    cut); None unless every entity of ``part`` is accounted for."""
    found = with_pieces(part, other, exact_match(part, other))
    out: Images = {}
    extra: dict[str, list[int]] = {}
    for kind in KINDS:
        rows = {m.original: (m.updated, *m.also) for m in found.of(kind) if not m.merged}
        claimed = {u for ups in rows.values() for u in ups}
        free = [j for j in range(other.counts()[kind]) if j not in claimed]
        missing = [i for i in range(part.counts()[kind]) if i not in rows]
        if kind == "faces":
            rows.update({i: (j,) for i, j in _same_place(part, other, missing, free).items()})
        elif kind == "edges":
            rows.update(_edge_pieces(part, other, missing, free))
        if len(rows) != part.counts()[kind]:
            return None
        claimed = {u for ups in rows.values() for u in ups}
        out[kind] = [rows[i] for i in range(part.counts()[kind])]
        extra[kind] = [j for j in range(other.counts()[kind]) if j not in claimed]
    return out, extra


def carried(
    truth: Matches, raw: dict[str, Any], images: Images, extra: dict[str, list[int]] | None = None
) -> tuple[Matches, dict[str, Any]]:
    """The truth (and its unjudged updated entities) with each updated entity replaced by its
    images: the first takes the match, the others join its ``also``; ``extra`` entities of the
    re-encoded part (images of nothing) join the unjudged ones."""
    out = Matches(method=truth.method)
    for kind in KINDS:
        im = images[kind]
        rows = []
        for m in truth.of(kind):
            first, *rest = im[m.updated]
            also = sorted({*rest, *(j for a in m.also for j in im[a])})
            rows.append(replace(m, updated=first, also=tuple(also)))
        setattr(out, kind, rows)
    new_raw = dict(raw)
    skip = raw.get("unlabelled") or {}
    ups = {k: {j for u in v for j in images[k][u]} for k, v in skip.get("updated", {}).items()}
    for k, v in (extra or {}).items():
        ups.setdefault(k, set()).update(v)
    if skip or any(ups.values()):
        new_raw["unlabelled"] = dict(skip, updated={k: sorted(v) for k, v in ups.items()})
    return out, new_raw


def reencoded(
    original: Part, updated: Part, truth: Matches, raw: dict[str, Any], encoding: Encoding, seed: int
) -> Reencoded | None:
    """The pair with its updated part re-encoded by ``encoding`` (see the module); ``seed``
    draws the motion of ``turned``."""
    if encoding == "turned":
        m = random_motion(np.random.default_rng(seed), 2 * updated.size())
        pair = aligned(original, placed(updated, m))
        return Reencoded(pair.original, pair.updated, truth, raw, encoding)
    try:
        if encoding == "bspline":
            shape, image = nurbs_converted(updated.shape)
            other = from_shape(shape)
            ordered = same_order(updated, other, image)
            got = (ordered, {}) if ordered else by_exact_match(updated, other)
        else:
            other = from_shape(closed_faces_split(updated.shape))
            got = by_exact_match(updated, other)
    except Exception:  # noqa: BLE001 - a conversion the kernel cannot make is no training pair
        return None
    if got is None or not is_valid(other.shape):
        return None  # a conversion the kernel got wrong (a B-spline face of no area) is no pair
    t, r = carried(truth, raw, *got)
    return Reencoded(original, other, t, r, encoding)
