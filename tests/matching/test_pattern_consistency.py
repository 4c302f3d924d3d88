"""Patterns matched as groups: members paired by the one symmetry the matches agree with, the
matches that contradict it dropped, and nothing guessed where the symmetry is ambiguous."""

from __future__ import annotations

import parts

from brepmatch.loading.part import from_shape
from brepmatch.matching.patterns import completed_patterns
from brepmatch.matching.result import Match, Matches
from brepmatch.recognition import recognise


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
