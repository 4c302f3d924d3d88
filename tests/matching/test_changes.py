"""Each match says how its entity changed: unchanged, moved or modified (by geometry)."""

from __future__ import annotations

import numpy as np
import parts

from brepmatch.kernel.placement import moved
from brepmatch.loading.part import from_shape
from brepmatch.matching.alignment import rotation_about
from brepmatch.matching.result import KINDS, Match, Matches
from brepmatch.methods import match


def _changes(got: Matches) -> set:
    return {m.change for k in KINDS for m in got.of(k)}


def test_the_same_part_is_unchanged():
    p = from_shape(parts.box_with_holes())
    got = match(p, from_shape(parts.box_with_holes()), "model")
    assert _changes(got) == {"unchanged"}


def test_a_turned_part_is_moved():
    shape = parts.filleted_chamfered_block()
    m = np.eye(4)
    m[:3, :3] = rotation_about(np.array([0.3, 0.5, 0.8]), 37.0)
    m[:3, 3] = (12.0, -40.0, 7.0)
    got = match(from_shape(shape), from_shape(moved(shape, m)), "model")
    assert got.alignment.applied and _changes(got) == {"moved"}


def test_seeds_and_model_matches_are_judged_by_geometry():
    """A seed pairing two different faces is modified; the seeded face pair that coincides is not."""
    from brepmatch.matching.alignment import Alignment
    from brepmatch.matching.changes import with_changes

    p = from_shape(parts.box())
    found = Matches(faces=[Match(0, 0, source="seed"), Match(1, 2, source="model")])
    got = with_changes(p, p, found, Alignment.identity())
    assert [m.change for m in got.faces] == ["unchanged", "modified"]


def test_a_modified_face_is_modified():
    p = from_shape(parts.box(30.0, 20.0, 10.0))
    q = from_shape(parts.box(30.0, 20.0, 12.0))  # the top moved up, the sides grew
    got = match(p, q, "adjacency")
    by = {m.change for m in got.faces}
    assert "modified" in by and "unchanged" in by
