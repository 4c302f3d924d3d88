"""Patterns of features: equal holes, slots, bosses or pockets with one axis direction, placed
at regular steps.

Features of one kind are *equal* when their words agree (a hole's form, through or blind) and
their axes and sizes (a hole's diameter, depth and bore steps; a slot's width, length and
depth; a boss's diameter and height; a pocket's depth, extents and corner radius) agree within
the length tolerance; a through hole or slot entered from its other end is the same. Each set of
equal features (two or more) is tried, in this order, as

* ``linear``: on one line at one pitch, ``p_k = p_0 + k * pitch * d``;
* ``grid``: rows of one linear pattern repeated at a second pitch, ``p_ij = p_0 + i u + j v``
  (``u``, ``v`` unit vectors at any angle, at least two rows of at least two);
* ``circular``: three or more on one circle about a line parallel to their axis, at one angular
  pitch (a full ring or an arc of it).

Equal features left in no pattern whose axes are not parallel are then tried in pairs as

* ``mirrored``: two equal features, each the other's mirror image in the plane halfway
  between their places (axis, and a slot's direction, reflected in it); pairs mirrored in one
  plane are one pattern.

A set that is none of these is not a pattern (its members stay features). Places are the
features' ``position`` (a hole's opening, a boss's base, a pocket's floor). Members are ordered
by their place: along the row from the end whose feature comes first in the part, row by row
for a grid, turning right-handed about the axis for a ring, and pair by pair (each pair's
first feature first) for a mirror. Lengths are mm, angles degrees,
measured in the part's own frame, so a turned part has the same patterns (tested).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from brepmatch.recognition.bosses import Boss
from brepmatch.recognition.geometry import PARALLEL_TOL, length_tol, listed
from brepmatch.recognition.holes import Hole
from brepmatch.recognition.pockets import Pocket
from brepmatch.recognition.slots import Slot

if TYPE_CHECKING:
    from collections.abc import Sequence

    from brepmatch.features.compute import Features

PatternKind = Literal["linear", "grid", "circular", "mirrored"]
#: what a pattern repeats: the name of the list of :class:`~brepmatch.recognition.Recognised` its members index
FeatureKind = Literal["holes", "slots", "bosses", "pockets"]
Placed = Hole | Slot | Boss | Pocket


@dataclass(frozen=True)
class Pattern:
    """Equal features at regular places.

    ``of`` names the kind repeated, and ``members`` index the part's features of that kind
    (``Recognised.holes``, ...) in pattern order; ``counts`` are the members per
    direction (``(n,)`` for a row or a ring, ``(n, m)`` for a grid: n per row, m rows);
    ``pitches`` the step per direction (mm; degrees for a ring); ``directions`` the unit step
    directions (a row, a grid's two; a ring's axis, right-handed for its order; a mirror's
    plane normal, from the first member to the second); ``centre`` the first member's opening
    (a ring: its centre on the axis; a mirror: the first pair's middle, on the plane);
    ``radius`` a ring's, mm (0 else). A mirror's ``pitches`` hold the first pair's distance."""

    kind: PatternKind
    members: tuple[int, ...]
    counts: tuple[int, ...]
    pitches: tuple[float, ...]
    directions: tuple[np.ndarray, ...]
    centre: np.ndarray
    radius: float
    of: FeatureKind = "holes"

    def describe(self) -> dict[str, Any]:
        """``inspect --json --features``'s form (docs/formats.md), lengths rounded to 1e-9 mm."""
        return {
            "kind": self.kind,
            "of": self.of,
            "members": list(self.members),
            "counts": list(self.counts),
            "pitches": [round(x, 9) for x in self.pitches],
            "directions": [listed(d, 12) for d in self.directions],
            "centre": listed(self.centre),
            "radius": round(self.radius, 9),
        }

    def entities(self, members: Sequence[Placed]) -> tuple[tuple[int, ...], tuple[int, ...], tuple[int, ...]]:
        """(faces, edges, vertices) of all members, each sorted; ``members`` is the part's list
        of features of kind ``of``."""
        faces = sorted({f for m in self.members for f in members[m].faces})
        edges = sorted({e for m in self.members for e in members[m].edges})
        vertices = sorted({v for m in self.members for v in members[m].vertices})
        return tuple(faces), tuple(edges), tuple(vertices)


def facing(h: Placed, ref: Placed) -> Placed:
    """``h`` seen from the end that faces the way ``ref`` does: a through hole or slot whose axis
    points against ``ref``'s is the same feature entered from its other end."""
    if not isinstance(h, (Hole, Slot)) or not h.through or float(h.axis @ ref.axis) >= 0:
        return h
    if isinstance(h, Hole):
        return replace(h, axis=-h.axis, position=h.position + h.depth * h.axis, steps=h.steps[::-1])
    return replace(h, axis=-h.axis, position=h.position + h.depth * h.axis)


def _signature(x: Placed) -> tuple[tuple[object, ...], list[float]]:
    """(the words, the sizes in mm) that equal features share (see the module)."""
    if isinstance(x, Hole):
        return ("hole", x.form, x.through, len(x.steps)), [x.diameter, x.depth, *(v for st in x.steps for v in st)]
    if isinstance(x, Slot):
        return ("slot", x.through), [x.width, x.length, x.depth]
    if isinstance(x, Boss):
        return ("boss",), [x.diameter, x.height]
    return ("pocket",), [x.depth, x.length, x.width, x.corner_radius]


def _equal(a: Placed, b: Placed, tol: float) -> bool:
    """Same feature up to its place (see the module)."""
    (wa, sa), (wb, sb) = _signature(a), _signature(b)
    if wa != wb or 1 - float(a.axis @ b.axis) > PARALLEL_TOL:
        return False
    return max(abs(x - y) for x, y in zip(sa, sb, strict=True)) <= 2 * tol


def _equal_sets(holes: Sequence[Placed], tol: float) -> list[list[int]]:
    """Sets of two or more equal features, each in part order."""
    sets: list[list[int]] = []
    for i, h in enumerate(holes):
        for s in sets:
            if _equal(holes[s[0]], facing(h, holes[s[0]]), tol):
                s.append(i)
                break
        else:
            sets.append([i])
    return [s for s in sets if len(s) >= 2]


def _row(points: np.ndarray, order: list[int], tol: float) -> tuple[list[int], float, np.ndarray] | None:
    """The members of a row in place order, its pitch and unit direction, or None when the
    points are not on one line at one pitch. ``order`` names the points (hole indices)."""
    ends = np.argsort(np.linalg.norm(points - points[0], axis=1))
    far = points[ends[-1]] - points[0]
    if np.linalg.norm(far) <= tol:
        return None
    d = far / np.linalg.norm(far)
    t = (points - points[0]) @ d
    if np.linalg.norm(points - points[0] - t[:, None] * d, axis=1).max() > tol:
        return None
    k = np.argsort(t)
    if order[int(k[-1])] < order[int(k[0])]:
        k, d, t = k[::-1], -d, -t
    steps = np.diff(t[k])
    pitch = float(steps.mean())
    if pitch <= tol or np.abs(steps - pitch).max() > tol:
        return None
    return [order[int(i)] for i in k], pitch, d


def _linear(points: np.ndarray, order: list[int], tol: float) -> Pattern | None:
    row = _row(points, order, tol)
    if row is None:
        return None
    members, pitch, d = row
    first = points[order.index(members[0])]
    return Pattern("linear", tuple(members), (len(members),), (pitch,), (d,), first, 0.0)


def _lattice(points: np.ndarray, d: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Rows of the points along unit ``d``: (rows x per-row index array, the rows' pitch, the
    unit step from row to row), or None when they are not rows of one pitch, two or more of two or
    more, whose first members are on one line at one pitch."""
    t = (points - points[0]) @ d
    off = points - points[0] - t[:, None] * d
    rows: list[list[int]] = []
    for i in range(len(points)):
        for r in rows:
            if np.linalg.norm(off[i] - off[r[0]]) <= tol:
                r.append(i)
                break
        else:
            rows.append([i])
    n, m = len(rows[0]), len(rows)
    if m < 2 or n < 2 or any(len(r) != n for r in rows):
        return None
    rows = [sorted(r, key=lambda i: t[i]) for r in rows]
    steps = np.array([np.diff(t[r]) for r in rows])
    pitch = float(steps.mean())
    if np.abs(steps - pitch).max() > tol:
        return None
    heads = np.array([points[r[0]] for r in rows])
    across = _row(heads, list(range(m)), tol)
    if across is None:
        return None
    grid = np.array([rows[j] for j in across[0]])
    return grid, np.array([pitch, across[1]]), across[2]


def _grid(points: np.ndarray, order: list[int], tol: float) -> Pattern | None:
    """A full lattice of at least 2 x 2 (see the module), or None. Its first member is the
    corner hole that comes first in the part, its rows run towards that corner's neighbour that
    comes first."""
    if len(points) < 4:
        return None
    dist = np.linalg.norm(points - points[0], axis=1)
    for j in np.argsort(dist)[1:]:
        found = _lattice(points, (points[j] - points[0]) / dist[j], tol)
        if found is not None:
            break
    else:
        return None
    grid, _, _ = found
    idx = np.array(order)[grid]
    corners = [(0, 0), (0, -1), (-1, 0), (-1, -1)]
    r, c = min(corners, key=lambda rc: idx[rc])
    grid = grid[:: 1 if r == 0 else -1, :: 1 if c == 0 else -1]
    if order[grid[1, 0]] < order[grid[0, 1]]:
        grid = grid.T
    u, v = points[grid[0, 1]] - points[grid[0, 0]], points[grid[1, 0]] - points[grid[0, 0]]
    pu, pv = float(np.linalg.norm(u)), float(np.linalg.norm(v))
    members = tuple(order[i] for i in grid.ravel())
    counts = (grid.shape[1], grid.shape[0])
    return Pattern("grid", members, counts, (pu, pv), (u / pu, v / pv), points[grid[0, 0]], 0.0)


def _circular(points: np.ndarray, order: list[int], axis: np.ndarray, tol: float) -> Pattern | None:
    """Three or more points on one circle about a line along ``axis`` at one angular pitch."""
    if len(points) < 3:
        return None
    h = points @ axis
    if np.abs(h - h[0]).max() > tol:
        return None
    e1 = points[1] - points[0] - ((points[1] - points[0]) @ axis) * axis
    if np.linalg.norm(e1) <= tol:
        return None
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    xy = np.stack([(points - points[0]) @ e1, (points - points[0]) @ e2], axis=1)
    # the circle through the points, least squares in the plane across the axis
    A = np.column_stack([2 * xy, np.ones(len(xy))])
    sol, *_ = np.linalg.lstsq(A, (xy**2).sum(axis=1), rcond=None)
    c = sol[:2]
    radius = float(np.sqrt(max(sol[2] + c @ c, 0.0)))
    if radius <= tol or np.abs(np.linalg.norm(xy - c, axis=1) - radius).max() > tol:
        return None
    ang = np.arctan2(xy[:, 1] - c[1], xy[:, 0] - c[0]) % (2 * np.pi)
    k = np.argsort(ang)
    gaps = np.diff(np.r_[ang[k], ang[k[0]] + 2 * np.pi])
    pitch = float(np.sort(gaps)[:-1].mean()) if len(gaps) > 1 else 0.0
    step_tol = tol / radius
    if np.abs(np.sort(gaps)[:-1] - pitch).max() > step_tol:
        return None
    full = abs(float(gaps.max()) - pitch) <= step_tol
    start = int(np.argmax(gaps)) + 1 if not full else int(np.argmin([order[int(i)] for i in k]))
    k = np.roll(k, -start)
    members = [order[int(i)] for i in k]
    centre = points[0] + c[0] * e1 + c[1] * e2
    return Pattern("circular", tuple(members), (len(members),), (float(np.degrees(pitch)),), (axis,), centre, radius)


def _reflect(v: np.ndarray, n: np.ndarray) -> np.ndarray:
    return v - 2.0 * float(v @ n) * n


def _mirror_of(a: Placed, b: Placed, tol: float) -> tuple[np.ndarray, float] | None:
    """(the unit plane normal from ``a`` to ``b``, the plane's offset along it) when ``b`` is
    ``a``'s mirror image (see the module) and their axes are not parallel, else None."""
    (wa, sa), (wb, sb) = _signature(a), _signature(b)
    if wa != wb or max(abs(x - y) for x, y in zip(sa, sb, strict=True)) > 2 * tol:
        return None
    gap = b.position - a.position
    far = float(np.linalg.norm(gap))
    if far <= tol or 1.0 - float(a.axis @ b.axis) <= PARALLEL_TOL:  # one way: a linear pattern's
        return None
    n = gap / far
    if 1.0 - float(_reflect(a.axis, n) @ b.axis) > PARALLEL_TOL:
        return None
    if (
        isinstance(a, Slot)
        and isinstance(b, Slot)
        and 1.0 - abs(float(_reflect(a.direction, n) @ b.direction)) > PARALLEL_TOL
    ):
        return None
    return n, float(n @ (a.position + b.position)) / 2.0


def _mirrored(features: Sequence[Placed], left: list[int], tol: float) -> list[Pattern]:
    """The mirror patterns among the features ``left`` in no other pattern (see the module)."""
    planes: list[tuple[np.ndarray, float, list[tuple[int, int]]]] = []
    used: set[int] = set()
    for k, i in enumerate(left):
        for j in left[k + 1 :]:
            if i in used or j in used or (got := _mirror_of(features[i], features[j], tol)) is None:
                continue
            n, off = got
            for m, o, pairs in planes:
                if (1.0 - float(m @ n) <= PARALLEL_TOL and abs(o - off) <= tol) or (
                    1.0 + float(m @ n) <= PARALLEL_TOL and abs(o + off) <= tol
                ):
                    pairs.append((i, j))
                    break
            else:
                planes.append((n, off, [(i, j)]))
            used |= {i, j}
    out = []
    for _, _, pairs in planes:
        i, j = pairs[0]
        a, b = features[i].position, features[j].position
        members = tuple(x for pair in pairs for x in pair)
        gap = float(np.linalg.norm(b - a))
        out.append(Pattern("mirrored", members, (len(members),), (gap,), ((b - a) / gap,), (a + b) / 2.0, 0.0))
    return out


def symmetries(p: Pattern) -> list[tuple[int, ...]]:
    """The member orders a pattern reads the same in, as permutations of ``range(n)`` (position k
    of the pattern's order goes to position ``perm[k]``)."""
    n = len(p.members)
    if p.kind == "linear":
        return [tuple(range(n)), tuple(range(n))[::-1]]
    if p.kind == "grid":
        per_row, rows = p.counts
        idx = np.arange(n).reshape(rows, per_row)
        flips = [idx, idx[::-1], idx[:, ::-1], idx[::-1, ::-1]]
        grids = flips + ([g.T for g in flips] if per_row == rows else [])
        return sorted({tuple(int(k) for k in g.ravel()) for g in grids})
    if p.kind == "mirrored":  # pairs, each read from either side of the plane
        return [tuple(range(n)), tuple(k + 1 if k % 2 == 0 else k - 1 for k in range(n))]
    full = abs(p.pitches[0] * n - 360.0) < 1e-6 * 360.0
    if not full:
        return [tuple(range(n)), tuple(range(n))[::-1]]
    turns = [tuple((k + s) % n for k in range(n)) for s in range(n)]
    return turns + [tuple((s - k) % n for k in range(n)) for s in range(n)]


def patterns(features: Sequence[Placed], of: FeatureKind, feats: Features) -> list[Pattern]:
    """The patterns among a part's features of one kind (see the module), in the order of their
    first member; a feature belongs to at most one. ``of`` names the kind the members index."""
    tol = length_tol(feats)
    found = []
    for s in _equal_sets(features, tol):
        points = np.array([facing(features[i], features[s[0]]).position for i in s])
        axis = features[s[0]].axis
        p = _linear(points, s, tol) or _grid(points, s, tol) or _circular(points, s, axis, tol)
        if p is not None:
            found.append(replace(p, of=of))
    taken = {m for p in found for m in p.members}
    found += [replace(p, of=of) for p in _mirrored(features, [i for i in range(len(features)) if i not in taken], tol)]
    return sorted(found, key=lambda p: min(p.members))
