"""What became of each feature: paired through the face matches, carried or adapted with the
parameters that changed, removed, added; patterns through their members; the rows validate
against the matches file's schema and read in words."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import parts
import pytest

from brepmatch.kernel.io import write_step
from brepmatch.loading.part import from_shape, load, placed
from brepmatch.matching.alignment import Alignment
from brepmatch.matching.feature_changes import feature_changes
from brepmatch.matching.result import Match, Matches, to_json, validate
from brepmatch.methods import match
from brepmatch.pipeline import match_pair
from brepmatch.recognition import recognise
from brepmatch.reporting.text import feature_lines


def _plate(n=4, r=2.0, dx=0.0, counterbored=False):
    s = parts.box(90.0, 60.0, 8.0)
    for k in range(n):
        x = 15.0 + 15.0 * k + dx
        s = parts.counterbored(s, x, 20.0, r, 2 * r, 3.0, 8.0) if counterbored else parts.hole(s, x, 20.0, r)
    return from_shape(s)


def _rows(a, b):
    m = match(a, b)
    return [r.to_json() for r in feature_changes(a, b, m)], m


def test_the_same_part_carries_every_feature():
    a = _plate()
    rows, _ = _rows(a, _plate())
    assert [r["change"] for r in rows] == ["carried"] * 5 and rows[-1]["kind"] == "pattern"
    assert rows[-1]["members"] == [0, 1, 2, 3] and rows[-1]["of"] == "holes"


def test_a_pattern_counterbored_is_one_adapted_pattern_whose_members_changed_alike():
    a, b = _plate(), _plate(counterbored=True)
    rows, _ = _rows(a, b)
    holes = [r for r in rows if r["kind"] == "hole"]
    (pattern,) = [r for r in rows if r["kind"] == "pattern"]
    assert all(r["change"] == "adapted" and r["changed"]["form"] == ["simple", "counterbored"] for r in holes)
    assert pattern["change"] == "adapted" and pattern["changed"]["member form"] == ["simple", "counterbored"]
    assert "position" not in holes[0]["changed"]  # a through hole is as much where it was from either end
    lines = feature_lines(rows)
    assert lines[0] == "features 5 adapted" and len(lines) == 2 and "pattern of 4 holes adapted" in lines[1]


def test_removed_members_resized_and_moved_holes_say_so():
    a = _plate()
    rows, _ = _rows(a, _plate(n=3, r=2.5))
    by = {(r["kind"], r["original"]): r for r in rows}
    assert by["hole", 3]["change"] == "removed" and by["hole", 3]["updated"] is None
    assert by["hole", 0]["changed"]["diameter"] == [4.0, 5.0]
    assert by["pattern", 0]["changed"]["counts"] == [[4], [3]] and by["pattern", 0]["members"] == [0, 1, 2, None]
    rows, _ = _rows(a, _plate(dx=2.0))
    moved = [r for r in rows if r["kind"] == "hole"]
    assert all(r["changed"]["position"][1][0] - r["changed"]["position"][0][0] == 2.0 for r in moved)
    (pattern,) = [r for r in rows if r["kind"] == "pattern"]
    assert pattern["changed"]["position"] == moved[0]["changed"]["position"]  # the whole row moved alike


def test_added_features_and_the_section_in_the_matches_file():
    a, b = _plate(n=3), _plate(n=4)
    rows, m = _rows(a, b)
    assert {(r["kind"], r["change"]) for r in rows if r["original"] is None} == {("hole", "added")}
    doc = to_json(m, a, b)
    validate(doc)
    assert doc["version"] == 4 and doc["features"] == rows


def test_a_feature_whose_faces_found_no_partner_is_ambiguous_while_a_look_alike_is_free():
    from brepmatch.matching.result import Matches

    a, b = _plate(), _plate(dx=1.0)
    rows = [r.to_json() for r in feature_changes(a, b, Matches())]  # nothing matched at all
    holes = [r for r in rows if r["kind"] == "hole"]
    assert all(r["change"] == "ambiguous" and r["candidates"] == [0, 1, 2, 3] for r in holes)
    (pattern,) = [r for r in rows if r["kind"] == "pattern"]
    assert pattern["change"] == "ambiguous" and pattern["candidates"] == [0]
    assert not [r for r in rows if r["change"] in ("added", "removed")]
    # a larger hole in each one's place is that hole adapted; with nothing of its size, nor in
    # its place, a hole is removed
    rows = [r.to_json() for r in feature_changes(a, _plate(r=3.0), Matches())]
    holes = [r for r in rows if r["kind"] == "hole"]
    assert all(
        r["change"] == "adapted" and r["changed"] == {"diameter": [4.0, 6.0], "steps": [[[4.0, 8.0]], [[6.0, 8.0]]]}
        for r in holes
    )
    rows = [r.to_json() for r in feature_changes(a, _plate(r=3.0, dx=7.0), Matches())]
    assert {r["change"] for r in rows if r["original"] is not None} == {"removed"}


def _slotted_plate(holes_per_slot=0, counterbored=False, pitch=17.0):
    """A plate with four slots in a row, or the same plate with one hole where each slot was
    (counterbored or not), or two holes where each slot's ends were."""
    s = parts.box(80.0, 30.0, 8.0)
    for k in range(4):
        x = 12.0 + pitch * k
        if holes_per_slot == 0:
            s = parts.stadium_slot(s, x - 3.0, x + 3.0, 15.0, 2.0)
        elif holes_per_slot == 1:
            s = parts.counterbored(s, x, 15.0, 2.0, 3.5, 3.0, 8.0) if counterbored else parts.hole(s, x, 15.0, 2.0)
        else:
            s = parts.hole(parts.hole(s, x - 3.0, 15.0, 1.0), x + 3.0, 15.0, 1.0)
    return from_shape(s)


