"""Each of the five answers a reference can get, from a case built for it."""

from __future__ import annotations

import parts
import pytest

from brepmatch.errors import BadInputError
from brepmatch.loading.part import from_shape
from brepmatch.methods import match
from brepmatch.transfer.refs import resolve


def _slot_pair():
    block, slotted = parts.slot_cut_pair()
    return from_shape(block), from_shape(slotted)


_top = parts.top_faces


def _cylinders(part) -> list[int]:
    from brepmatch.features import surfaces

    return [i for i, c in enumerate(part.features.surfaces.code) if c == surfaces.CYLINDER]


def _answer(original, updated, ref, method="exact"):
    (got,) = resolve([ref], original, updated, match(original, updated, method))
    return got


def test_matched():
    p = from_shape(parts.box_with_holes())
    got = _answer(p, from_shape(parts.box_with_holes()), {"id": "r", "element": "Face2"})
    assert (got.answer, got.updated, got.score, got.change) == ("matched", 1, 1.0, "unchanged")
    assert got.to_json()["ref"] == {"id": "r", "element": "Face2"} and got.to_json()["updated_element"] == "Face2"


def test_split():
    block, slotted = _slot_pair()
    got = _answer(block, slotted, {"kind": "faces", "index": _top(block)[0]})
    assert got.answer == "split" and set(got.pieces) == set(_top(slotted)) and got.change == "modified"


def test_merged():
    block, slotted = _slot_pair()
    halves = _top(slotted)
    got = _answer(slotted, block, {"kind": "faces", "index": halves[1]})
    assert got.answer == "merged" and got.updated == _top(block)[0] and got.merged_with == (halves[0],)


def test_ambiguous_when_look_alikes_are_left_and_lost_when_none():
    """A hole moved while an equal hole was added: the old hole's face has two look-alikes that
    nothing confirmed, so neither is claimed. Without any hole it is lost."""
    one = from_shape(parts.hole(parts.box(40.0, 30.0, 10.0), 10.0, 10.0, 2.0))
    two = from_shape(parts.hole(parts.hole(parts.box(40.0, 30.0, 10.0), 25.0, 20.0, 2.0), 30.0, 8.0, 2.0))
    (hole,) = _cylinders(one)
    got = _answer(one, two, {"kind": "faces", "index": hole})
    assert got.answer == "ambiguous" and {c.updated for c in got.candidates} == set(_cylinders(two))
    assert all(0.0 <= c.score <= 1.0 for c in got.candidates)
    got = _answer(one, from_shape(parts.box(40.0, 30.0, 10.0)), {"kind": "faces", "index": hole})
    assert got.answer == "lost" and got.updated is None and not got.candidates


def test_references_by_name_and_bad_references():
    p = from_shape(parts.box())
    p.attributes = {"faces": [{"name": "top"} if i in (1, 3) else {} for i in range(6)]}
    got = resolve([{"name": "top"}], p, from_shape(parts.box()), match(p, from_shape(parts.box()), "exact"))
    assert [a.original for a in got] == [1, 3] and all(a.answer == "matched" for a in got)
    m = match(p, p, "exact")
    for bad, why in (
        ({"name": "bottom"}, "names no entity"),
        ({"element": "Face7"}, "names no entity"),
        ({"element": "Wire1"}, "not a sub-element name"),
        ({"kind": "faces"}, "needs 'index'"),
        ({"kind": "solids", "index": 0}, "unknown kind"),
        ({"index": 0}, "needs 'kind'"),
        ("Face1", "must be an object"),
    ):
        with pytest.raises(BadInputError, match=why):
            resolve([bad], p, p, m)
