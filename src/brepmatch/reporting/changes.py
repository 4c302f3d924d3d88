"""The change list of a matched pair: one :class:`EntityChange` per entity, classed and explained.

Classes are relative to the entity's body: a face carried by the motion its body made (or the
whole part's, when registration found one) is ``unchanged``; ``moved`` means moved against the
rest of its body with its shape kept; ``modified`` means its shape changed (or could not be shown
the same); ``added`` / ``removed`` have no partner. A match the matcher called ``modified``
whose shape is the same, only shifted, is reported ``moved``; nothing the matcher called
``modified`` is reported ``unchanged``, and a match it saw coincide within δ whose shape
differs at the report's tolerance (a hole moved inside a face keeps its area and perimeter) is
reported ``modified``. Lengths are mm, areas mm², angles degrees, all given in
the original's frame.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, get_args

import numpy as np

from brepmatch.features import layout
from brepmatch.kernel.geometry import CURVE_TYPES, SURFACE_TYPES
from brepmatch.matching.exact import DEFAULT_DELTA_FRACTION, Tolerances
from brepmatch.matching.feature_changes import feature_changes
from brepmatch.matching.result import Match, Matches, body_index
from brepmatch.vocabulary import KINDS, BodyChange, Kind

if TYPE_CHECKING:
    from brepmatch.loading.part import Part

#: what a person is told happened to an entity (see the module)
ReportClass = Literal["removed", "added", "modified", "moved", "unchanged"]
#: the order change lists are written in
REPORT_CLASSES: tuple[ReportClass, ...] = get_args(ReportClass)
#: a change below this share of the pair's size (bounding-box diagonal) is not worth a word
REPORT_FRACTION = 1e-4
#: second moments of area that differ by more than this share are another shape
INERTIA_RTOL = 1e-4
F, E, V = layout.FACE, layout.EDGE, layout.VERTEX
Side = Literal["original", "updated"]
SINGULAR = {"faces": "face", "edges": "edge", "vertices": "vertex"}


@dataclass(frozen=True)
class EntityChange:
    """One entity's fate. ``original`` / ``updated``: indices (None on the side it lacks);
    ``body``: the label of its body ('' in a part of one body); ``type``: surface or curve type
    ('' for a vertex); ``name``: the original's name for it (else the updated's), None without;
    ``details``: what changed, in words; ``size``: area (mm²) or length (mm), 0 for a vertex;
    ``shift``: how far it moved against its body (mm); ``also`` / ``merged``: a split's further
    pieces, a merge's further originals."""

    kind: Kind
    change: ReportClass
    original: int | None
    updated: int | None
    body: str
    type: str
    name: str | None
    details: tuple[str, ...]
    size: float
    shift: float = 0.0
    also: tuple[int, ...] = ()
    merged: tuple[int, ...] = ()

    @property
    def label(self) -> str:
        """``o12 → u14``, ``o12`` (removed) or ``u14`` (added)."""
        sides = [
            f"o{self.original}" if self.original is not None else "",
            f"u{self.updated}" if self.updated is not None else "",
        ]
        return " → ".join(s for s in sides if s)


@dataclass(frozen=True)
class FileFacts:
    """What identifies one input: its path as given, file name, sha256, size in bytes, format
    and entity counts (lengths are millimetres: the reader converts every file to mm)."""

    path: str
    name: str
    sha256: str
    bytes: int
    fmt: str
    counts: dict[str, int]


@dataclass(frozen=True)
class BodyLine:
    """One row of the body correspondence, for people: labels ('-' for none), change, motion,
    and how many of the pair's faces fall in each class."""

    original: str
    updated: str
    change: BodyChange
    motion: str
    faces: dict[str, int] = field(default_factory=dict)


