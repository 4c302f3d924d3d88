"""Re-encoded updated parts with the truth carried over (training pairs for issue 17)."""

from __future__ import annotations

import numpy as np
import parts
import pytest

from brepmatch.features import layout
from brepmatch.learning.reencode import by_exact_match, carried, reencoded
from brepmatch.loading.part import from_shape
from brepmatch.matching.result import KINDS, Match, Matches


def _self_truth(part) -> Matches:
    """Every entity its own partner (a part against itself)."""
    out = Matches(method="truth")
    for kind in KINDS:
        setattr(out, kind, [Match(i, i) for i in range(part.counts()[kind])])
    return out


@pytest.fixture(scope="module")
def holed():
    return from_shape(parts.box_with_holes())


def test_bspline_copy_keeps_the_truth(holed):
    truth = _self_truth(holed)
    got = reencoded(holed, holed, truth, {}, "bspline", 0)
    assert got is not None and got.updated.counts() == holed.counts()
    assert (got.updated.features.surfaces.native != holed.features.surfaces.native).any()  # written as B-splines
    for kind in KINDS:
        assert got.truth.mapping(kind) == truth.mapping(kind)


def test_split_copy_gives_each_closed_face_its_pieces(holed):
    truth = _self_truth(holed)
    got = reencoded(holed, holed, truth, {}, "split", 0)
    assert got is not None
    nf = holed.counts()["faces"]
    assert got.updated.counts()["faces"] == nf + 3  # three holes, each cut in two
    split = [m for m in got.truth.faces if m.also]
    assert len(split) == 3 and all(len(m.also) == 1 for m in split)
    claimed = sorted(u for m in got.truth.faces for u in (m.updated, *m.also))
    assert claimed == list(range(nf + 3))
    # the cut's new vertices and seam edges are left unjudged, never called new
    unjudged = got.raw["unlabelled"]["updated"]
    assert len(unjudged["vertices"]) == got.updated.counts()["vertices"] - holed.counts()["vertices"]
    assert not set(unjudged["vertices"]) & {m.updated for m in got.truth.vertices}


def test_turned_copy_is_put_back_by_registration(holed):
    truth = _self_truth(holed)
    got = reencoded(holed, holed, truth, {}, "turned", 7)
    assert got is not None and got.truth is truth
    c = layout.FACE["centroid"]  # back where they were, to registration's precision
    assert np.allclose(got.updated.features.face[:, c], holed.features.face[:, c], atol=1e-6 * holed.size())


def test_carried_renumbers_matches_pieces_and_unjudged():
    truth = Matches(faces=[Match(0, 1), Match(1, 0, also=(2,))])
    images = {"faces": [(3,), (0, 1), (2,)], "edges": [], "vertices": []}
    raw = {"unlabelled": {"updated": {"faces": [2]}}}
    got, new_raw = carried(truth, raw, images, {"faces": [4]})
    assert [(m.original, m.updated, m.also) for m in got.faces] == [(0, 0, (1,)), (1, 3, (2,))]
    assert new_raw["unlabelled"]["updated"]["faces"] == [2, 4]
    assert raw["unlabelled"]["updated"]["faces"] == [2]  # the input is not changed


def test_copy_that_loses_an_entity_is_refused(holed):
    box = from_shape(parts.box())
    assert by_exact_match(holed, box) is None
