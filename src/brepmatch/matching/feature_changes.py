"""What became of each feature: the holes, slots, bosses, pockets, fillet chains and patterns
recognised on both parts (:mod:`brepmatch.recognition`), paired through the face matches.

A feature of the original *goes to* the feature of the same kind on the updated part that holds
the most partners of its faces (a face's partner and its pieces); two features are paired when
each goes to the other. Then a pair is ``carried`` when its parameters agree (sizes within
:data:`SIZE_RTOL` of the part, the place within it once the original is moved as its body
moved), else ``adapted``, with each changed parameter old → new; a feature whose faces lead to
several features of its kind equally is ``ambiguous``, with those as candidates, and so is one
whose faces found no partner while the updated part holds unpaired features of its kind and
sizes (it may have moved there: those are its candidates); any other original feature is
``removed``, and an updated feature no original one goes to or names as a candidate is
``added``. A hole or slot removed where a hole or slot was added (the one's axis parallel to
the other's and passing within it, their depths overlapping) is the one opening changed: in
size or form (``adapted``, ``diameter`` or ``form`` old → new) or in kind (``kind`` old → new,
the updated side's kind in ``updated_kind``), when each is the other's only such partner;
``ambiguous`` with its candidates when it has several. A pattern member left without a partner
while others of its pattern paired takes the member in its place of the one updated pattern
they paired into (same kind, arrangement and counts), when the pattern's symmetries that agree
with the paired members all put it there; failing that, the one added feature like it that
lies on the row's line or the ring, seen along its axis (moved along the pattern: its depth and
step lengths may change with the material there, see :data:`ALONG_CHANGES`), when no other
member could be that one. Patterns pair the same way through their members' pairs, and list
their members' pairs in pattern order.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal, TypeVar

import numpy as np

from brepmatch.recognition import Recognised, Slot
from brepmatch.recognition.geometry import listed
from brepmatch.recognition.patterns import symmetries

if TYPE_CHECKING:
    from collections.abc import Sequence

    from brepmatch.loading.part import Part
    from brepmatch.matching.result import Matches

T = TypeVar("T")
FeatureName = Literal["hole", "slot", "boss", "pocket", "fillet", "chamfer", "pattern"]
FeatureChangeName = Literal["carried", "adapted", "ambiguous", "removed", "added"]
#: the list of :class:`~brepmatch.recognition.Recognised` each feature name indexes
LISTS: dict[FeatureName, str] = {
    "hole": "holes",
    "slot": "slots",
    "boss": "bosses",
    "pocket": "pockets",
    "fillet": "fillets",
    "chamfer": "chamfers",
    "pattern": "patterns",
}
#: the feature name of each list (``"holes"`` -> ``"hole"``)
KIND_OF: dict[str, FeatureName] = {key: kind for kind, key in LISTS.items()}
#: sizes and places agree within this share of the larger part's box diagonal
SIZE_RTOL = 1e-5
#: the parameters compared per feature (a place, ``position``, besides for those that have one)
SIZES: dict[FeatureName, tuple[str, ...]] = {
    "hole": ("form", "through", "diameter", "depth", "steps"),
    "slot": ("through", "width", "length", "depth"),
    "boss": ("diameter", "height"),
    "pocket": ("depth", "length", "width", "corner_radius"),
    "fillet": ("kind", "radius", "length"),
    "chamfer": ("distances", "length"),
    "pattern": ("kind", "of", "counts", "pitches", "radius"),
}


@dataclass(frozen=True)
class FeatureChange:
    """One row of the ``features`` section: indices into the kind's list on each side (None on
    the side it lacks), the change, each changed parameter (name, old, new), the candidates of
    an ambiguous feature (updated indices) and, for a pattern, its members' pairs in pattern
    order (updated member feature index, or None)."""

    kind: FeatureName
    original: int | None
    updated: int | None
    change: FeatureChangeName
    changed: tuple[tuple[str, Any, Any], ...] = ()
    candidates: tuple[int, ...] = ()
    members: tuple[int | None, ...] = ()
    #: a pattern's: the list its members index (``holes``, ``slots``, ...)
    of: str | None = None
    #: the updated feature's kind (its pattern's members' list) where it is not the original's
    updated_kind: FeatureName | None = None
    updated_of: str | None = None

    def to_json(self) -> dict[str, Any]:
        """The entry as the matches file writes it (docs/formats.md)."""
        out: dict[str, Any] = {
            "kind": self.kind,
            "original": self.original,
            "updated": self.updated,
            "change": self.change,
        }
        if self.changed:
            out["changed"] = {name: [old, new] for name, old, new in self.changed}
        if self.candidates:
            out["candidates"] = list(self.candidates)
        if self.of is not None:
            out["of"] = self.of
        if self.updated_kind is not None:
            out["updated_kind"] = self.updated_kind
        if self.updated_of is not None:
            out["updated_of"] = self.updated_of
        if self.members:
            out["members"] = list(self.members)
        return out


def _partners(matches: Matches) -> dict[int, list[int]]:
    """Original face -> its updated partner and pieces."""
    return {m.original: [m.updated, *m.also] for m in matches.faces}


def _motion(original: Part, matches: Matches, face: int) -> np.ndarray:
    """The motion that carries the original's body holding ``face`` onto its partner."""
    for row in matches.bodies:
        if row.original is not None and row.transform is not None and face in original.bodies[row.original].of("faces"):
            return np.asarray(row.transform, dtype=float)
    if matches.alignment is not None:
        return np.asarray(matches.alignment.matrix, dtype=float)
    return np.eye(4)