@dataclass
class Difference:
    """The change list of a pair: both files, how the updated part was aligned (one sentence),
    the body rows (one per body pair; empty for a part of one body) and every entity."""

    original: FileFacts
    updated: FileFacts
    method: str
    alignment: str
    bodies: list[BodyLine]
    entities: list[EntityChange]
    #: what became of each recognised feature: the matches file's ``features`` rows
    features: list[dict[str, Any]] = field(default_factory=list)

    def of(self, kind: Kind, changed: bool = True) -> list[EntityChange]:
        """The entities of one type (only the changed ones unless ``changed`` is False), in
        :data:`REPORT_CLASSES` order, then by index."""
        rows = [e for e in self.entities if e.kind == kind and (e.change != "unchanged" or not changed)]
        return sorted(rows, key=_order)

    def counts(self, kind: Kind) -> dict[ReportClass, int]:
        """How many entities of ``kind`` fall in each class (added counted on the updated part,
        the rest once per match or removed original)."""
        out = dict.fromkeys(REPORT_CLASSES, 0)
        for e in self.entities:
            if e.kind == kind:
                out[e.change] += 1
        return out

    def classes(self, kind: Kind, side: Side) -> list[ReportClass]:
        """The class of every entity of one side (a split's pieces and a merge's originals
        share their match's class); ``unchanged`` for any entity no row names."""
        n = (self.original if side == "original" else self.updated).counts[kind]
        out: list[ReportClass] = ["unchanged"] * n
        for e in self.entities:
            if e.kind != kind:
                continue
            main, more = (e.original, e.merged) if side == "original" else (e.updated, e.also)
            for k in (main, *more) if main is not None else ():
                out[k] = e.change
        return out

    def summary(self) -> list[str]:
        """One line per entity type: ``faces 193: 165 unchanged, 14 modified, 3 moved, 11 added, 2 removed``."""
        lines = []
        for kind in KINDS:
            c = self.counts(kind)
            parts = [f"{c[k]} {k}" for k in ("unchanged", "modified", "moved", "added", "removed")]
            lines.append(f"{kind} {self.updated.counts[kind]}: " + ", ".join(parts))
        return lines


def _order(e: EntityChange) -> tuple[int, int, int]:
    first = e.original if e.original is not None else -1
    return (REPORT_CLASSES.index(e.change), first, e.updated if e.updated is not None else -1)


def number(x: float) -> str:
    """A length or area for people: three decimals at most, one at least (``2.0``, ``3.175``)."""
    if abs(x) >= 100:
        return f"{x:.1f}"
    s = f"{x:.3f}".rstrip("0")
    return s + "0" if s.endswith(".") else s


def direction(v: np.ndarray) -> str:
    """A unit direction in words: ``+Z`` within 1° of an axis, else its rounded components."""
    u = v / max(float(np.linalg.norm(v)), 1e-300)
    k = int(np.argmax(np.abs(u)))
    if abs(u[k]) >= np.cos(np.radians(1.0)):
        return ("+" if u[k] > 0 else "-") + "XYZ"[k]
    return "(" + ", ".join(f"{c:.2f}" for c in u) + ")"


def facts(part: Part) -> FileFacts:
    """:class:`FileFacts` of a loaded part."""
    p = Path(part.path)
    size = p.stat().st_size if p.is_file() else 0
    return FileFacts(str(part.path), p.name, part.sha256 or "", size, part.fmt, dict(part.counts()))


def motion_words(matrix: np.ndarray | None) -> str:
    """A rigid motion (4×4, mm) in words: ``turned 90.0° about +Z, moved 12.0 mm along +X``."""
    if matrix is None:
        return "not found"
    # an in-function import keeps the layer's import list short; alignment is a leaf module
    from brepmatch.matching.alignment import rotation_angle_deg, rotation_axis

    words = []
    angle = rotation_angle_deg(matrix[:3, :3])
    if angle >= 0.05:  # what "turned 0.1°" shows; the motions registration finds carry noise below it
        words.append(f"turned {angle:.1f}° about {direction(rotation_axis(matrix[:3, :3]))}")
    t = matrix[:3, 3]
    if np.linalg.norm(t) >= 5e-4:
        words.append(f"moved {number(float(np.linalg.norm(t)))} mm along {direction(t)}")
    return ", ".join(words) or "in place"


def motions(part: Part, matches: Matches, kind: Kind, side: Side = "original") -> np.ndarray:
    """(n, 4, 4): for each entity of ``kind`` of ``part`` (the ``side`` of the pair it is), the
    rigid motion (mm) that carries its original body onto its updated body: the body pair's own,
    else the whole part's when registration applied one, else the identity."""
    n = part.counts()[kind]
    al = matches.alignment
    out = np.tile(al.matrix if al is not None and al.applied else np.eye(4), (n, 1, 1))
    if part.bodies and matches.bodies:
        at = body_index(part, kind)
        for row in matches.bodies:
            k = row.original if side == "original" else row.updated
            if k is not None and row.transform is not None:
                out[at == k] = row.transform
    return out


