"""Which body of the updated part each body of the original became, before any entity is matched.

Bodies are compared by frame-free shape descriptors (entity counts, area, the surface types'
areas, the principal second moments of the face centroids weighted by area) and by where they
lie once the whole file's motion is put on the original (:func:`pair_bodies`):

1. bodies whose descriptors agree (``SAME_RTOL``) are the *same shape*; among them, those that
   lie where the other does are paired first, nearest first: instances of one part swapped in
   place stay paired by placement;
2. a same-shape group left with one original and one updated body is a pair (the body moved);
   left with more on either side, its bodies are ``ambiguous`` (listed with their candidates),
   never guessed;
3. the other bodies pair by descriptor distance (or, where descriptors differ more, by the
   share of faces exact matching finds unchanged, at least ``SHARED_MIN``) and placement, best
   first, while the distance is under ``MODIFIED_MAX``, the two lie near each other
   (``NEAR``: an edited body stays about where it was; one edited *and* moved is left to step
   4, never guessed from descriptors alone) and the next candidate of either is
   clearly worse; a body whose two best are alike is ``ambiguous``; then a body left alone
   where it was (no other free body near it on either side) pairs with its one neighbour within
   ``ALONE_MAX``;
4. a body edited *and* moved on its own: each pair of bodies still free is registered on its
   own (:func:`~brepmatch.matching.registration.register`); where that motion lays at least
   ``MOVED_SHARED_MIN`` of the smaller body's faces exactly on the other's, the two are one
   body, paired when that partner is the only one on both sides and ``ambiguous`` when there
   are several;
5. the rest are ``removed`` (original) or ``added`` (updated).

Names are a hint only: between two otherwise equal candidates, the one with the same name wins.
Numpy over the parts' features, and exact matching between bodies near each other.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from brepmatch.features import layout
from brepmatch.loading.part import body_part, placed
from brepmatch.matching.exact import exact_match
from brepmatch.matching.registration import register
from brepmatch.matching.result import BodyPair

if TYPE_CHECKING:
    from brepmatch.loading.bodies import Body
    from brepmatch.loading.part import Part

#: descriptors this close (relative) are one shape
SAME_RTOL = 1e-4
#: a centroid this close (of the part's size) after the whole file's motion lies in place
IN_PLACE = 1e-4
#: bodies further apart than this in descriptor distance are not partners
MODIFIED_MAX = 0.35
#: a partner is clear when the next candidate's cost is at least this much higher
CLEAR_MARGIN = 0.05
#: a changed body stays about where it was: its centroid within this share of its box diagonal
#: (of the larger of the two), once the file's motion is applied
NEAR = 0.25
#: a body alone where it was (no other free body near it on either side) pairs within this
#: descriptor distance (chosen on the composed validation pairs: heavy edits reach 0.65)
ALONE_MAX = 0.7
#: bodies near each other that share this share of their faces exactly are an edited body
SHARED_MIN = 0.3
#: bodies apart whose own registered motion lays this share of the smaller one's faces exactly
#: on the other are one edited body that moved (chosen on composed validation pairs with such a
#: body in each: 0.2 and 0.3 paired the same, none wrongly; over the larger body's faces, as
#: ``SHARED_MIN`` counts, missed two heavy edits more)
MOVED_SHARED_MIN = 0.3
#: surface type codes (:data:`brepmatch.kernel.geometry.SURFACE_TYPES` has fewer)
SURFACE_CODES = 32
#: the weight of placement (centroid distance over the part's size) against shape
PLACE_WEIGHT = 0.5


@dataclass(frozen=True)
class Shape:
    """A body's frame-free descriptors and its area-weighted centroid (mm)."""

    counts: np.ndarray  # (3,) faces, edges, vertices
    area: float  # mm²
    by_type: np.ndarray  # (surface types,) share of the area on each surface type
    moments: np.ndarray  # (3,) sqrt of the principal second moments, ascending (mm)
    centroid: np.ndarray  # (3,)
    size: float  # box diagonal (mm)