def _changed(kind: FeatureName, x: Any, y: Any, motion: np.ndarray, tol: float) -> tuple[tuple[str, Any, Any], ...]:
    """The parameters of ``x`` that ``y`` has otherwise (rounded as the file writes them)."""
    dx, dy = x.describe(), y.describe()
    out = []
    for name in SIZES[kind]:
        a, b = dx[name], dy[name]
        if isinstance(a, float | int) and not isinstance(a, bool):
            same = abs(float(a) - float(b)) <= tol
        elif isinstance(a, list):
            aa, bb = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
            same = aa.shape == bb.shape and (aa.size == 0 or float(np.abs(aa - bb).max()) <= tol)
        else:
            same = a == b
        if not same:
            out.append((name, a, b))
    if "position" in dx:
        out += _moved_place(x, y, motion, tol)
    return tuple(out)


def _moved_place(x: Any, y: Any, motion: np.ndarray, tol: float) -> tuple[tuple[str, Any, Any], ...]:
    """``("position", old, new)`` when ``x``'s place, moved by ``motion``, is not ``y``'s
    (rounded as the file writes them), else nothing."""
    moved = motion[:3, :3] @ _place(x) + motion[:3, 3]
    to = _place(y)
    return (("position", listed(moved), listed(to)),) if float(np.linalg.norm(moved - to)) > tol else ()


def _place(x: Any) -> np.ndarray:
    """Where a feature is: a through hole's or slot's middle on its axis (either end may be the
    one it is entered from), else its ``position``."""
    p = np.asarray(x.position, dtype=float)
    return p + 0.5 * x.depth * np.asarray(x.axis, dtype=float) if getattr(x, "through", False) else p


def _goes_to(xs: Sequence[Sequence[T]], ys: Sequence[Sequence[T]], to: dict[T, list[T]]) -> list[Counter[int]]:
    """Per feature of ``xs`` (each a list of its parts), how many of its parts' partners (through
    ``to``) each feature of ``ys`` holds."""
    owner = {f: k for k, y in enumerate(ys) for f in y}
    return [Counter(owner[g] for f in x for g in to.get(f, ()) if g in owner) for x in xs]


def _paired(
    votes_a: list[Counter[int]], votes_b: list[Counter[int]]
) -> tuple[dict[int, int], dict[int, tuple[int, ...]]]:
    """(original -> updated for mutual best choices, original -> candidates where its best is shared)."""
    pairs, ambiguous = {}, {}
    for i, v in enumerate(votes_a):
        if not v:
            continue
        top = max(v.values())
        best = sorted(j for j, n in v.items() if n == top)
        if len(best) > 1:
            ambiguous[i] = tuple(best)
            continue
        j = best[0]
        back = votes_b[j]
        if back and max(back.values()) == back[i] and sum(n == back[i] for n in back.values()) == 1:
            pairs[i] = j
    return pairs, ambiguous


