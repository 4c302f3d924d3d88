"""Patterns matched as groups: members paired by the one symmetry the matches agree with, the
matches that contradict it dropped, and nothing guessed where the symmetry is ambiguous."""

from __future__ import annotations

import numpy as np
import parts

from brepmatch.features import layout
from brepmatch.loading.part import from_shape
from brepmatch.matching.patterns import completed_members, completed_patterns
from brepmatch.matching.result import Match, Matches
from brepmatch.recognition import recognise
from brepmatch.vocabulary import KINDS


def _row_plate(counterbored=False, dx=0.0):
    s = parts.box(90.0, 60.0, 8.0)
    for k in range(4):
        x = 15.0 + 15.0 * k + dx
        s = parts.counterbored(s, x, 20.0, 2.0, 4.0, 3.0, 8.0) if counterbored else parts.hole(s, x, 20.0, 2.0)
    return from_shape(s)


def _bores(part, radius=2.0) -> list[int]:
    """Each hole's bore of ``radius``, holes in order of x."""
    found = recognise(part.graph, part.features)
    holes = sorted(found.holes, key=lambda h: h.position[0])
    r = part.features.surfaces.radii[:, 0]
    return [next(f for f in h.faces if abs(r[f] - radius) < 1e-9) for h in holes]


def _with(faces: list[tuple[int, int]]) -> Matches:
    return Matches(faces=[Match(o, u, score=0.9, source="model") for o, u in faces], method="model")


def test_members_left_out_get_their_partners_and_a_crossed_match_is_put_right():
    a, b = _row_plate(), _row_plate(counterbored=True, dx=3.0)
    oa, ub = _bores(a), _bores(b)
    # the ends matched in place, the third hole matched to the second's bore, the second left out
    given = _with([(oa[0], ub[0]), (oa[3], ub[3]), (oa[2], ub[1])])
    done = completed_patterns(a, b, given)
    assert done.mapping("faces") == {oa[k]: ub[k] for k in range(4)}
    added = [m for m in done.faces if m.source == "pattern"]
    assert len(added) == 2 and all(m.score == 0.9 for m in added)
    assert len(given.faces) == 3 and given.mapping("faces")[oa[2]] == ub[1]  # the input is left as it was


def test_nothing_is_guessed_where_the_correspondence_is_not_told():
    a, b = _row_plate(), _row_plate(counterbored=True, dx=3.0)
    oa, ub = _bores(a), _bores(b)
    # no member matched; one crossed pair against one in place (no majority)
    for faces in ([], [(oa[0], ub[0]), (oa[2], ub[1])]):
        assert completed_patterns(a, b, _with(faces)).mapping("faces") == dict(faces)
    # a full ring with one member matched reads as well turned one way as the other
    ring_a, ring_b = from_shape(parts.flange(6)), from_shape(parts.flange(6, ring=21.0))
    ra, rb = (recognise(p.graph, p.features) for p in (ring_a, ring_b))
    (pa,), (pb,) = ra.patterns, rb.patterns
    one = [(ra.holes[pa.members[0]].faces[0], rb.holes[pb.members[0]].faces[0])]
    assert completed_patterns(ring_a, ring_b, _with(one)).mapping("faces") == dict(one)
    # patterns of other counts do not correspond
    b3 = from_shape(
        parts.hole(
            parts.hole(parts.hole(parts.box(90.0, 60.0, 8.0), 18.0, 20.0, 2.0), 33.0, 20.0, 2.0), 48.0, 20.0, 2.0
        )
    )
    o3 = _bores(b3)
    assert completed_patterns(a, b3, _with([(oa[0], o3[0])])).mapping("faces") == {oa[0]: o3[0]}


def _points(part, kind: str):
    f = part.features
    if kind == "faces":
        return f.face[:, layout.FACE["centroid"]]
    return f.edges.curves.centroid if kind == "edges" else f.vertex[:, layout.VERTEX["point"]]


