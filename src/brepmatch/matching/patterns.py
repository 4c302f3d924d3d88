"""Patterns matched as groups: when members of a pattern found on the original have partners in
the members of one pattern found on the updated part, the members left without partners get
theirs under the same correspondence.

Two patterns *correspond* when they repeat the same kind of feature (holes, slots, ...) in the
same arrangement (kind and counts) and matched faces join their members. The member
correspondence is one of the pattern's own symmetries (a row read forwards or backwards, a ring
turned or read the other way, a grid flipped or, square, transposed); it is taken only when
exactly one symmetry agrees with every member pair the matches already hold. The matches the
member pairs already hold (the *template*: every member pair's, joined) then say, entity by
entity, which role of a member became which role of its partner; every member pair with no
match of a kind yet gets the same roles paired (faces, edges and vertices), and nothing is added
where two member pairs say different things of one role. A role is an entity's place in its
member, in the member's own frame (kind and radius, then as needed the distance from the
member's place along and across its axis): roles are taken only when they tell a member's
entities apart. The added matches carry the lowest score of their template's and the source
``pattern``.

Where the updated part does not repeat a pattern (a member moved along the row, or changed),
:func:`completed_members` takes the member correspondence from the features section instead
(:mod:`brepmatch.matching.feature_changes`: each member and the feature it became) and completes
the member pairs the same way; it drops nothing. It is part of ``match`` for every method
but the baselines (:data:`~brepmatch.methods.BASELINES`, measured as they are).

Matches that pair members against the correspondence (the member at one end of a row matched
to the member second from the other end, its neighbours in place) are dropped first, when the
correspondence is well supported: at least :data:`MIN_AGREEING` member pairs and more than half
of them agree with it, and no other symmetry does as well. Conservative by construction:
patterns that do not correspond one to one, an ambiguous member correspondence (a full ring
with no member matched) or member pairs whose roles cannot be told apart add nothing.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from brepmatch.features import layout
from brepmatch.matching.feature_changes import KIND_OF, feature_changes
from brepmatch.matching.result import Match, Matches
from brepmatch.recognition import Pattern, Recognised
from brepmatch.recognition.geometry import length_tol
from brepmatch.recognition.patterns import facing, symmetries
from brepmatch.vocabulary import KINDS

if TYPE_CHECKING:
    from brepmatch.loading.part import Part

#: role keys are rounded to this many length tolerances
ROLE_STEP = 100.0
#: member pairs that must agree with a correspondence before the pairs contradicting it are dropped
MIN_AGREEING = 2


def _members(found: Recognised, p: Pattern) -> list[Any]:
    """The pattern's members in its order, each seen from the end its first member faces."""
    xs = [getattr(found, p.of)[m] for m in p.members]
    return [facing(x, xs[0]) for x in xs]


def _owner(found: Recognised, p: Pattern, kind: str) -> dict[int, int]:
    """Entity index -> position of its member in the pattern's order."""
    out = {}
    for k, x in enumerate(_members(found, p)):
        for i in getattr(x, kind):
            out[i] = k
    return out


def _correspondence(
    pa: Pattern, pb: Pattern, ra: Recognised, rb: Recognised, found: Matches
) -> tuple[tuple[int, ...], set[tuple[int, int]]] | None:
    """The symmetry of ``pa`` the face matches' member pairs agree with, and the member pairs
    that contradict it; None unless one symmetry agrees with every pair, or with at least
    :data:`MIN_AGREEING` pairs and more than half of them, better than any other does."""
    own_a, own_b = _owner(ra, pa, "faces"), _owner(rb, pb, "faces")
    seen = {(own_a[m.original], own_b[m.updated]) for m in found.faces if m.original in own_a and m.updated in own_b}
    if not seen:
        return None
    agree = sorted(((sum(s[i] == j for i, j in seen), s) for s in symmetries(pa)), reverse=True)
    (best, sigma), runner = agree[0], agree[1][0] if len(agree) > 1 else -1
    if best == runner or (best < len(seen) and (best < MIN_AGREEING or 2 * best <= len(seen))):
        return None
    return sigma, {(i, j) for i, j in seen if sigma[i] != j}


