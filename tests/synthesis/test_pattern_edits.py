"""Pattern edits: every member edited the same way, the truth tracing each member's hole face
to its edited self, and the recognised pattern after the edit what the edit says."""

from __future__ import annotations

import numpy as np
import parts
import pytest

from brepmatch.kernel import ops
from brepmatch.kernel.history import History
from brepmatch.loading.part import from_shape
from brepmatch.recognition import recognise
from brepmatch.synthesis.edits import EditFailed
from brepmatch.synthesis.pattern_edits import PATTERNS
from brepmatch.synthesis.variation import make_variation, plan

XS = (15.0, 30.0, 45.0, 60.0)


def _row():
    s = parts.box(90.0, 60.0, 8.0)
    for x in XS:
        s = parts.hole(s, x, 20.0, 2.0)
    return s


def _edited(name: str, seeds=range(8)):
    """(source part, edit parameters, updated part, truth rows per face) for the first seed the
    edit takes."""
    src = from_shape(_row())
    for seed in seeds:
        shape, modified = ops.copy(src.shape)
        hist = History(src.index)
        hist.apply(shape, modified, renames=True)
        try:
            new, params = PATTERNS[name](shape, from_shape(shape), np.random.default_rng(seed), hist)
        except EditFailed:
            continue
        up, rows = parts.history_truth(src, hist, new)
        return src, params, up, rows["faces"]
    pytest.fail(f"{name} took none of the seeds")


def _member_faces(part) -> list[int]:
    found = recognise(part.graph, part.features)
    return [f for h in sorted(found.holes, key=lambda h: h.position[0]) for f in h.faces]


@pytest.mark.parametrize("name", ["pattern_resize", "pattern_move", "pattern_pitch", "pattern_counterbore"])
def test_every_member_is_edited_alike_and_traced_to_its_edited_self(name):
    src, params, up, faces = _edited(name)
    assert params["members"] == 4
    before = _member_faces(src)
    after = recognise(up.graph, up.features)
    (row,) = after.patterns
    assert row.kind == "linear" and row.counts == (4,)
    holes = sorted(after.holes, key=lambda h: h.position[0])
    if name == "pattern_counterbore":
        assert all(h.form == "counterbored" for h in holes)
        bores = [next(f for f in h.faces if abs(up.features.surfaces.radii[f, 0] - 2.0) < 1e-9) for h in holes]
    else:
        bores = [h.faces[0] for h in holes]
    # each member's face goes to the member in its place, never to another
    assert [faces[f]["updated"] for f in before] == bores
    if name == "pattern_resize":
        assert {round(h.diameter / 2, 9) for h in holes} == {round(params["new_radius"], 9)}
    if name == "pattern_pitch":
        assert abs(row.pitches[0] - params["new_pitch"]) < 1e-6


def test_a_dropped_member_has_no_partner_and_an_added_one_none_of_the_originals():
    src, params, up, faces = _edited("pattern_drop")
    before = _member_faces(src)
    gone = before[0 if params["dropped"] == 0 else -1]
    assert gone not in faces or faces[gone]["updated"] is None
    assert len(recognise(up.graph, up.features).holes) == 3
    src, params, up, faces = _edited("pattern_extend")
    after = _member_faces(up)
    assert len(after) == 5 and len({faces[f]["updated"] for f in _member_faces(src)} & set(after)) == 4


def test_the_patterns_recipe_plans_one_pattern_edit_first():
    rng = np.random.default_rng(0)
    for _ in range(20):
        fam = plan("patterns", rng)
        assert fam[0] == "patterns" and set(fam[1:]) <= {"geometric"} and len(fam) <= 2
    v = make_variation(from_shape(_row()), "patterns", np.random.default_rng(3))
    assert v.edits[0]["edit"] in PATTERNS