class _Compared:
    """The geometric comparison of one matched pair: same shape kept?, shift (mm, updated
    frame), the shift in the original's frame, and the details that say what differs."""

    def __init__(self) -> None:
        self.same = True
        self.shift = np.zeros(3)
        self.shift_original = np.zeros(3)
        self.details: list[str] = []

    def differs(self, text: str) -> None:
        self.same = False
        self.details.append(text)

    @classmethod
    def displaced(cls, a: np.ndarray, b: np.ndarray, m: np.ndarray) -> _Compared:
        """The comparison's start: point ``a`` (original) carried by ``m`` against ``b`` (updated)."""
        out = cls()
        out.shift = b - (m[:3, :3] @ a + m[:3, 3])
        out.shift_original = m[:3, :3].T @ out.shift
        return out


def _compare_faces(o: Part, u: Part, i: int, j: int, m: np.ndarray, tol: float) -> _Compared:
    so, su, fo, fu = o.features.surfaces, u.features.surfaces, o.features.face, u.features.face
    r, t = m[:3, :3], m[:3, 3]
    out = _Compared.displaced(fo[i, F["centroid"]], fu[j, F["centroid"]], m)
    kind_o, kind_u = SURFACE_TYPES[so.code[i]], SURFACE_TYPES[su.code[j]]
    if kind_o != kind_u:
        out.differs(f"{kind_o} → {kind_u}")
    else:
        _same_surface(out, kind_o, (so.radii[i], so.angle[i]), (su.radii[j], su.angle[j]), tol)
        za, zb = r @ so.frame[i, 3], su.frame[j, 3]
        if kind_o != "sphere" and np.linalg.norm(za) > 0.5 and np.linalg.norm(zb) > 0.5:
            turn = float(np.degrees(np.arccos(np.clip(abs(za @ zb), 0.0, 1.0))))
            if turn > 0.01:
                out.differs(f"{'normal' if kind_o == 'plane' else 'axis'} turned {turn:.2f}°")
    ao, au = float(fo[i, F["area"]][0]), float(fu[j, F["area"]][0])
    po, pu = float(fo[i, F["perimeter"]][0]), float(fu[j, F["perimeter"]][0])
    if abs(au - ao) > tol * max(po, pu, tol):
        out.differs(f"area {number(ao)} → {number(au)} mm² ({100 * (au - ao) / max(ao, 1e-12):+.1f} %)")
    elif abs(pu - po) > 2 * tol:
        out.differs(f"boundary {number(po)} → {number(pu)} mm")
    if out.same and kind_o == kind_u:  # a boundary that changed inside keeps area and perimeter
        ia, ib = r @ so.inertia[i] @ r.T, su.inertia[j]
        if np.linalg.norm(ib - ia) > INERTIA_RTOL * max(float(np.linalg.norm(ia)), 1e-300):
            out.differs("boundary changed")
    if not out.same and kind_o == kind_u:
        out.details += _placement_words(kind_o, r.T, r @ so.frame[i, 0] + t, su.frame[j, 0], zb, out.shift, tol)
    return out


def _same_surface(
    out: _Compared, kind: str, a: tuple[np.ndarray, float], b: tuple[np.ndarray, float], tol: float
) -> None:
    """Radii and angles of two surfaces of one type."""
    (ra, anga), (rb, angb) = a, b
    label = {"cylinder": "radius", "sphere": "radius", "cone": "radius", "torus": "major radius"}.get(kind)
    if label and abs(rb[0] - ra[0]) > tol:
        out.differs(f"{label} {number(ra[0])} → {number(rb[0])} mm")
    if kind == "torus" and abs(rb[1] - ra[1]) > tol:
        out.differs(f"minor radius {number(ra[1])} → {number(rb[1])} mm")
    if kind == "cone" and abs(angb - anga) > 1e-4:
        out.differs(f"half-angle {np.degrees(anga):.2f}° → {np.degrees(angb):.2f}°")


def _placement_words(
    kind: str, back: np.ndarray, loc_a: np.ndarray, loc_b: np.ndarray, axis: np.ndarray, shift: np.ndarray, tol: float
) -> list[str]:
    """Where a modified surface went: a plane's offset along its normal, an axis's or a
    centre's shift (``back`` turns updated-frame vectors into the original's frame)."""
    if kind == "plane":
        off = float(shift @ axis)
        return (
            [f"offset {number(abs(off))} mm along {direction(back @ (axis * np.sign(off)))}"] if abs(off) > tol else []
        )
    if kind in ("cylinder", "cone"):
        d = loc_b - loc_a
        d, what = d - (d @ axis) * axis, "axis"
    elif kind in ("sphere", "torus"):
        d, what = loc_b - loc_a, "centre"
    else:
        return []
    n = float(np.linalg.norm(d))
    return [f"{what} moved {number(n)} mm along {direction(back @ d)}"] if n > tol else []