def _keys(part: Part, member: Any, kind: str, tol: float) -> list[tuple[int, tuple[float, ...]]]:
    """(entity, its full role key: kind, radius, distance along and across the axis) per entity."""
    f = part.features
    axis, at = np.asarray(member.axis, dtype=float), np.asarray(member.position, dtype=float)
    if kind == "faces":
        pts, code, rad = f.face[:, layout.FACE["centroid"]], f.surfaces.code, f.surfaces.radii[:, 0]
    elif kind == "edges":
        pts, code, rad = f.edges.curves.centroid, f.edges.curves.code, f.edges.curves.radii[:, 0]
    else:
        pts, code, rad = f.vertex[:, layout.VERTEX["point"]], np.zeros(len(f.vertex), int), np.zeros(len(f.vertex))
    out = []
    for i in getattr(member, kind):
        d = pts[i] - at
        along = float(d @ axis)
        across = float(np.linalg.norm(d - along * axis))
        out.append((i, (float(code[i]), *(round(x / (ROLE_STEP * tol)) for x in (rad[i], along, across)))))
    return out


def _roles(part: Part, members: list[Any], kind: str, tol: float) -> list[dict[tuple[float, ...], int] | None]:
    """Per member, role key -> entity: keys as short as tells every member's entities apart (the
    kind and radius alone where they do, then the distance along the axis, then across it, so a
    face trimmed by an edit keeps its role); None for a member whose entities no key tells apart."""
    keys = [_keys(part, x, kind, tol) for x in members]
    for length in (2, 3, 4):
        if all(len({k[:length] for _, k in ks}) == len(ks) for ks in keys):
            return [{k[:length]: i for i, k in ks} for ks in keys]
    return [{k: i for i, k in ks} if len({k for _, k in ks}) == len(ks) else None for ks in keys]


def completed_patterns(original: Part, updated: Part, found: Matches) -> Matches:
    """``found`` with the members of corresponding patterns that have no partner yet paired as
    their template pair is (see the module); ``found`` itself is not changed."""
    ra, rb = original.recognised(), updated.recognised()
    tol = max(length_tol(original.features), length_tol(updated.features))
    out = replace(found, faces=list(found.faces), edges=list(found.edges), vertices=list(found.vertices))
    for pa in ra.patterns:
        partners = [pb for pb in rb.patterns if (pb.of, pb.kind, pb.counts) == (pa.of, pa.kind, pa.counts)]
        sigmas = [(pb, s) for pb in partners if (s := _correspondence(pa, pb, ra, rb, found)) is not None]
        if len(sigmas) == 1:
            pb, (sigma, wrong) = sigmas[0]
            _drop(out, (ra, rb), (pa, pb), wrong)
            _complete((original, updated), (ra, rb), (pa, pb), sigma, out, tol)
    return out


def _drop(
    out: Matches, found: tuple[Recognised, Recognised], pair: tuple[Pattern, Pattern], wrong: set[tuple[int, int]]
) -> None:
    """Remove every match between the members of each member pair in ``wrong``."""
    for kind in KINDS:
        own_a, own_b = _owner(found[0], pair[0], kind), _owner(found[1], pair[1], kind)
        keep = [m for m in out.of(kind) if (own_a.get(m.original), own_b.get(m.updated)) not in wrong]
        setattr(out, kind, keep)


def _complete(
    parts: tuple[Part, Part],
    found: tuple[Recognised, Recognised],
    pair: tuple[Pattern, Pattern],
    sigma: tuple[int, ...],
    out: Matches,
    tol: float,
) -> None:
    """Add the matches of every member pair of ``pair`` with none yet, as the template says."""
    (ra, rb), (pa, pb) = found, pair
    _complete_pairs(parts, _members(ra, pa), _members(rb, pb), sigma, out, tol, "pattern")