def feature_changes(
    original: Part, updated: Part, matches: Matches, found: tuple[Recognised, Recognised] | None = None
) -> list[FeatureChange]:
    """Every feature's row (see the module): the original's in order, then the added ones.
    ``found``: what recognition found on each part, when the caller has it already."""
    ra, rb = found or (original.recognised(), updated.recognised())
    tol = SIZE_RTOL * max(original.size(), updated.size(), 1e-9)
    to = _partners(matches)
    back: dict[int, list[int]] = {}
    for f, gs in to.items():
        for g in gs:
            back.setdefault(g, []).append(f)
    rows: list[FeatureChange] = []
    paired: dict[str, dict[int, int]] = {}
    for kind, key in LISTS.items():
        if kind == "pattern":
            continue
        xs, ys = getattr(ra, key), getattr(rb, key)
        fa, fb = [x.faces for x in xs], [y.faces for y in ys]
        pairs, ambiguous = _paired(_goes_to(fa, fb, to), _goes_to(fb, fa, back))
        paired[key] = pairs
        rows += _rows(kind, xs, ys, pairs, ambiguous, original, matches, tol)
    rows, in_place = _changes_in_place(rows, ra, rb, (original, matches, tol))
    rows, placed = _by_place(rows, ra, rb, (original, matches, tol))
    rows, moved = _along(rows, ra, rb, (original, matches, tol))
    for (kind, i), j in (placed | moved).items():
        paired[LISTS[kind]][i] = j
    rows += _pattern_rows(ra, rb, paired, in_place, rows, (original, matches, tol))
    return rows


def _rows(
    kind: FeatureName,
    xs: list[Any],
    ys: list[Any],
    pairs: dict[int, int],
    ambiguous: dict[int, tuple[int, ...]],
    original: Part,
    matches: Matches,
    tol: float,
) -> list[FeatureChange]:
    rows = []
    for i, x in enumerate(xs):
        if i in pairs:
            changed = _changed(kind, x, ys[pairs[i]], _motion(original, matches, x.faces[0]), tol)
            rows.append(FeatureChange(kind, i, pairs[i], "adapted" if changed else "carried", changed))
        elif i in ambiguous:
            rows.append(FeatureChange(kind, i, None, "ambiguous", candidates=ambiguous[i]))
        elif alike := _look_alikes(kind, x, ys, set(pairs.values()), tol):
            rows.append(FeatureChange(kind, i, None, "ambiguous", candidates=alike))
        else:
            rows.append(FeatureChange(kind, i, None, "removed"))
    spoken = set(pairs.values()) | {j for r in rows for j in r.candidates}
    rows += [FeatureChange(kind, None, j, "added") for j in range(len(ys)) if j not in spoken]
    return rows


#: the kinds one may become the other (a hole elongated into a slot, a slot drilled as a hole)
CHANGING_KINDS: tuple[FeatureName, ...] = ("hole", "slot")
#: two features' axes are parallel within this (1 - |cos|)
AXIS_TOL = 1e-6


def _footprint(x: Any) -> tuple[np.ndarray, np.ndarray, float]:
    """A hole's or slot's ends where it opens (two points: the slot's end centres, the hole's
    axis point twice) and its half width (mm)."""
    p = np.asarray(x.position, dtype=float)
    if isinstance(x, Slot):
        half = 0.5 * max(x.length - x.width, 0.0) * np.asarray(x.direction, dtype=float)
        return p - half, p + half, 0.5 * x.width
    return p, p, 0.5 * x.diameter