def _kind_change(rows):
    slots = [r for r in rows if r["kind"] == "slot"]
    (pattern,) = [r for r in rows if r["kind"] == "pattern" and r["original"] is not None]
    return slots, pattern


def test_slots_drilled_as_counterbored_holes_are_one_pattern_changed_in_kind():
    a, b = _slotted_plate(), _slotted_plate(1, counterbored=True)
    rows, m = _rows(a, b)
    slots, pattern = _kind_change(rows)
    assert [(r["change"], r["updated_kind"], r["updated"]) for r in slots] == [("adapted", "hole", k) for k in range(4)]
    assert all(r["changed"]["kind"] == ["slot", "hole"] for r in slots)
    assert pattern["change"] == "adapted" and (pattern["of"], pattern["updated_of"]) == ("slots", "holes")
    assert pattern["members"] == [0, 1, 2, 3] and pattern["changed"]["member kind"] == ["slot", "hole"]
    assert not [r for r in rows if r["change"] in ("removed", "added")]
    validate(to_json(m, a, b))
    lines = feature_lines(rows)
    assert (
        len(lines) == 2 and "pattern of 4 slots adapted o0 → u0: of slots → holes; member kind slot → hole" in lines[1]
    )
    # and back: the holes elongated into slots
    rows, _ = _rows(b, a)
    holes = [r for r in rows if r["kind"] == "hole"]
    assert [(r["change"], r.get("updated_kind")) for r in holes] == [("adapted", "slot")] * 4


def test_a_slot_with_two_holes_in_its_place_is_ambiguous_and_so_is_its_pattern():
    a, b = _slotted_plate(pitch=12.0), _slotted_plate(2, pitch=12.0)
    rows, _ = _rows(a, b)
    slots, pattern = _kind_change(rows)
    assert [(r["change"], r["candidates"]) for r in slots] == [("ambiguous", [2 * k, 2 * k + 1]) for k in range(4)]
    assert pattern["change"] == "ambiguous" and pattern["candidates"] == [0]
    assert not [r for r in rows if r["change"] == "added"]  # each hole is some slot's candidate


def test_a_hole_beside_a_removed_slot_is_not_its_new_form():
    a, b = _slotted_plate(), from_shape(parts.hole(parts.box(80.0, 30.0, 8.0), 12.0, 24.0, 2.0))
    rows, _ = _rows(a, b)
    assert {r["change"] for r in rows if r["kind"] == "slot"} == {"removed"}
    assert [r["change"] for r in rows if r["kind"] == "hole"] == ["added"]


