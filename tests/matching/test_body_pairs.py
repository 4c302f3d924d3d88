"""Body correspondence by construction: a body moved alone keeps all its partners, a removed and
an added body are said, instances of one part swapped in place stay paired by placement, and
identical instances that both moved are ambiguous, never guessed."""

from __future__ import annotations

import numpy as np
import parts

from brepmatch.kernel.ops import compound
from brepmatch.kernel.placement import moved
from brepmatch.loading.part import from_shape
from brepmatch.matching.alignment import rotation_about
from brepmatch.matching.bodies import pair_bodies
from brepmatch.methods import match
from brepmatch.vocabulary import KINDS


def _at(x: float, y: float = 0.0, z: float = 0.0, axis=(0.0, 0.0, 1.0), degrees: float = 0.0) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = rotation_about(np.asarray(axis), degrees)[:3, :3] if degrees else np.eye(3)
    m[:3, 3] = (x, y, z)
    return m


def _part(*placed):
    return from_shape(compound(*(moved(shape, at) for shape, at in placed)))


def _changes(result):
    return [(r.original, r.updated, r.change) for r in result.bodies]


def _all_matched(result, a, b, i, j) -> bool:
    """Every entity of body ``i`` of ``a`` matched to one of body ``j`` of ``b``."""
    for kind in KINDS:
        mine, theirs = set(a.bodies[i].of(kind).tolist()), set(b.bodies[j].of(kind).tolist())
        got = {m.original: m.updated for m in result.of(kind) if m.original in mine}
        if set(got) != mine or not set(got.values()) <= theirs:
            return False
    return True


def test_a_body_moved_alone_keeps_every_partner_and_removed_added_are_said():
    # the body that moves has no symmetry: each of its entities has one right partner
    bracket, pin, block, ball = (
        parts.box_with_holes(),
        parts.filleted_chamfered_block(),
        parts.box(10, 10, 10),
        parts.sphere(),
    )
    old = _part((bracket, _at(0)), (pin, _at(80)), (block, _at(0, 60)))
    new = _part((bracket, _at(0)), (pin, _at(80, 5, 25, (1, 0, 0), 90)), (ball, _at(0, -60)))
    got = match(old, new, "model")
    assert _changes(got) == [(0, 0, "unchanged"), (1, 1, "moved"), (2, None, "removed"), (None, 2, "added")]
    assert _all_matched(got, old, new, 0, 0) and _all_matched(got, old, new, 1, 1)
    moved_row = got.bodies[1]
    assert np.allclose(moved_row.transform, _at(80, 5, 25, (1, 0, 0), 90) @ np.linalg.inv(_at(80)), atol=1e-6)
    # nothing of the removed body is matched, nothing matches onto the added one
    for kind in KINDS:
        assert not set(old.bodies[2].of(kind).tolist()) & {m.original for m in got.of(kind)}
        assert not set(new.bodies[2].of(kind).tolist()) & {m.updated for m in got.of(kind)}


def test_instances_swapped_in_place_stay_paired_by_placement():
    pin = parts.cylinder()
    old = _part((pin, _at(0)), (pin, _at(40)), (parts.box(), _at(0, 40)))
    new = _part((parts.box(), _at(0, 40)), (pin, _at(40)), (pin, _at(0)))  # same places, other order
    rows = pair_bodies(old, new)
    assert [(r.original, r.updated) for r in rows] == [(0, 2), (1, 1), (2, 0)]
    got = match(old, new, "exact")
    assert [r.change for r in got.bodies] == ["unchanged"] * 3


def test_identical_instances_that_both_moved_are_ambiguous():
    pin = parts.cylinder()
    old = _part((pin, _at(0)), (pin, _at(40)), (parts.box_with_holes(), _at(0, 60)))
    new = _part((pin, _at(10, 5)), (pin, _at(55, -5)), (parts.box_with_holes(), _at(0, 60)))
    got = match(old, new, "model")
    rows = {(r.original, r.updated): r for r in got.bodies}
    assert rows[(2, 2)].change == "unchanged"
    ambiguous = [r for r in got.bodies if r.change == "ambiguous"]
    assert {(r.original, r.updated) for r in ambiguous} == {(0, None), (1, None), (None, 0), (None, 1)}
    assert all(set(r.candidates) == {0, 1} for r in ambiguous)
    for kind in KINDS:  # no entity of the pins is matched: a guess would be as likely wrong
        pins = set(old.bodies[0].of(kind).tolist()) | set(old.bodies[1].of(kind).tolist())
        assert not pins & {m.original for m in got.of(kind)}


def test_a_modified_body_is_still_its_best_partner():
    old = _part((parts.box_with_holes(), _at(0)), (parts.cylinder(), _at(80)))
    edited = parts.hole(parts.box_with_holes(), 25.0, 15.0, 2.0)
    new = _part((edited, _at(0)), (parts.cylinder(), _at(80)))
    got = match(old, new, "model")
    assert _changes(got) == [(0, 0, "modified"), (1, 1, "unchanged")]


def test_one_body_is_one_row():
    part = from_shape(parts.box_with_holes())
    got = match(part, part, "exact")
    assert _changes(got) == [(0, 0, "unchanged")]


def test_a_body_edited_and_moved_alone_keeps_its_partner():
    """A body given another hole and moved on its own: its shape alone does not say which body
    it was, its own registered motion does (most of its faces are where they were on it)."""
    bracket, edited = parts.box_with_holes(), parts.hole(parts.box_with_holes(), 25.0, 15.0, 2.0)
    old = _part((bracket, _at(0)), (parts.cylinder(), _at(80)), (parts.box(8, 8, 8), _at(0, 60)))
    new = _part(
        (edited, _at(10, -70, 30, (1, 1, 0), 60)), (parts.cylinder(), _at(80)), (parts.box(8, 8, 8), _at(0, 60))
    )
    got = match(old, new, "model")
    assert _changes(got) == [(0, 0, "modified"), (1, 1, "unchanged"), (2, 2, "unchanged")]
    moved_row = got.bodies[0]
    assert np.allclose(moved_row.transform, _at(10, -70, 30, (1, 1, 0), 60), atol=1e-6)
    # the faces the edit left are matched to themselves on the moved body
    assert _all_matched(got, old, new, 1, 1)
    faces = {m.original: m.updated for m in got.faces if m.original in set(old.bodies[0].faces.tolist())}
    assert len(faces) == len(old.bodies[0].faces)


def test_two_edited_bodies_that_both_moved_and_keep_alike_are_ambiguous():
    """Two copies of one part, each edited the same way and moved on its own: either original
    copy lays as much on either updated one, so all four are ambiguous, none guessed."""
    plate, edited = parts.box_with_holes(), parts.hole(parts.box_with_holes(), 25.0, 15.0, 2.0)
    old = _part((plate, _at(0)), (plate, _at(0, 60)))
    new = _part((edited, _at(150, 0, 40, (0, 1, 0), 30)), (edited, _at(-150, 0, -40, (1, 0, 0), 45)))
    rows = pair_bodies(old, new)
    assert {(r.original, r.updated, r.change) for r in rows} == {
        (0, None, "ambiguous"),
        (1, None, "ambiguous"),
        (None, 0, "ambiguous"),
        (None, 1, "ambiguous"),
    }