def _within(
    points: tuple[np.ndarray, np.ndarray], outline: tuple[np.ndarray, np.ndarray, float], flat: np.ndarray, tol: float
) -> bool:
    """Whether both ``points``, seen along the axis (``flat`` projects across it), lie within
    ``outline`` (a segment's ends and a half width)."""
    e0, e1, half = outline
    span = flat @ (e1 - e0)
    for q in points:
        d = flat @ (q - e0)
        t = float(np.clip(d @ span / max(float(span @ span), 1e-300), 0.0, 1.0))
        if float(np.linalg.norm(d - t * span)) > half + tol:
            return False
    return True


def _in_place(x: Any, y: Any, motion: np.ndarray, tol: float) -> bool:
    """Whether ``x`` (moved by ``motion``) and ``y`` are one opening changed in kind: parallel
    axes, the one's ends within the other's outline seen along the axis, their depths overlapping."""
    turn, shift = motion[:3, :3], motion[:3, 3]
    ax, ay = turn @ np.asarray(x.axis, dtype=float), np.asarray(y.axis, dtype=float)
    if 1.0 - abs(float(ax @ ay)) > AXIS_TOL:
        return False
    a0, a1, ra = _footprint(x)
    a0, a1 = turn @ a0 + shift, turn @ a1 + shift
    b0, b1, rb = _footprint(y)
    flat = np.eye(3) - np.outer(ay, ay)  # across the axis
    if not (_within((b0, b1), (a0, a1, ra), flat, tol) or _within((a0, a1), (b0, b1, rb), flat, tol)):
        return False
    reach = [
        sorted((float(ay @ p), float(ay @ p) + d * float(ay @ a))) for p, d, a in ((a0, x.depth, ax), (b0, y.depth, ay))
    ]
    return min(reach[0][1], reach[1][1]) - max(reach[0][0], reach[1][0]) > tol


def _changes_in_place(
    rows: list[FeatureChange], ra: Recognised, rb: Recognised, context: tuple[Part, Matches, float]
) -> tuple[list[FeatureChange], dict[tuple[str, int], tuple[str, int]]]:
    """``rows`` with each removed hole or slot that an added one took the place of (see the
    module) paired with it, or made ambiguous; and the pairs as ``{(list, original index): (list,
    updated index)}`` (a slot become a hole, or a hole become another hole)."""
    original, matches, tol = context
    gone = [
        (r.kind, r.original)
        for r in rows
        if r.change == "removed" and r.kind in CHANGING_KINDS and r.original is not None
    ]
    new = [
        (r.kind, r.updated) for r in rows if r.change == "added" and r.kind in CHANGING_KINDS and r.updated is not None
    ]
    feature = lambda r, kind, i: getattr(r, LISTS[kind])[i]  # noqa: E731
    near: dict[tuple[FeatureName, int], list[tuple[FeatureName, int]]] = {}
    for kx, i in gone:
        x = feature(ra, kx, i)
        motion = _motion(original, matches, x.faces[0])
        near[(kx, i)] = [(ky, j) for ky, j in new if _in_place(x, feature(rb, ky, j), motion, tol)]
    claimed = Counter(y for ys in near.values() for y in ys)
    out: list[FeatureChange] = []
    in_place: dict[tuple[str, int], tuple[str, int]] = {}
    told: set[tuple[FeatureName, int]] = set()
    for r in rows:
        ys = near.get((r.kind, r.original), []) if r.change == "removed" and r.original is not None else []
        if len(ys) == 1 and claimed[ys[0]] == 1 and r.original is not None:
            (ky, j), x = ys[0], feature(ra, r.kind, r.original)
            y, motion = feature(rb, ky, j), _motion(original, matches, x.faces[0])
            if ky == r.kind:
                out.append(FeatureChange(r.kind, r.original, j, "adapted", _changed(ky, x, y, motion, tol)))
            else:
                changed: tuple[tuple[str, Any, Any], ...] = (("kind", r.kind, ky), *_moved_place(x, y, motion, tol))
                out.append(FeatureChange(r.kind, r.original, j, "adapted", changed, updated_kind=ky))
            in_place[(LISTS[r.kind], r.original)] = (LISTS[ky], j)
        elif ys:
            ys = [y for y in ys if y[0] == r.kind] or ys  # candidates of one kind: its own where it has any
            ky, candidates = ys[0][0], tuple(j for _, j in ys)
            other = None if ky == r.kind else ky
            out.append(FeatureChange(r.kind, r.original, None, "ambiguous", candidates=candidates, updated_kind=other))
        else:
            out.append(r)
            continue
        told |= set(ys)
    return [r for r in out if not (r.change == "added" and (r.kind, r.updated) in told)], in_place