def _near_in(a, b, kind: str, entities, offset) -> dict[int, int]:
    """Each of ``a``'s ``entities`` (of ``kind``) -> the entity of ``b`` nearest its centroid plus ``offset``."""
    pa, pb = _points(a, kind), _points(b, kind)
    return {int(i): int(np.argmin(np.linalg.norm(pb - (pa[i] + offset), axis=1))) for i in entities}


def _member_matches(a, b, k: int, offset=(0.0, 0.0, 0.0)) -> Matches:
    """Hole ``k`` of ``a`` matched entity by entity to where it lies in ``b`` (moved by ``offset``)."""
    hole = recognise(a.graph, a.features).holes[k]
    out = Matches(method="model")
    for kind in KINDS:
        pairs = _near_in(a, b, kind, getattr(hole, kind), np.asarray(offset))
        setattr(out, kind, [Match(i, j, score=0.9, source="model") for i, j in pairs.items()])
    return out


def _two_holes(x2: float, r2: float = 2.0, y2: float = 20.0):
    return from_shape(parts.hole(parts.hole(parts.box(90.0, 60.0, 8.0), 15.0, 20.0, 2.0), x2, y2, r2))


def test_a_member_moved_along_its_row_gets_its_entities_through_the_feature_it_became():
    """The first hole matched entity by entity; the second, moved 3 mm along the row, left out
    by the matcher: the features section pairs it by place, and its faces, edges and vertices
    take the partners their roles have in the first pair (each the entity 3 mm on)."""
    a, b = _two_holes(30.0), _two_holes(33.0)
    ha, hb = (recognise(p.graph, p.features).holes for p in (a, b))
    first = 0 if ha[0].position[0] < ha[1].position[0] else 1
    given = _member_matches(a, b, first)  # b's first hole lies where a's does
    done = completed_members(a, b, given)
    second = 1 - first
    for kind in KINDS:
        want = _near_in(a, b, kind, getattr(ha[second], kind), np.array([3.0, 0.0, 0.0]))
        got = {m.original: m.updated for m in done.of(kind) if m.original in set(getattr(ha[second], kind))}
        assert got == want, kind
        assert all(m.source == "feature" and m.score == 0.9 for m in done.of(kind) if m.original in got)
    assert len(given.faces) == len(ha[first].faces)  # the input is left as it was


def test_no_member_is_completed_where_the_features_section_pairs_none():
    """The second hole made larger and moved off the row: removed and added, nothing completed."""
    a, b = _two_holes(30.0), _two_holes(40.0, r2=2.5, y2=26.0)
    ha = recognise(a.graph, a.features).holes
    first = 0 if ha[0].position[0] < ha[1].position[0] else 1
    given = _member_matches(a, b, first)
    done = completed_members(a, b, given)
    assert {k: done.mapping(k) for k in KINDS} == {k: given.mapping(k) for k in KINDS}


def test_a_member_moved_onto_thinner_material_gets_its_faces_only():
    """Moved along the row to where the plate is half as thick, the hole ends in other
    material: its bore takes its partner, its edges and vertices (new ones there) none."""
    a, b = (
        from_shape(parts.stepped_plate([(15.0, 20.0), (33.0, 20.0)])),
        from_shape(parts.stepped_plate([(15.0, 20.0), (75.0, 20.0)])),
    )
    ha, hb = (recognise(p.graph, p.features).holes for p in (a, b))
    first = 0 if ha[0].position[0] < ha[1].position[0] else 1
    done = completed_members(a, b, _member_matches(a, b, first))
    moved_a, moved_b = ha[1 - first], min(hb, key=lambda h: -h.position[0])
    assert {m.original: m.updated for m in done.faces if m.original in moved_a.faces} == dict(
        zip(moved_a.faces, moved_b.faces, strict=True)
    )
    for kind in ("edges", "vertices"):
        assert not [m for m in done.of(kind) if m.original in set(getattr(moved_a, kind))], kind
