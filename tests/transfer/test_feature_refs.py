"""References to features: a feature's (or a pattern's) entities answered one by one, and every
answer in a feature says what became of it."""

from __future__ import annotations

import parts
import pytest

from brepmatch.errors import BadInputError
from brepmatch.loading.part import from_shape
from brepmatch.methods import match
from brepmatch.recognition import recognise
from brepmatch.transfer.refs import resolve


def _plate(counterbored=False):
    s = parts.box(90.0, 60.0, 8.0)
    for k in range(4):
        x = 15.0 + 15.0 * k
        s = parts.counterbored(s, x, 20.0, 2.0, 4.0, 3.0, 8.0) if counterbored else parts.hole(s, x, 20.0, 2.0)
    return from_shape(s)


@pytest.fixture(scope="module")
def pair():
    a, b = _plate(), _plate(counterbored=True)
    return a, b, match(a, b)


def test_a_pattern_reference_answers_each_members_faces_with_the_patterns_change(pair):
    a, b, m = pair
    found = recognise(a.graph, a.features)
    answers = resolve([{"id": "bolt circle", "feature": "pattern", "index": 0}], a, b, m)
    assert sorted(x.original for x in answers) == sorted(f for h in found.holes for f in h.faces)
    for x in answers:
        kinds = {row["kind"]: row for row in x.to_json()["features"]}
        assert x.answer == "matched" and set(kinds) == {"hole", "pattern"}
        assert kinds["pattern"]["changed"]["member form"] == ["simple", "counterbored"]
        assert x.to_json()["ref"]["id"] == "bolt circle"


def test_any_reference_to_an_entity_in_a_feature_says_what_became_of_it(pair):
    a, b, m = pair
    bore = recognise(a.graph, a.features).holes[2].faces[0]
    (x,) = resolve([{"element": f"Face{bore + 1}"}], a, b, m)
    (hole,) = [row for row in x.features if row["kind"] == "hole"]
    assert hole["original"] == 2 and hole["change"] == "adapted"
    edges = resolve([{"feature": "hole", "index": 2, "kind": "edges"}], a, b, m)
    assert edges and all(e.kind == "edges" for e in edges)
    # an entity in no feature answers as before
    (top,) = resolve([{"kind": "faces", "index": 0}], a, b, m)
    assert top.features == () and "features" not in top.to_json()


@pytest.mark.parametrize(
    "ref",
    [
        {"feature": "hole", "index": 9},
        {"feature": "gear", "index": 0},
        {"feature": "hole"},
        {"feature": "hole", "index": 0, "kind": "loops"},
    ],
)
def test_a_feature_reference_that_names_nothing_is_bad_input(pair, ref):
    a, b, m = pair
    with pytest.raises(BadInputError):
        resolve([ref], a, b, m)


def test_a_slot_drilled_as_a_hole_answers_with_its_kind_change():
    def slotted(drilled):
        s = parts.box(80.0, 30.0, 8.0)
        for k in range(4):
            x = 12.0 + 17.0 * k
            s = parts.hole(s, x, 15.0, 2.0) if drilled else parts.stadium_slot(s, x - 3.0, x + 3.0, 15.0, 2.0)
        return from_shape(s)

    a, b = slotted(False), slotted(True)
    answers = resolve([{"feature": "slot", "index": 1}], a, b, match(a, b))
    assert answers
    for x in answers:
        (row,) = [r for r in x.to_json()["features"] if r["kind"] == "slot"]
        assert (row["change"], row["updated_kind"], row["updated"]) == ("adapted", "hole", 1)
