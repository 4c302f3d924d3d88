"""Exact matching against OpenCASCADE's own history: an entity is unchanged by an edit when the
result still holds the very same sub-shape."""

import numpy as np
import parts
import pytest
from OCP.BRepAlgoAPI import BRepAlgoAPI_Fuse
from OCP.BRepFilletAPI import BRepFilletAPI_MakeFillet
from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox
from OCP.collections import IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher as ShapeMap
from OCP.gp import gp_Pnt

from brepmatch.loading.part import from_shape, load
from brepmatch.matching.exact import exact_match

KINDS = {"faces": "faces", "edges": "edges", "vertices": "vertices"}


def kept_truth(original, updated):
    """(kind -> set of (i, j)) for every original entity the result still holds as is."""
    out = {}
    for kind in KINDS:
        m = ShapeMap()
        for s in getattr(updated.index, kind):
            m.Add(s)
        pairs = set()
        for i, s in enumerate(getattr(original.index, kind)):
            j = m.FindIndex(s)
            if j > 0:
                pairs.add((i, j - 1))
        out[kind] = pairs
    return out


def edit_fillet(s):
    mk = BRepFilletAPI_MakeFillet(s)
    mk.Add(2.0, parts.edge_at(s, 20.0, 0.0, 8.0))
    return mk.Shape()


def edit_add_hole(s):
    return parts.hole(s, 33.0, 24.0, 2.5)


def edit_resize_hole(s):
    return parts.hole(s, 20.0, 22.0, 5.0)


def edit_push_face(s):
    return BRepAlgoAPI_Fuse(s, BRepPrimAPI_MakeBox(gp_Pnt(40.0, 0.0, 0.0), 6.0, 30.0, 8.0).Shape()).Shape()


EDITS = [edit_fillet, edit_add_hole, edit_resize_hole, edit_push_face]


@pytest.mark.parametrize("edit", EDITS, ids=lambda f: f.__name__)
def test_exact_finds_kept_entities_and_nothing_changed(edit):
    base = parts.box_with_holes()
    original = from_shape(base)
    updated = from_shape(edit(base))
    truth = kept_truth(original, updated)
    got = exact_match(original, updated)
    for kind in KINDS:
        found = {(m.original, m.updated) for m in got.of(kind)}
        assert truth[kind] <= found, f"{kind}: missed {sorted(truth[kind] - found)}"
        extra = found - truth[kind]
        # anything beyond the kernel's "kept" set must be a kernel rebuild of identical geometry
        for i, j in extra:
            assert_same_geometry(original, updated, kind, i, j)


def assert_same_geometry(original, updated, kind, i, j):
    fo, fu = original.features, updated.features
    if kind == "vertices":
        np.testing.assert_allclose(fo.vertex[i, :3], fu.vertex[j, :3], atol=1e-6)
    elif kind == "edges":
        a, b = fo.edge_samples[i, :, :3], fu.edge_samples[j, :, :3]
        assert min(np.abs(a - b).max(), np.abs(a - b[::-1]).max()) < 1e-6
    else:
        from brepmatch.features.layout import FACE

        keep = np.ones(FACE.width, dtype=bool)
        keep[FACE["origin"]] = False  # canonical points refer to each part's own centre
        np.testing.assert_allclose(fo.face[i, keep], fu.face[j, keep], atol=1e-6)


def test_fillet_removes_edge_and_its_vertices_from_exact():
    base = parts.box(30.0, 20.0, 10.0)
    original = from_shape(base)
    mk = BRepFilletAPI_MakeFillet(base)
    mk.Add(2.0, parts.edge_at(base, 15.0, 0.0, 10.0))
    updated = from_shape(mk.Shape())
    got = exact_match(original, updated)
    # the two faces along the edge shrink: 4 of 6 faces unchanged; 2 end faces gain an arc
    assert len(got.faces) == 2  # bottom and back faces only (ends gain an arc, the two sides shrink)
    assert len(got.vertices) == 6
    assert updated.counts()["faces"] == 7


def test_identical_parts_match_completely_through_step(step_file):
    s = parts.filleted_chamfered_block()
    a = load(step_file(s, "a.step"))
    b = load(step_file(s, "b.step"))
    got = exact_match(a, b)
    for kind in KINDS:
        assert len(got.of(kind)) == a.counts()[kind] == b.counts()[kind]


def test_moved_part_matches_nothing():
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Transform
    from OCP.gp import gp_Trsf, gp_Vec

    s = parts.box_with_holes()
    t = gp_Trsf()
    t.SetTranslation(gp_Vec(0.5, 0.0, 0.0))
    moved = BRepBuilderAPI_Transform(s, t, True).Shape()
    got = exact_match(from_shape(s), from_shape(moved))
    assert len(got.faces) == 0


def test_one_to_one_and_deterministic():
    s = parts.box_with_holes()
    a, b = from_shape(s), from_shape(edit_add_hole(s))
    r1, r2 = exact_match(a, b), exact_match(a, b)
    r1.check_one_to_one()
    for kind in KINDS:
        assert r1.pairs(kind).tolist() == r2.pairs(kind).tolist()


def test_delta_option_widens_coincidence():
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Transform
    from OCP.gp import gp_Trsf, gp_Vec

    s = parts.box(10.0, 10.0, 10.0)
    t = gp_Trsf()
    t.SetTranslation(gp_Vec(0.01, 0.0, 0.0))
    moved = BRepBuilderAPI_Transform(s, t, True).Shape()
    a, b = from_shape(s), from_shape(moved)
    assert len(exact_match(a, b).vertices) == 0
    assert len(exact_match(a, b, delta=0.02).vertices) == 8
