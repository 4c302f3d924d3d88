"""Closed faces and edges written in pieces: one-to-many matches with ``also``."""

from __future__ import annotations

import parts
import pytest

from brepmatch.evaluation.metrics import classify
from brepmatch.kernel.placement import closed_faces_split
from brepmatch.loading.part import from_shape
from brepmatch.matching.result import Match, Matches
from brepmatch.methods import match


def _groups(matches: Matches, kind: str) -> dict[int, set[int]]:
    return {m.original: {m.updated, *m.also} for m in matches.of(kind)}


def _same_place(p, q, o: int, pieces: set[int]) -> bool:
    """The pieces' boxes together make the whole face's box."""
    import numpy as np

    from brepmatch.features import layout

    b = layout.FACE["bbox"]
    whole = p.features.face[o, b]
    got = q.features.face[sorted(pieces), b]
    union = np.r_[got[:, :3].min(axis=0), got[:, 3:].max(axis=0)]
    return bool(np.allclose(whole, union, atol=0.05 * p.size()))


@pytest.mark.parametrize("method", ["exact", "adjacency", "model"])
def test_cylinder_split_in_halves_is_reported_with_also(method):
    shape = parts.cylinder(5.0, 12.0)
    p, q = from_shape(shape), from_shape(closed_faces_split(shape))
    assert (p.counts()["faces"], q.counts()["faces"]) == (3, 4)
    got = match(p, q, method)
    side = next(m for m in got.faces if m.also)
    assert len(side.also) == 1 and _same_place(p, q, side.original, {side.updated, *side.also})
    # the closed rims became two arcs each; the seam line is still one edge
    rims = [m for m in got.edges if m.also]
    assert len(rims) == 2 and all(len(m.also) == 1 for m in rims)
    got.check_one_to_one()
    claimed = [u for m in got.faces for u in (m.updated, *m.also)]
    assert len(claimed) == len(set(claimed))


def test_holes_split_in_halves_and_sphere():
    for shape, n in ((parts.box_with_holes(), 3), (parts.sphere(), 1)):
        p, q = from_shape(shape), from_shape(closed_faces_split(shape))
        got = match(p, q, "exact")
        split = [m for m in got.faces if m.also]
        assert len(split) == n
        assert all(_same_place(p, q, m.original, {m.updated, *m.also}) for m in split)


def test_unsplit_part_gets_no_pieces():
    shape = parts.box_with_holes()
    got = match(from_shape(shape), from_shape(shape), "exact")
    assert not any(m.also for k in ("faces", "edges") for m in got.of(k))


def test_predicted_pieces_are_scored_against_the_truth():
    n = {"faces": 4, "edges": 0, "vertices": 0}
    truth = Matches(faces=[Match(0, 0, also=(1,)), Match(2, 2)])
    right = Matches(faces=[Match(0, 0, also=(1,)), Match(2, 2)])
    wrong = Matches(faces=[Match(0, 0, also=(3,)), Match(2, 2)])
    c = classify(right, truth, n)["faces"].values.tolist()
    assert c == [3, 1, 0, 0, 0]  # 0, 1 (piece), 2 right; 3 new and unmatched
    c = classify(wrong, truth, n)["faces"].values.tolist()
    assert c == [2, 1, 0, 0, 1]  # 1 left unmatched (a true negative for a piece); 3 claimed wrongly


def _slotted_pair():
    block, slotted = parts.slot_cut_pair()
    return from_shape(block), from_shape(slotted)


_top = parts.top_faces


@pytest.mark.parametrize("method", ["exact", "adjacency", "model"])
def test_face_cut_in_two_by_a_slot_is_a_split(method):
    block, slotted = _slotted_pair()
    (top,), halves = _top(block), set(_top(slotted))
    assert len(halves) == 2
    got = match(block, slotted, method)
    m = next(m for m in got.faces if m.original == top)
    assert {m.updated, *m.also} == halves and m.change == "modified"
    # the two top edges that run across the slot became two pieces each
    split_edges = [m for m in got.edges if m.also]
    assert len(split_edges) == 2 and all(len(m.also) == 1 and m.change == "modified" for m in split_edges)
    got.check_one_to_one()


