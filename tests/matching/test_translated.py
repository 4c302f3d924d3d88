"""Exact matching under a common translation (rigidly moved regions)."""

import numpy as np
import parts
from hypothesis import given, settings
from hypothesis import strategies as st
from OCP.BRepAlgoAPI import BRepAlgoAPI_Fuse
from OCP.BRepBuilderAPI import BRepBuilderAPI_Transform
from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox
from OCP.gp import gp_Pnt, gp_Trsf, gp_Vec

from brepmatch.features.layout import FACE
from brepmatch.loading.part import from_shape
from brepmatch.matching.exact import exact_match
from brepmatch.matching.result import KINDS
from brepmatch.matching.translated import translated_match


def _moved(shape, t):
    tr = gp_Trsf()
    tr.SetTranslation(gp_Vec(*t))
    return BRepBuilderAPI_Transform(shape, tr, True).Shape()


@settings(max_examples=8, deadline=None)
@given(
    t=st.tuples(st.floats(-20, 20), st.floats(-20, 20), st.floats(-20, 20)).filter(lambda v: np.linalg.norm(v) > 0.1)
)
def test_a_moved_part_is_matched_entity_for_entity(t):
    s = parts.box_with_holes()
    a, b = from_shape(s), from_shape(_moved(s, t))
    ex = exact_match(a, b)
    assert not ex.faces
    got = translated_match(a, b, ex)
    for kind in KINDS:
        assert sorted(got.pairs(kind).tolist()) == [[i, i] for i in range(a.counts()[kind])]
        assert all(m.source == "translated" and m.score == 1.0 for m in got.of(kind))


def _with_boss(x):
    return BRepAlgoAPI_Fuse(
        parts.box(60.0, 30.0, 8.0), BRepPrimAPI_MakeBox(gp_Pnt(x, 10.0, 8.0), 8.0, 6.0, 5.0).Shape()
    ).Shape()


def test_a_moved_boss_is_matched_and_nothing_else():
    a, b = from_shape(_with_boss(10.0)), from_shape(_with_boss(27.5))
    ex = exact_match(a, b)
    got = translated_match(a, b, ex)
    got.check_one_to_one()
    fa, fb = a.features.face, b.features.face
    assert len(got.faces) >= 4  # the boss's top and its side faces
    for m in got.faces:
        d = fb[m.updated, FACE["centroid"]] - fa[m.original, FACE["centroid"]]
        assert np.allclose(d, [17.5, 0.0, 0.0], atol=1e-6)
    for kind in KINDS:  # disjoint from the exact matches on both sides
        ea = {m.original for m in ex.of(kind)}
        eb = {m.updated for m in ex.of(kind)}
        assert not any(m.original in ea or m.updated in eb for m in got.of(kind))


def test_nothing_moved_nothing_found():
    s = parts.box_with_holes()
    a, b = from_shape(s), from_shape(parts.hole(s, 33.0, 24.0, 2.5))
    got = translated_match(a, b, exact_match(a, b))
    assert not got.faces and not got.edges and not got.vertices
