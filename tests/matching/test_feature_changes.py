"""What became of each feature: paired through the face matches, carried or adapted with the
parameters that changed, removed, added; patterns through their members; the rows validate
against the matches file's schema and read in words."""

from __future__ import annotations

import parts

from brepmatch.loading.part import from_shape
from brepmatch.matching.feature_changes import feature_changes
from brepmatch.matching.result import to_json, validate
from brepmatch.methods import match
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
    # where the updated part has nothing of that size, the feature is removed
    rows = [r.to_json() for r in feature_changes(a, _plate(r=3.0), Matches())]
    assert {r["change"] for r in rows if r["original"] is not None} == {"removed"}