CORPUS = Path(__file__).resolve().parents[2].parent / "shared" / "corpus"
HINGE = CORPUS / "VoronDesign+Voron-2/58bedb416bc8_hinge_plate_side_a.STEP"


@pytest.mark.skipif(not HINGE.is_file(), reason="../shared/corpus is not here")
def test_four_slotted_holes_of_a_corpus_part_counterbored_end_as_one_adapted_pattern(tmp_path):
    """A real plate (29 x 50 mm, a step 20.6 mm high) with four slotted holes milled in a row
    along its 5.5 mm line, and the same plate with four counterbored holes where they were,
    both written to STEP and read back as a user's files are."""
    source = load(HINGE)
    slotted, drilled = source.shape, source.shape
    for k in range(4):
        y = 11.5 + 9.0 * k
        slotted = parts.stadium_slot(slotted, y - 1.5, y + 1.5, 5.5, 1.5, z0=-50.0, along_y=True)
        drilled = parts.counterbored(drilled, 5.5, y, 1.5, 2.4, 1.0, 20.6)
    a, b = (tmp_path / "slotted.step", tmp_path / "drilled.step")
    write_step(slotted, a)
    write_step(drilled, b)
    result = match_pair(a, b)
    rows = result.document["features"]
    slots, pattern = _kind_change([r for r in rows if r["kind"] != "pattern" or r.get("of") == "slots"])
    assert len(slots) == 4 and all(r["change"] == "adapted" and r["updated_kind"] == "hole" for r in slots)
    assert pattern["change"] == "adapted" and pattern["updated_of"] == "holes" and None not in pattern["members"]
    assert sorted(pattern["members"]) == sorted(r["updated"] for r in slots)


def _only_hole(a, b, k):
    """Matches that pair hole ``k``'s faces of ``a`` with those of ``b`` in place, nothing else."""
    ha, hb = recognise(a.graph, a.features).holes[k], recognise(b.graph, b.features).holes[k]
    return Matches(faces=[Match(f, g, score=1.0, source="exact") for f, g in zip(ha.faces, hb.faces, strict=True)])


def test_a_member_left_without_partner_takes_the_one_in_its_place_of_the_pattern():
    a, b = _plate(n=2), from_shape(parts.hole(parts.hole(parts.box(90.0, 60.0, 8.0), 15.0, 20.0, 2.0), 33.0, 20.0, 2.0))
    rows = [r.to_json() for r in feature_changes(a, b, _only_hole(a, b, 0))]
    holes = [r for r in rows if r["kind"] == "hole"]
    assert [(r["change"], r["updated"]) for r in holes] == [("carried", 0), ("adapted", 1)]
    assert list(holes[1]["changed"]) == ["position"] and not [r for r in rows if r["change"] == "added"]
    (pattern,) = [r for r in rows if r["kind"] == "pattern"]
    assert pattern["change"] == "adapted" and pattern["members"] == [0, 1] and "pitches" in pattern["changed"]


def test_a_ring_with_one_member_paired_pairs_only_the_member_opposite():
    """A ring read from its one paired member may turn either way: only the member opposite is
    in one place under both."""
    a, b = from_shape(parts.flange()), from_shape(parts.flange(ring=21.0))
    rows = [r.to_json() for r in feature_changes(a, b, _only_hole(a, b, 0))]
    (ring,) = [r for r in rows if r["kind"] == "pattern"]
    members = recognise(a.graph, a.features).patterns[0].members
    assert ring["members"] == [0, None, None, members[3], None, None] and ring["changed"]["radius"] == [20.0, 21.0]
    by = {r["original"]: r for r in rows if r["kind"] == "hole"}
    assert {by[m]["change"] for m in members[1:3] + members[4:]} == {"ambiguous"}


def _stepped(*places, r: float = 2.0):
    return from_shape(parts.stepped_plate(places, r))