def describe(part: Part, body: Body) -> Shape:
    """The descriptors of one body of ``part``."""
    f = part.features.face
    faces = body.faces
    area = f[faces, layout.FACE["area"]][:, 0] if len(faces) else np.zeros(0)
    total = float(area.sum())
    centres = f[faces, layout.FACE["centroid"]] if len(faces) else np.zeros((0, 3))
    weights = area / total if total > 0 else np.full(len(faces), 1.0 / max(len(faces), 1))
    centroid = weights @ centres if len(faces) else np.zeros(3)
    d = centres - centroid
    tensor = (d * weights[:, None]).T @ d if len(faces) else np.zeros((3, 3))
    moments = np.sqrt(np.clip(np.linalg.eigvalsh(tensor), 0.0, None))
    by_type = np.bincount(part.features.surfaces.code[faces], weights=weights, minlength=SURFACE_CODES)
    counts = np.array([len(body.faces), len(body.edges), len(body.vertices)], dtype=float)
    boxes = f[faces, layout.FACE["bbox"]] if len(faces) else np.zeros((1, 6))
    size = float(np.linalg.norm(boxes[:, 3:].max(axis=0) - boxes[:, :3].min(axis=0)))
    return Shape(counts, total, by_type, moments, centroid, size)


def shape_distance(a: Shape, b: Shape) -> float:
    """How far two bodies' shapes are apart, 0 for the same shape: the largest relative
    difference of their counts, area and moments, and half the L1 distance of their surface
    types' area shares. In [0, 1]-ish; frame-free."""

    def rel(x: np.ndarray, y: np.ndarray) -> float:
        x, y = np.atleast_1d(x), np.atleast_1d(y)
        scale = np.maximum(np.maximum(np.abs(x), np.abs(y)), 1e-12)
        return float(np.max(np.abs(x - y) / scale))

    size = max(float(a.moments.max(initial=0.0)), float(b.moments.max(initial=0.0)), 1e-12)
    moments = float(np.max(np.abs(a.moments - b.moments))) / size
    return max(rel(a.counts, b.counts), rel(np.array(a.area), np.array(b.area)), moments) + 0.5 * float(
        np.abs(a.by_type - b.by_type).sum()
    )