def _complete_pairs(
    parts: tuple[Part, Part],
    ma: list[Any],
    mb: list[Any],
    sigma: tuple[int, ...],
    out: Matches,
    tol: float,
    source: str,
    faces_only: frozenset[int] = frozenset(),
) -> None:
    """Add the matches of every member pair (``ma[i]``, ``mb[sigma[i]]``) with none of a kind
    yet, as the template of the member pairs' matches of that kind says (only faces for the
    pairs ``faces_only`` names)."""
    a, b = parts
    taken = {k: ({m.original for m in out.of(k)}, {m.updated for m in out.of(k)}) for k in KINDS}
    for kind in KINDS:
        roles_a, roles_b = _roles(a, ma, kind, tol), _roles(b, mb, kind, tol)
        template = _template(out, kind, ma, mb, sigma, roles_a, roles_b)
        if template is None:
            continue
        role_map, score = template
        for i, x in enumerate(ma):
            j = sigma[i]
            ra_i, rb_j = roles_a[i], roles_b[j]
            if ra_i is None or rb_j is None or (kind != "faces" and i in faces_only):
                continue
            if set(getattr(x, kind)) & taken[kind][0] or set(getattr(mb[j], kind)) & taken[kind][1]:
                continue  # a member pair the matches already speak for
            for key_a, key_b in role_map.items():
                if key_a in ra_i and key_b in rb_j:
                    out.of(kind).append(Match(ra_i[key_a], rb_j[key_b], score=score, source=source))


def completed_members(original: Part, updated: Part, found: Matches) -> Matches:
    """``found`` with the members of each original pattern completed through the features
    they became (the features section's pairs: :func:`~brepmatch.matching.feature_changes.feature_changes`,
    members paired by place included), whether or not the updated part repeats the pattern:
    every member pair with no match of a kind gets the roles the other member pairs' matches
    pair (faces, edges, vertices), as :func:`completed_patterns` does, but a member whose
    feature changed depth its faces only (it now ends in other material, where its edges and
    vertices are new ones); nothing is dropped. ``found`` itself is not changed."""
    ra, rb = original.recognised(), updated.recognised()
    matched = {kind: {m.original for m in found.of(kind)} for kind in KINDS}
    open_members = [
        pa
        for pa in ra.patterns
        if any(not set(getattr(getattr(ra, pa.of)[m], kind)) <= matched[kind] for m in pa.members for kind in KINDS)
    ]
    if not open_members:
        return found  # every member's every entity has a partner: nothing to complete
    rows = {(r.kind, r.original): r for r in feature_changes(original, updated, found, (ra, rb))}
    tol = max(length_tol(original.features), length_tol(updated.features))
    out = replace(found, faces=list(found.faces), edges=list(found.edges), vertices=list(found.vertices))
    for pa in open_members:
        partners = [rows[(KIND_OF[pa.of], m)] for m in pa.members]
        kept = [k for k, r in enumerate(partners) if r.change in ("carried", "adapted") and r.updated_kind is None]
        if len(kept) < 2:
            continue
        ma = [m for k, m in enumerate(_members(ra, pa)) if k in kept]
        ys = [getattr(rb, pa.of)[partners[k].updated] for k in kept]
        mb = [facing(y, ys[0]) for y in ys]
        deeper = frozenset(i for i, k in enumerate(kept) if "depth" in {c[0] for c in partners[k].changed})
        _complete_pairs((original, updated), ma, mb, tuple(range(len(ma))), out, tol, "feature", deeper)
    return out


def _template(
    out: Matches,
    kind: str,
    ma: list[Any],
    mb: list[Any],
    sigma: tuple[int, ...],
    roles_a: list[dict[tuple[float, ...], int] | None],
    roles_b: list[dict[tuple[float, ...], int] | None],
) -> tuple[dict[tuple[float, ...], tuple[float, ...]], float] | None:
    """The role pairs the matches of this kind hold within the member pairs (every member pair's
    matched roles, joined), with their lowest score; None when no member pair holds one or two
    say different things of one role."""
    by_original = {m.original: m for m in out.of(kind)}
    pairs: dict[tuple[float, ...], tuple[float, ...]] = {}
    scores = []
    for i in range(len(ma)):
        ra_i, rb_j = roles_a[i], roles_b[sigma[i]]
        if ra_i is None or rb_j is None:
            continue
        key_of_b = {e: key for key, e in rb_j.items()}
        for key, e in ra_i.items():
            m = by_original.get(e)
            if m is None or m.updated not in key_of_b:
                continue
            if pairs.setdefault(key, key_of_b[m.updated]) != key_of_b[m.updated]:
                return None
            scores.append(m.score)
    if not pairs or len(set(pairs.values())) != len(pairs):
        return None
    return pairs, min(scores)
