"""Edits that act on a pattern of holes as a designer does: every member resized, moved or
counterbored the same way, the pitch changed, a member removed or one more added at the end of
the row. Done in the kernel with history, one member after another (the part is read again
between members, so each member's face is found where the last step left it).

The patterns are those :mod:`brepmatch.recognition` finds among the part's simple holes made of
one full cylinder face (what the single-hole edits of :mod:`.edits` also act on). Each edit
takes and returns what the edits of :mod:`.edits` do and raises :class:`~.edits.EditFailed`
when the part has no such pattern or the edit would make members meet.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from brepmatch.kernel import ops
from brepmatch.loading.part import from_shape
from brepmatch.recognition import Pattern, recognise
from brepmatch.synthesis.edits import EditFailed, _finish, _holes, _replace_hole, _unified

if TYPE_CHECKING:
    from brepmatch.kernel.history import History
    from brepmatch.kernel.types import Shape
    from brepmatch.loading.part import Part

#: members must stay this many of their diameters apart, centre to centre, after an edit
MIN_GAP = 1.1


class Member(NamedTuple):
    """A pattern member as the edits need it: its opening on the axis, the axis into the
    material, its radius and depth (mm)."""

    opening: np.ndarray
    axis: np.ndarray
    radius: float
    depth: float


def _patterns(part: Part) -> list[tuple[Pattern, list[Member]]]:
    """The part's hole patterns whose members are simple holes of one full cylinder face, each
    with its members in pattern order."""
    found = recognise(part.graph, part.features)
    single = set(_holes(part).tolist())
    out = []
    for p in found.patterns:
        hs = [found.holes[m] for m in p.members] if p.of == "holes" else []
        if hs and all(h.form == "simple" and len(h.faces) == 1 and h.faces[0] in single for h in hs):
            out.append((p, [Member(h.position, h.axis, h.diameter / 2, h.depth) for h in hs]))
    return out


def _pick(part: Part, rng: np.random.Generator, kinds: tuple[str, ...] = ("linear", "grid", "circular")) -> Any:
    choices = [(p, m) for p, m in _patterns(part) if p.kind in kinds]
    if not choices:
        raise EditFailed("no pattern of holes")
    return choices[int(rng.integers(len(choices)))]


def _spacing(members: list[Member]) -> float:
    """The least distance between two members' openings (mm)."""
    pts = np.array([m.opening for m in members])
    d = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
    return float(d[~np.eye(len(pts), dtype=bool)].min())


def _face_of(part: Part, m: Member) -> int:
    """The face of the hole ``m`` in ``part`` as it is now: the hole cylinder on its axis line."""
    s, tol = part.features.surfaces, 1e-6 * part.size()
    for f in _holes(part).tolist():
        z = s.frame[f, 3] / np.linalg.norm(s.frame[f, 3])
        d = m.opening - s.frame[f, 0]
        off = np.linalg.norm(d - (d @ z) * z)
        if 1 - abs(float(z @ m.axis)) < 1e-9 and off < tol and abs(s.radii[f, 0] - m.radius) < tol:
            return f
    raise EditFailed("pattern member not found after an edit")


def _each(
    shape: Shape, part: Part, hist: History, members: list[Member], moved: list[tuple[np.ndarray, float]]
) -> Shape:
    """Every member replaced by a hole whose base moved by ``moved[k][0]`` and of radius
    ``moved[k][1]``, one after another."""
    for m, (shift, radius) in zip(members, moved, strict=True):
        cur = part if shape is part.shape else from_shape(shape)
        f = _face_of(cur, m)
        s = cur.features.surfaces
        base = s.frame[f, 0] + s.frame[f, 3] * s.uv_bounds[f, 2]
        shape = _replace_hole(shape, cur, hist, f, base + shift, radius)
    return shape


def pattern_resize(shape: Shape, part: Part, rng: np.random.Generator, hist: History) -> Any:
    """Every member of a pattern resized by one factor (25–60 % up or down)."""
    p, members = _pick(part, rng)
    factor = float(rng.uniform(1.25, 1.6) if rng.random() < 0.5 else rng.uniform(0.4, 0.75))
    r = members[0].radius
    if _spacing(members) < MIN_GAP * 2 * r * factor:
        raise EditFailed("members would meet")
    shape = _each(shape, part, hist, members, [(np.zeros(3), r * factor)] * len(members))
    return shape, {"pattern": p.kind, "members": len(members), "radius": r, "new_radius": r * factor}