def _by_place(
    rows: list[FeatureChange], ra: Recognised, rb: Recognised, context: tuple[Part, Matches, float]
) -> tuple[list[FeatureChange], dict[tuple[FeatureName, int], int]]:
    """``rows`` with each pattern member that found no partner paired with the member in its
    place (see the module), and that member's ``added`` row gone; and the pairs so made
    (``{(kind, original index): updated index}``)."""
    original, matches, tol = context
    at = {(r.kind, r.original): k for k, r in enumerate(rows) if r.original is not None and r.updated_kind is None}
    taken = {(r.kind, r.updated) for r in rows if r.updated is not None and r.updated_kind is None}
    out, placed = list(rows), {}
    for p in ra.patterns:
        kind = KIND_OF[p.of]
        if any((kind, m) not in at for m in p.members):
            continue  # a member changed kind: the pattern pairs across kinds
        state = [rows[at[(kind, m)]] for m in p.members]
        anchors = {
            k: r.updated for k, r in enumerate(state) if r.change in ("carried", "adapted") and r.updated is not None
        }
        if not anchors or len(anchors) == len(state):
            continue
        into = [q for q in rb.patterns if (q.of, q.kind, q.counts) == (p.of, p.kind, p.counts)]
        into = [q for q in into if set(anchors.values()) <= set(q.members)]
        if len(into) != 1:
            continue
        q = into[0]
        perms = [s for s in symmetries(p) if all(q.members[s[k]] == j for k, j in anchors.items())]
        for k, r in enumerate(state):
            places = {q.members[s[k]] for s in perms}
            if k in anchors or len(places) != 1 or r.change not in ("ambiguous", "removed") or r.original is None:
                continue
            (j,) = places
            if (kind, j) in taken:
                continue
            x, y = getattr(ra, p.of)[r.original], getattr(rb, p.of)[j]
            changed = _changed(kind, x, y, _motion(original, matches, x.faces[0]), tol)
            out[at[(kind, r.original)]] = FeatureChange(
                kind, r.original, j, "adapted" if changed else "carried", changed
            )
            taken.add((kind, j))
            placed[(kind, r.original)] = j
    gone = {(kind, j) for (kind, _), j in placed.items()}
    return [r for r in out if not (r.change == "added" and (r.kind, r.updated) in gone)], placed


#: what a pattern member moved along its pattern may change besides its place: the depth of the
#: material where it now lies (a hole's step lengths with it; the steps' diameters stay)
ALONG_CHANGES = frozenset({"position", "depth", "steps"})


def _on_pattern(p: Any, x: Any, y: Any, motion: np.ndarray, tol: float) -> bool:
    """Whether ``y`` lies where member ``x`` of pattern ``p`` (moved by ``motion``) could move
    along it: its axis parallel to ``x``'s, and, seen along that axis, on the row's line or on
    the ring (whose axis it shares); never for grids and mirrors."""
    turn, shift = motion[:3, :3], motion[:3, 3]
    ax, ay = turn @ np.asarray(x.axis, dtype=float), np.asarray(y.axis, dtype=float)
    if p.kind not in ("linear", "circular") or 1.0 - abs(float(ax @ ay)) > AXIS_TOL:
        return False
    flat = np.eye(3) - np.outer(ay, ay)  # across the axis: where along it a hole opens varies with depth
    d = flat @ (np.asarray(y.position, dtype=float) - (turn @ np.asarray(p.centre, dtype=float) + shift))
    step = turn @ np.asarray(p.directions[0], dtype=float)
    if p.kind == "linear":
        u = flat @ step
        u = u / max(float(np.linalg.norm(u)), 1e-300)
        return float(np.linalg.norm(d - float(d @ u) * u)) <= tol
    return 1.0 - abs(float(step @ ay)) <= AXIS_TOL and abs(float(np.linalg.norm(d)) - p.radius) <= tol