def _hole_rows(a, b):
    rows = [r.to_json() for r in feature_changes(a, b, _only_hole(a, b, _first_by_x(a)))]
    return sorted((r for r in rows if r["kind"] == "hole"), key=lambda r: (r["original"] is None, r["original"]))


def _first_by_x(part) -> int:
    holes = recognise(part.graph, part.features).holes
    return min(range(len(holes)), key=lambda k: holes[k].position[0])


def test_a_member_moved_along_its_row_onto_thinner_material_is_adapted():
    """A row of two, the second hole moved on along the row to where the plate is half as
    thick: no pattern is left on the updated part, and the hole is the same hole moved, its
    depth with it, not one removed and another added."""
    a, b = _stepped((15.0, 20.0), (33.0, 20.0)), _stepped((15.0, 20.0), (75.0, 20.0))
    assert recognise(b.graph, b.features).patterns == []
    rows = _hole_rows(a, b)
    assert [r["change"] for r in rows] == ["carried", "adapted"]
    assert sorted(rows[1]["changed"]) == ["depth", "position", "steps"]
    assert rows[1]["changed"]["depth"] == [8.0, 4.0]


@pytest.mark.parametrize(
    "moved, why",
    [
        ([(75.0, 23.0)], "off the row's line"),
        ([(75.0, 20.0, 2.5)], "larger"),
        ([(75.0, 20.0), (85.0, 20.0)], "two on the line"),
    ],
)
def test_a_member_is_not_paired_along_its_row_with_what_it_cannot_be(moved, why):
    a = _stepped((15.0, 20.0), (33.0, 20.0))
    shape = _stepped((15.0, 20.0), *[m[:2] for m in moved if len(m) == 2]).shape
    for m in (m for m in moved if len(m) == 3):
        shape = parts.hole(shape, m[0], m[1], m[2])
    b = from_shape(shape)
    rows = _hole_rows(a, b)
    assert [r["change"] for r in rows if r["original"] is not None] == ["carried", "removed"], why
    assert len([r for r in rows if r["change"] == "added"]) == len(moved), why


def test_a_member_counterbored_and_enlarged_in_its_place_is_that_member_adapted():
    """One hole of a row of two made larger and counterbored where it was: the updated part
    repeats no pattern and the hole's faces found no partner, yet it is the member adapted."""
    a = _plate(n=2)
    b = from_shape(
        parts.counterbored(parts.hole(parts.box(90.0, 60.0, 8.0), 15.0, 20.0, 2.0), 30.0, 20.0, 2.5, 5.0, 3.0, 8.0)
    )
    assert recognise(b.graph, b.features).patterns == []
    rows = [r.to_json() for r in feature_changes(a, b, _only_hole(a, b, 0))]
    holes = sorted((r for r in rows if r["kind"] == "hole"), key=lambda r: r["original"])
    assert [r["change"] for r in holes] == ["carried", "adapted"]
    assert sorted(holes[1]["changed"]) == ["diameter", "form", "steps"]
    assert holes[1]["changed"]["form"] == ["simple", "counterbored"]


def test_a_member_moved_along_its_row_of_a_part_turned_and_moved_is_adapted_under_the_alignment():
    """The same re-pitched row on a part turned a quarter about z and moved: the row's line is
    where the alignment carries it, so the moved hole is still the member adapted."""
    turn = np.array([[0.0, -1.0, 0.0, 100.0], [1.0, 0.0, 0.0, 50.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
    a, b = _stepped((15.0, 20.0), (33.0, 20.0)), placed(_stepped((15.0, 20.0), (75.0, 20.0)), turn)
    given = _only_hole(a, b, _first_by_x(a))
    rows = {(r.kind, r.original): r for r in feature_changes(a, b, given)}
    assert rows[("hole", 1 - _first_by_x(a))].change == "removed"  # as the files lie
    given.alignment = Alignment(turn, "found")
    rows = {(r.kind, r.original): r for r in feature_changes(a, b, given)}
    moved = rows[("hole", 1 - _first_by_x(a))]
    assert moved.change == "adapted" and sorted(c[0] for c in moved.changed) == ["depth", "position", "steps"]