def test_slot_filled_is_a_merge():
    block, slotted = _slotted_pair()
    halves, (top,) = set(_top(slotted)), _top(block)
    got = match(slotted, block, "exact")
    m = next(m for m in got.faces if m.updated == top)
    assert {m.original, *m.merged} == halves and m.change == "modified" and not m.also
    assert sum(bool(m.merged) for m in got.edges) == 2
    got.check_one_to_one()


def _halves():
    """A 60 x 40 x 20 mm box fused from two 30 mm halves without unifying: its top, bottom,
    front and back are each two touching coplanar faces (10 faces in all)."""
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Fuse
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox
    from OCP.gp import gp_Pnt

    second = BRepPrimAPI_MakeBox(gp_Pnt(30, 0, 0), 30.0, 40.0, 20.0).Shape()
    return BRepAlgoAPI_Fuse(parts.box(30.0, 40.0, 20.0), second).Shape()


def test_touching_coplanar_faces_are_not_a_split():
    """A face left as two touching coplanar faces (a stretch's slab) is not taken for a split:
    the pieces of an edit's cut do not touch."""
    p, q = from_shape(parts.box(60.0, 40.0, 20.0)), from_shape(_halves())
    assert q.counts()["faces"] == 10
    got = match(p, q, "exact")
    assert not any(m.also or m.merged for k in ("faces", "edges") for m in got.of(k))


def test_faces_written_in_two_then_unified_are_a_merge():
    """The other way round: an original whose faces were written as two touching coplanar
    halves, an update that has each as one face. Each whole names both halves (the kernel
    unifies such faces after any edit; the generator's history says so)."""
    p, q = from_shape(_halves()), from_shape(parts.box(60.0, 40.0, 20.0))
    got = match(p, q, "exact")
    merges = [m for m in got.faces if m.merged]
    assert len(merges) == 4 and all(len(m.merged) == 1 for m in merges)
    assert all(_same_place(q, p, m.updated, {m.original, *m.merged}) for m in merges)
    got.check_one_to_one()
    # touching halves that make up only part of a longer face are not named: the rest of it
    # may be another original's (a stretched face), so nothing says they are all its sources
    longer = from_shape(parts.box(90.0, 40.0, 20.0))
    assert not any(m.merged for m in match(p, longer, "exact").faces)


def test_touching_piece_beside_the_partner_joins_it_in_a_longer_face():
    """The halves again, the update a longer box: with one front half already the partner of
    the longer front face (a method's match), the other half, inside it and touching, is named
    too, though the two make up only two thirds of it."""
    from brepmatch.features.layout import FACE

    p, longer = from_shape(_halves()), from_shape(parts.box(90.0, 40.0, 20.0))

    def at_front(part) -> list[int]:
        c = part.features.face[:, FACE["centroid"]]
        return [i for i in range(len(c)) if abs(c[i][1]) < 1e-9]

    front, (whole,) = at_front(p), at_front(longer)
    assert len(front) == 2
    got = match(p, longer, "exact", seeds=Matches(faces=[Match(front[0], whole, 1.0, "seed")]))
    m = next(m for m in got.faces if m.updated == whole)
    assert {m.original, *m.merged} == set(front)
    got.check_one_to_one()


def test_predicted_merge_is_right_when_it_names_the_true_partner():
    n = {"faces": 2, "edges": 0, "vertices": 0}
    truth = Matches(faces=[Match(3, 0), Match(1, 1)], method="truth")
    merged = Matches(faces=[Match(2, 0, merged=(3,)), Match(1, 1)])
    wrong = Matches(faces=[Match(2, 0, merged=(4,)), Match(1, 1)])
    assert classify(merged, truth, n)["faces"].values.tolist() == [2, 0, 0, 0, 0]
    assert classify(wrong, truth, n)["faces"].values.tolist() == [1, 0, 0, 1, 0]