def _moved_along(kind: FeatureName, x: Any, y: Any, tol: float) -> bool:
    """Whether ``y`` is ``x`` but for what moving along its pattern changes (:data:`ALONG_CHANGES`)."""
    changed = _changed(kind, x, y, np.eye(4), tol)
    if not {c[0] for c in changed} <= ALONG_CHANGES:
        return False
    steps = [c for c in changed if c[0] == "steps"]
    return not steps or [d for d, _ in steps[0][1]] == [d for d, _ in steps[0][2]]


def _along(
    rows: list[FeatureChange], ra: Recognised, rb: Recognised, context: tuple[Part, Matches, float]
) -> tuple[list[FeatureChange], dict[tuple[FeatureName, int], int]]:
    """``rows`` with each pattern member removed from a pattern some of whose members paired,
    paired with the one added feature like it on the pattern's line or ring (see the module)
    when no other member could be that one; and the pairs so made."""
    original, matches, tol = context
    at = {(r.kind, r.original): k for k, r in enumerate(rows) if r.original is not None and r.updated_kind is None}
    added = [(r.kind, r.updated) for r in rows if r.change == "added" and r.updated is not None]
    near: dict[tuple[FeatureName, int], list[int]] = {}
    for p in ra.patterns:
        kind = KIND_OF[p.of]
        state = [rows[at[(kind, m)]] if (kind, m) in at else None for m in p.members]
        if not any(r is not None and r.change in ("carried", "adapted") for r in state):
            continue
        for m, r in zip(p.members, state, strict=True):
            if r is None or r.change != "removed":
                continue  # an ambiguous member has look-alikes of its own sizes: never picked between
            x = getattr(ra, p.of)[m]
            motion = _motion(original, matches, x.faces[0])
            ys = [j for k, j in added if k == kind and _moved_along(kind, x, getattr(rb, p.of)[j], tol)]
            near[(kind, m)] = [j for j in ys if _on_pattern(p, x, getattr(rb, p.of)[j], motion, tol)]
    claimed = Counter((kind, j) for (kind, _), js in near.items() for j in js)
    out, placed = list(rows), {}
    for (kind, i), js in near.items():
        if len(js) != 1 or claimed[(kind, js[0])] != 1:
            continue
        x, y = getattr(ra, LISTS[kind])[i], getattr(rb, LISTS[kind])[js[0]]
        changed = _changed(kind, x, y, _motion(original, matches, x.faces[0]), tol)
        out[at[(kind, i)]] = FeatureChange(kind, i, js[0], "adapted" if changed else "carried", changed)
        placed[(kind, i)] = js[0]
    gone = {(kind, j) for (kind, _), j in placed.items()}
    return [r for r in out if not (r.change == "added" and (r.kind, r.updated) in gone)], placed


def _look_alikes(kind: FeatureName, x: Any, ys: list[Any], taken: set[int], tol: float) -> tuple[int, ...]:
    """The updated features of ``x``'s kind and sizes that nothing was paired with: where its
    faces found no partner, these may still be it (moved), so ``x`` is ambiguous, not removed."""
    same = [
        j
        for j, y in enumerate(ys)
        if j not in taken and not [c for c in _changed(kind, x, y, np.eye(4), tol) if c[0] != "position"]
    ]
    return tuple(same)


def _same_member(ra: Recognised, p: Any, rb: Recognised, q: Any, tol: float) -> bool:
    """Patterns ``p`` and ``q`` repeat features of one size."""
    kind = KIND_OF[p.of]
    x, y = getattr(ra, p.of)[p.members[0]], getattr(rb, q.of)[q.members[0]]
    return not [c for c in _changed(kind, x, y, np.eye(4), tol) if c[0] != "position"]