def _compare_edges(o: Part, u: Part, i: int, j: int, m: np.ndarray, tol: float) -> _Compared:
    co, cu, eo, eu = o.features.edges.curves, u.features.edges.curves, o.features.edge, u.features.edge
    r = m[:3, :3]
    out = _Compared.displaced(eo[i, E["centroid"]], eu[j, E["centroid"]], m)
    kind_o, kind_u = CURVE_TYPES[co.code[i]], CURVE_TYPES[cu.code[j]]
    if kind_o != kind_u:
        out.differs(f"{kind_o} → {kind_u}")
    elif kind_o in ("circle", "ellipse"):
        names = ("radius", "minor radius") if kind_o == "circle" else ("major radius", "minor radius")
        for k in range(1 if kind_o == "circle" else 2):
            if abs(cu.radii[j, k] - co.radii[i, k]) > tol:
                out.differs(f"{names[k]} {number(co.radii[i, k])} → {number(cu.radii[j, k])} mm")
    lo, lu = float(co.length[i]), float(cu.length[j])
    if abs(lu - lo) > tol:
        out.differs(f"now {number(lu)} mm long (was {number(lo)} mm)")
    if kind_o == kind_u and kind_o in ("line", "circle", "ellipse"):
        za, zb = r @ co.frame[i, 3], cu.frame[j, 3]
        turn = float(np.degrees(np.arccos(np.clip(abs(za @ zb), 0.0, 1.0))))
        if turn > 0.01:
            out.differs(f"{'direction' if kind_o == 'line' else 'plane'} turned {turn:.2f}°")
    return out


def _compare_vertices(o: Part, u: Part, i: int, j: int, m: np.ndarray, tol: float) -> _Compared:
    return _Compared.displaced(o.features.vertex[i, V["point"]], u.features.vertex[j, V["point"]], m)


COMPARE = {"faces": _compare_faces, "edges": _compare_edges, "vertices": _compare_vertices}


def _classed(m: Match, got: _Compared, tol: float) -> tuple[ReportClass, list[str]]:
    """The class of one match and its words (see the module)."""
    shift = float(np.linalg.norm(got.shift))
    moved = [f"moved {number(shift)} mm along {direction(got.shift_original)}"] if shift > tol else []
    pieces = []
    if m.also:
        pieces.append(f"split into {1 + len(m.also)}: " + ", ".join(f"u{x}" for x in (m.updated, *m.also)))
    if m.merged:
        pieces.append(f"merged from {1 + len(m.merged)}: " + ", ".join(f"o{x}" for x in (m.original, *m.merged)))
    if pieces:
        return "modified", pieces + got.details
    if got.same and moved:
        return "moved", moved
    if got.same:
        same = m.change in ("unchanged", "moved")  # coincides where its body's motion puts it
        return ("unchanged", []) if same else ("modified", [f"differs by less than {number(tol)} mm"])
    return "modified", (moved if m.change == "moved" else []) + got.details


def _names(part: Part, kind: Kind) -> list[str | None]:
    items = (part.attributes or {}).get(kind) or []
    out: list[str | None] = [None] * part.counts()[kind]
    for k, attrs in enumerate(items[: len(out)]):
        if attrs and attrs.get("name"):
            out[k] = str(attrs["name"])
    return out


def short_labels(part: Part) -> list[str]:
    """Per body, the shortest end of its instance path (``a/b/c`` → ``c``, else ``b/c``, ...)
    that no other body of the part ends with: how a person tells the bodies apart."""
    paths = [b.instance or (b.name,) for b in part.bodies]
    out = []
    for k, path in enumerate(paths):
        for n in range(1, len(path) + 1):
            end = path[-n:]
            if all(other[-n:] != end for j, other in enumerate(paths) if j != k):
                break
        out.append("/".join(end))
    return out


def _body_labels(part: Part, kind: Kind) -> list[str]:
    if len(part.bodies) < 2:
        return [""] * part.counts()[kind]
    at, names = body_index(part, kind), short_labels(part)
    return [names[k] if k >= 0 else "" for k in at.tolist()]