def _across(axis: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A random unit vector across ``axis``."""
    ref = np.array([1.0, 0, 0]) if abs(axis[0]) < 0.9 else np.array([0, 1.0, 0])
    x = np.cross(axis, ref)
    x /= np.linalg.norm(x)
    ang = rng.uniform(0, 2 * np.pi)
    return np.cos(ang) * x + np.sin(ang) * np.cross(axis, x)


def pattern_move(shape: Shape, part: Part, rng: np.random.Generator, hist: History) -> Any:
    """A whole pattern moved sideways by 0.5–2 radii."""
    p, members = _pick(part, rng)
    r = members[0].radius
    shift = float(rng.uniform(0.5, 2.0) * r) * _across(members[0].axis, rng)
    shape = _each(shape, part, hist, members, [(shift, r)] * len(members))
    return shape, {"pattern": p.kind, "members": len(members), "shift": shift.round(6).tolist()}


def pattern_pitch(shape: Shape, part: Part, rng: np.random.Generator, hist: History) -> Any:
    """A row's pitch changed by 15–35 % (up or down), its first member staying put."""
    p, members = _pick(part, rng, ("linear",))
    factor = float(rng.uniform(1.15, 1.35) if rng.random() < 0.5 else rng.uniform(0.65, 0.85))
    r, pitch = members[0].radius, p.pitches[0]
    if pitch * factor < MIN_GAP * 2 * r:
        raise EditFailed("members would meet")
    step = (factor - 1) * pitch * p.directions[0]
    shape = _each(shape, part, hist, members, [(k * step, r) for k in range(len(members))])
    return shape, {"pattern": p.kind, "members": len(members), "pitch": pitch, "new_pitch": pitch * factor}


def pattern_counterbore(shape: Shape, part: Part, rng: np.random.Generator, hist: History) -> Any:
    """Every member of a pattern counterbored from its opening: 1.5–2 times its diameter,
    a quarter to half its depth deep."""
    p, members = _pick(part, rng)
    r, h = members[0].radius, members[0].depth
    big, deep = float(rng.uniform(1.5, 2.0)) * r, float(rng.uniform(0.25, 0.5)) * h
    if _spacing(members) < MIN_GAP * 2 * big:
        raise EditFailed("counterbores would meet")
    for m in members:
        tool = ops.cylinder(m.opening - 0.1 * h * m.axis, m.axis, big, deep + 0.1 * h)
        shape = _finish(shape, hist, ops.cut(shape, tool))
    shape = _unified(shape, hist)
    return shape, {"pattern": p.kind, "members": len(members), "radius": r, "counterbore": big, "depth": deep}


def pattern_drop(shape: Shape, part: Part, rng: np.random.Generator, hist: History) -> Any:
    """A row's first or last member filled in (the pattern one shorter)."""
    p, members = _pick(part, rng, ("linear", "circular"))
    k = 0 if rng.random() < 0.5 else len(members) - 1
    m = members[k]
    plug = ops.cylinder(m.opening, m.axis, m.radius, m.depth)
    shape = _finish(shape, hist, ops.fuse(shape, plug))
    shape = _unified(shape, hist)
    return shape, {"pattern": p.kind, "members": len(members), "dropped": k}


def pattern_extend(shape: Shape, part: Part, rng: np.random.Generator, hist: History) -> Any:
    """One more member at a row's end, a pitch beyond its first or last; refused unless the new
    hole makes the row one longer (it must fall inside the material and match the others)."""
    p, members = _pick(part, rng, ("linear",))
    at_end = rng.random() < 0.5
    end = members[-1] if at_end else members[0]
    place = end.opening + (1 if at_end else -1) * p.pitches[0] * p.directions[0]
    tool = ops.cylinder(place - 0.1 * end.depth * end.axis, end.axis, end.radius, 1.2 * end.depth)
    new = _finish(shape, hist, ops.cut(shape, tool))
    after = _patterns(from_shape(new))
    if not any(q.kind == "linear" and len(q.members) == len(members) + 1 for q, _ in after):
        raise EditFailed("the new member does not extend the row")
    return _unified(new, hist), {"pattern": p.kind, "members": len(members), "added_at": "end" if at_end else "start"}


PATTERNS: dict[str, Any] = {
    "pattern_resize": pattern_resize,
    "pattern_move": pattern_move,
    "pattern_pitch": pattern_pitch,
    "pattern_counterbore": pattern_counterbore,
    "pattern_drop": pattern_drop,
    "pattern_extend": pattern_extend,
}