class _Pairing:
    """The state of one body correspondence while it is built (see :func:`pair_bodies`)."""

    def __init__(
        self, shape: np.ndarray, apart: np.ndarray, near: np.ndarray, same_name: np.ndarray, motion: np.ndarray
    ) -> None:
        self.shape, self.apart, self.near, self.motion = shape, apart, near, motion
        self.cost = shape + PLACE_WEIGHT * np.minimum(apart, 1.0) - CLEAR_MARGIN / 2 * same_name
        self.pairs: dict[int, int] = {}
        self.ambiguous: dict[int, tuple[int, ...]] = {}
        self.ambiguous_updated: set[int] = set()
        self.free_a, self.free_b = set(range(shape.shape[0])), set(range(shape.shape[1]))
        self.placed: set[int] = set()  # originals paired in place: they follow the file's motion

    def pair(self, i: int, j: int) -> None:
        self.pairs[i] = j
        self.free_a.discard(i)
        self.free_b.discard(j)

    def in_place(self) -> None:
        """1. The same shape where the other lies: nearest first."""
        same = self.shape <= SAME_RTOL
        for i, j in sorted(zip(*np.nonzero(same & (self.apart <= IN_PLACE))), key=lambda ij: self.apart[ij]):
            if i in self.free_a and j in self.free_b:
                self.pair(int(i), int(j))
                self.placed.add(int(i))

    def same_shapes(self) -> None:
        """2. The same shape, moved: one to one per group of look-alikes, else all ambiguous."""
        same = self.shape <= SAME_RTOL
        for i in sorted(self.free_a):
            if i not in self.free_a:
                continue
            group_b = {int(j) for j in np.flatnonzero(same[i]) if j in self.free_b}
            if not group_b:
                continue
            group_a = {int(k) for k in self.free_a if any(same[k, j] for j in group_b)}
            if len(group_a) == 1 and len(group_b) == 1:
                self.pair(i, group_b.pop())
                continue
            for k in group_a:
                self.ambiguous[k] = tuple(sorted(j for j in group_b if same[k, j]))
                self.free_a.discard(k)
            self.ambiguous_updated |= group_b
            self.free_b -= group_b

    def changed(self, shared: Callable[[int, int], float]) -> None:
        """3. Changed shapes, near where they were: by descriptor distance, or by the share of
        faces that stayed exactly as they were (``shared``), and placement, best first, while
        clear."""
        for i in sorted(self.free_a):
            for j in sorted(self.free_b):
                if self.near[i, j] and self.shape[i, j] > MODIFIED_MAX:
                    kept = shared(i, j)
                    if kept >= SHARED_MIN:  # an edit keeps much of a body as it was
                        self.cost[i, j] += (1.0 - kept) - self.shape[i, j]
                        self.shape[i, j] = 1.0 - kept
        while self.free_a and self.free_b:
            rows, cols = sorted(self.free_a), sorted(self.free_b)
            ok = (self.shape[np.ix_(rows, cols)] <= MODIFIED_MAX) & self.near[np.ix_(rows, cols)]
            sub = np.where(ok, self.cost[np.ix_(rows, cols)], np.inf)
            r, c = np.unravel_index(int(np.argmin(sub)), sub.shape)
            best = sub[r, c]
            if not np.isfinite(best):
                return
            row_close = [cols[k] for k in np.flatnonzero(sub[r] < best + CLEAR_MARGIN)]
            col_close = [rows[k] for k in np.flatnonzero(sub[:, c] < best + CLEAR_MARGIN)]
            if len(row_close) == 1 and len(col_close) == 1:
                self.pair(rows[r], cols[c])
                continue
            # the best pair has a rival: every body of the tie is ambiguous, none is guessed
            for i in col_close:
                close = tuple(j for j in row_close if self.cost[i, j] < best + 2 * CLEAR_MARGIN)
                self.ambiguous[i] = close or (cols[c],)
                self.free_a.discard(i)
            self.ambiguous_updated.update(row_close)
            self.free_b -= set(row_close)

    def alone(self) -> None:
        """3b. A body left where it was, with no other body left near it on either side, is its
        own edited self when their descriptors are within ``ALONE_MAX``: a heavy edit (twice the
        faces) changes the descriptors past ``MODIFIED_MAX`` but not where the body stands."""
        near = self.near & (self.shape <= ALONE_MAX)
        for i in sorted(self.free_a):
            cols = [j for j in self.free_b if near[i, j]]
            if len(cols) != 1:
                continue
            rows = [k for k in self.free_a if near[k, cols[0]]]
            if rows == [i]:
                self.pair(i, cols[0])

    def moved_and_changed(self, kept: Callable[[int, int], float]) -> None:
        """4. Bodies still free whose own registered motion keeps ``MOVED_SHARED_MIN`` of their
        faces exactly (``kept``): one partner on both sides is a pair, several are ambiguous."""
        if not self.free_a or not self.free_b:
            return
        ok = {(i, j) for i in sorted(self.free_a) for j in sorted(self.free_b) if kept(i, j) >= MOVED_SHARED_MIN}
        for i in sorted(self.free_a):
            cols = tuple(sorted(j for a, j in ok if a == i))
            if not cols:
                continue
            rows = [a for a, j in ok if j in cols]
            if len(cols) == 1 and rows == [i]:
                self.pair(i, cols[0])
                continue
            self.ambiguous[i] = cols  # another body keeps as much: none is guessed
            self.free_a.discard(i)
            self.ambiguous_updated.update(cols)
        self.free_b -= self.ambiguous_updated

    def rows(self) -> list[BodyPair]:
        """5. Every body in one row: pairs, ambiguous, removed, then the updated left over."""
        out: list[BodyPair] = []
        for i in range(self.shape.shape[0]):
            if i in self.pairs:  # the entity matching refines the change
                follows = self.motion if i in self.placed else None
                out.append(BodyPair(i, self.pairs[i], "modified", transform=follows))
            elif i in self.ambiguous:
                out.append(BodyPair(i, None, "ambiguous", self.ambiguous[i]))
            else:
                out.append(BodyPair(i, None, "removed"))
        paired = set(self.pairs.values())
        named = self.ambiguous_updated | {j for c in self.ambiguous.values() for j in c}
        for j in range(self.shape.shape[1]):
            if j in paired:
                continue
            if j in named:
                rivals = tuple(sorted(i for i, c in self.ambiguous.items() if j in c))
                out.append(BodyPair(None, j, "ambiguous", rivals))
            else:
                out.append(BodyPair(None, j, "added"))
        return out