def _type_names(part: Part, kind: Kind) -> list[str]:
    if kind == "faces":
        return [SURFACE_TYPES[c] for c in part.features.surfaces.code.tolist()]
    if kind == "edges":
        return [CURVE_TYPES[c] for c in part.features.edges.curves.code.tolist()]
    return [""] * part.counts()[kind]


def _sizes(part: Part, kind: Kind) -> np.ndarray:
    if kind == "faces":
        return part.features.face[:, F["area"]][:, 0]
    if kind == "edges":
        return part.features.edges.curves.length
    return np.zeros(part.counts()[kind])


def _unmatched(part: Part, kind: Kind, change: ReportClass, idx: list[int]) -> list[EntityChange]:
    """Entities without a partner on one side, described by what they are and where."""
    names, bodies, types, sizes = (
        _names(part, kind),
        _body_labels(part, kind),
        _type_names(part, kind),
        _sizes(part, kind),
    )
    out = []
    for k in idx:
        if kind == "faces":
            words = f"area {number(float(sizes[k]))} mm²"
        elif kind == "edges":
            words = f"{number(float(sizes[k]))} mm long"
        else:
            words = "at (" + ", ".join(number(float(c)) for c in part.features.vertex[k, V["point"]]) + ")"
        o, u = (k, None) if change == "removed" else (None, k)
        out.append(EntityChange(kind, change, o, u, bodies[k], types[k], names[k], (words,), float(sizes[k])))
    return out


def difference(
    original: Part, updated: Part, matches: Matches, features: list[dict[str, Any]] | None = None
) -> Difference:
    """The change list of a matched pair (``updated`` as loaded, in its own frame: each body's
    motion from ``matches`` is taken out before shapes are compared). ``features``: the matches
    file's ``features`` rows when the caller has them (else they are worked out here)."""
    tol = REPORT_FRACTION * Tolerances.for_pair(original, updated).delta / DEFAULT_DELTA_FRACTION
    entities: list[EntityChange] = []
    for kind in KINDS:
        motions_o = motions(original, matches, kind)
        names_o, names_u = _names(original, kind), _names(updated, kind)
        bodies, types, sizes = _body_labels(original, kind), _type_names(original, kind), _sizes(original, kind)
        for m in matches.of(kind):
            got = COMPARE[kind](original, updated, m.original, m.updated, motions_o[m.original], tol)
            change, words = _classed(m, got, tol)
            shift = float(np.linalg.norm(got.shift)) if change == "moved" else 0.0
            name = names_o[m.original] or names_u[m.updated]
            entities.append(
                EntityChange(
                    kind,
                    change,
                    m.original,
                    m.updated,
                    bodies[m.original],
                    types[m.original],
                    name,
                    tuple(words),
                    float(sizes[m.original]),
                    shift,
                    m.also,
                    m.merged,
                )
            )
        entities += _unmatched(original, kind, "removed", matches.unmatched(kind, "original", original.counts()[kind]))
        entities += _unmatched(updated, kind, "added", matches.unmatched(kind, "updated", updated.counts()[kind]))
    al = matches.alignment
    return Difference(
        facts(original),
        facts(updated),
        matches.method,
        al.describe() if al else "not registered",
        _body_lines(original, updated, matches, entities),
        entities,
        features if features is not None else [row.to_json() for row in feature_changes(original, updated, matches)],
    )


def _body_lines(original: Part, updated: Part, matches: Matches, entities: list[EntityChange]) -> list[BodyLine]:
    """One line per body pair, with its faces counted by class (a part of one body: none)."""
    if len(original.bodies) < 2 and len(updated.bodies) < 2:
        return []
    names = (short_labels(original), short_labels(updated))
    label = lambda part, k: names[part is updated][k] if k is not None else "-"  # noqa: E731
    at_o, at_u = body_index(original, "faces"), body_index(updated, "faces")
    out = []
    for r in matches.bodies:
        counts = dict.fromkeys(REPORT_CLASSES, 0)
        for e in (e for e in entities if e.kind == "faces"):
            mine = (e.original is not None and at_o[e.original] == r.original) or (
                e.original is None and e.updated is not None and at_u[e.updated] == r.updated
            )
            counts[e.change] += int(mine)
        paired = r.original is not None and r.updated is not None
        out.append(
            BodyLine(
                label(original, r.original),
                label(updated, r.updated),
                r.change,
                motion_words(r.transform) if paired else "",
                {str(k): v for k, v in counts.items()},
            )
        )
    return out