def _shared(
    rows: list[FeatureChange], of: str, members: tuple[int, ...], tol: float
) -> tuple[tuple[str, Any, Any], ...]:
    """The changes every member of a pattern made alike, as ``member <name>``; ``position`` (the
    first member's) when they all moved by one offset."""
    kind = KIND_OF[of]
    by = {r.original: r for r in rows if r.kind == kind and r.original is not None}
    each = [by[m] for m in members if m in by]
    if len(each) != len(members) or any(r.change != "adapted" for r in each):
        return ()
    common = [c for c in each[0].changed if c[0] != "position" and all(c in r.changed for r in each[1:])]
    out = [(f"member {name}", old, new) for name, old, new in common]
    moves = [c for r in each for c in r.changed if c[0] == "position"]
    if len(moves) == len(each):
        offsets = np.array([np.subtract(new, old) for _, old, new in moves])
        if float(np.abs(offsets - offsets[0]).max()) <= tol:
            out.append(moves[0])
    return tuple(out)


def _held_candidates(p: Any, feature_rows: list[FeatureChange], rb: Recognised) -> tuple[int, ...]:
    """The updated patterns that hold a candidate of a member of ``p``, when every member is
    ambiguous: the pattern is then as ambiguous as its members."""
    kind = KIND_OF[p.of]
    by = {r.original: r for r in feature_rows if r.kind == kind and r.original is not None}
    each = [by.get(m) for m in p.members]
    if not each or any(r is None or r.change != "ambiguous" for r in each):
        return ()
    held = {(LISTS[r.updated_kind or kind], c) for r in each if r is not None for c in r.candidates}
    return tuple(j for j, q in enumerate(rb.patterns) if any((q.of, m) in held for m in q.members))


def _pattern_rows(
    ra: Recognised,
    rb: Recognised,
    paired: dict[str, dict[int, int]],
    in_place: dict[tuple[str, int], tuple[str, int]],
    feature_rows: list[FeatureChange],
    context: tuple[Part, Matches, float],
) -> list[FeatureChange]:
    """The patterns' rows: paired through their members' pairs (``paired`` per list, ``in_place``
    those :func:`_changes_in_place` made, across lists too); a pattern whose members all changed
    alike says so."""
    original, matches, tol = context
    xs = [[(p.of, m) for m in p.members] for p in ra.patterns]
    ys = [[(q.of, m) for m in q.members] for q in rb.patterns]
    member = {(key, i): (key, j) for key, pairs in paired.items() for i, j in pairs.items()} | in_place
    member_to = {a: [b] for a, b in member.items()}
    member_back = {b: [a] for a, b in member.items()}
    pairs, ambiguous = _paired(_goes_to(xs, ys, member_to), _goes_to(ys, xs, member_back))
    rows = []
    for i, p in enumerate(ra.patterns):
        change: FeatureChangeName
        if i not in pairs:
            alike = (
                ambiguous.get(i)
                or tuple(
                    j
                    for j in _look_alikes("pattern", p, rb.patterns, set(pairs.values()), tol)
                    if _same_member(ra, p, rb, rb.patterns[j], tol)
                )
                or _held_candidates(p, feature_rows, rb)
            )
            change = "ambiguous" if alike else "removed"
            rows.append(FeatureChange("pattern", i, None, change, candidates=alike, of=p.of))
            continue
        q = rb.patterns[pairs[i]]
        first = getattr(ra, p.of)[p.members[0]].faces[0]
        changed = _changed("pattern", p, q, _motion(original, matches, first), tol)
        members = tuple(member[(p.of, m)][1] if (p.of, m) in member else None for m in p.members)
        changed += _shared(feature_rows, p.of, p.members, tol)
        rows.append(
            FeatureChange(
                "pattern",
                i,
                pairs[i],
                "adapted" if changed else "carried",
                changed,
                members=members,
                of=p.of,
                updated_of=q.of if q.of != p.of else None,
            )
        )
    spoken = set(pairs.values()) | {j for r in rows for j in r.candidates}
    rows += [
        FeatureChange("pattern", None, j, "added", of=rb.patterns[j].of)
        for j in range(len(rb.patterns))
        if j not in spoken
    ]
    return rows