def pair_bodies(original: Part, updated: Part, motion: np.ndarray | None = None) -> list[BodyPair]:
    """The body correspondence of two parts (see the module). ``motion`` (4×4, mm): the whole
    file's, carrying the original onto the updated part (default: none). Every body of either
    part appears in exactly one row; rows come in the original's body order, then the added. A
    pair found in place under ``motion`` carries it as its ``transform`` (the body follows the
    file); the other pairs' ``transform`` is None until their own motion is found."""
    a = [describe(original, b) for b in original.bodies]
    b = [describe(updated, x) for x in updated.bodies]
    m = np.eye(4) if motion is None else np.asarray(motion, dtype=float)
    where_a = np.array([m[:3, :3] @ s.centroid + m[:3, 3] for s in a]).reshape(-1, 3)
    where_b = np.array([s.centroid for s in b]).reshape(-1, 3)
    size = max(original.size(), updated.size(), 1e-9)
    shape = np.array([[shape_distance(x, y) for y in b] for x in a]).reshape(len(a), len(b))
    gap = np.linalg.norm(where_a[:, None, :] - where_b[None, :, :], axis=2).reshape(len(a), len(b))
    apart = gap / size
    # near where it was as the files place it, or under the file's motion (which may be one
    # body's alone)
    unmoved = np.array([s.centroid for s in a]).reshape(-1, 3)
    gap = np.minimum(gap, np.linalg.norm(unmoved[:, None, :] - where_b[None, :, :], axis=2).reshape(gap.shape))
    reach = NEAR * np.maximum(np.array([s.size for s in a])[:, None], np.array([s.size for s in b])[None, :])
    near = gap <= reach.reshape(gap.shape)
    same_name = np.array(
        [[x.label == y.label or x.name == y.name for y in updated.bodies] for x in original.bodies], dtype=bool
    ).reshape(len(a), len(b))
    state = _Pairing(shape, apart, near, same_name, m)
    state.in_place()
    state.same_shapes()
    state.changed(lambda i, j: kept_share(original, updated, i, j, None if motion is None else m))
    state.alone()
    state.moved_and_changed(lambda i, j: moved_kept_share(original, updated, i, j))
    return state.rows()


def moved_kept_share(original: Part, updated: Part, i: int, j: int) -> float:
    """The share of the faces of the smaller of body ``i`` of ``original`` and body ``j`` of
    ``updated`` that exact matching pairs under the motion registration finds between the two
    bodies alone (0 where it finds none, or several alike): what an edit left of a body that
    also moved on its own. In [0, 1]."""
    a, b = body_part(original, i).part, body_part(updated, j).part
    found = register(a, b)
    if not found.applied:
        return 0.0
    smaller = max(min(a.counts()["faces"], b.counts()["faces"]), 1)
    return len(exact_match(placed(a, found.matrix), b).faces) / smaller


def kept_share(original: Part, updated: Part, i: int, j: int, motion: np.ndarray | None) -> float:
    """The share of the faces of body ``i`` of ``original`` and body ``j`` of ``updated`` that
    exact matching pairs (as the files place them, or under ``motion``, whichever pairs more):
    what an edit left as it was. In [0, 1], over the larger body's face count."""
    a, b = body_part(original, i).part, body_part(updated, j).part
    larger = max(a.counts()["faces"], b.counts()["faces"], 1)
    best = len(exact_match(a, b).faces)
    if motion is not None and not np.allclose(motion, np.eye(4)):
        best = max(best, len(exact_match(placed(a, motion), b).faces))
    return best / larger
