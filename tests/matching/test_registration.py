"""Registration: the rigid motion between two placements of a part, and matching after it."""

from __future__ import annotations

import json

import numpy as np
import parts
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from brepmatch.errors import BadInputError
from brepmatch.features import layout
from brepmatch.kernel.placement import moved
from brepmatch.loading.part import from_shape, placed
from brepmatch.matching.alignment import Alignment, random_motion, read_transform, rotation_about, rotation_angle_deg
from brepmatch.matching.registration import kabsch, register
from brepmatch.matching.result import from_json, to_json
from brepmatch.methods import match

KINDS = ("faces", "edges", "vertices")


def _motion(seed: int, reach: float = 80.0) -> np.ndarray:
    return random_motion(np.random.default_rng(seed), reach)


@given(st.integers(0, 2**32 - 1), st.integers(3, 12))
@settings(max_examples=40, deadline=None)
def test_kabsch_recovers_a_motion(seed, n):
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, 3)) * 10
    m = random_motion(rng, 100.0)
    r, t = kabsch(p, p @ m[:3, :3].T + m[:3, 3])
    assert np.allclose(r, m[:3, :3], atol=1e-9) and np.allclose(t, m[:3, 3], atol=1e-7)
    assert np.linalg.det(r) == pytest.approx(1.0)


def test_placed_part_keeps_entity_order():
    from brepmatch.kernel.topology import extract

    p = from_shape(parts.box_with_holes())
    m = _motion(3)
    q = placed(p, m)
    assert q.counts() == p.counts()
    # its kernel handles (moved one by one) are what walking its moved shape gives
    walked, _ = extract(q.index.shape)
    for name in ("faces", "edges", "vertices", "loops", "coedges"):
        got, want = getattr(q.index, name), getattr(walked, name)
        assert len(got) == len(want) and all(a.IsEqual(b) for a, b in zip(got, want)), name
    c = layout.FACE["centroid"]
    assert np.allclose(p.features.face[:, c] @ m[:3, :3].T + m[:3, 3], q.features.face[:, c], atol=1e-9)
    v = layout.VERTEX["point"]
    assert np.allclose(p.features.vertex[:, v] @ m[:3, :3].T + m[:3, 3], q.features.vertex[:, v], atol=1e-9)


@given(st.integers(0, 2**32 - 1))
@settings(max_examples=12, deadline=None)
def test_asymmetric_block_is_registered(seed):
    """A block with three different holes, turned and moved at random: the motion is found to
    well under 0.1° and every entity then matches itself exactly."""
    shape = parts.box_with_holes()
    p, m = from_shape(shape), _motion(seed)
    q = from_shape(moved(shape, m))
    a = register(p, q)
    assert a.how == "found" and a.applied
    assert rotation_angle_deg(a.matrix[:3, :3].T @ m[:3, :3]) < 1e-3
    assert np.abs(a.matrix[:3, 3] - m[:3, 3]).max() < 1e-6
    got = match(p, q, "exact")
    for kind in KINDS:
        assert got.mapping(kind) == {i: i for i in range(p.counts()[kind])}


def test_cube_reports_ambiguity():
    """Nothing breaks a cube's symmetry: several motions explain it, none is applied."""
    shape = parts.box(10.0, 10.0, 10.0)
    m = np.eye(4)
    m[:3, :3] = rotation_about([1.0, 2.0, 3.0], 30.0)
    m[:3, 3] = (5.0, -3.0, 2.0)
    p, q = from_shape(shape), from_shape(moved(shape, m))
    a = register(p, q)
    assert a.how == "ambiguous" and not a.applied and len(a.candidates) >= 2
    assert all(c.explained == 6 + 12 for c in a.candidates)  # every face and edge
    got = match(p, q, "exact")
    assert got.alignment.how == "ambiguous" and not any(got.of(k) for k in KINDS)
    assert "ambiguous" in a.describe()


def test_part_about_an_axis_is_ambiguous():
    shape = parts.cylinder()
    a = register(from_shape(shape), from_shape(moved(shape, _motion(1))))
    assert a.how == "ambiguous" and not a.applied


@pytest.mark.parametrize("shape", [parts.box(10.0, 10.0, 10.0), parts.box_with_holes(), parts.cylinder()])
def test_parts_in_place_are_left_alone(shape):
    p = from_shape(shape)
    a = register(p, from_shape(shape))
    assert a.how == "identity" and not a.applied
    assert a.identity_explained == p.counts()["faces"] + p.counts()["edges"]


def test_edited_pair_matches_the_same_when_turned(example_parts):
    """The example bracket pair, the updated part turned and moved: the same matches as in place."""
    original, updated = example_parts
    for method in ("exact", "adjacency"):
        base = match(original, updated, method)
        turned = from_shape(moved(updated.shape, _motion(7, 40.0)))
        got = match(original, turned, method)
        assert got.alignment.how == "found"
        for kind in KINDS:
            assert got.mapping(kind) == base.mapping(kind)
        off = match(original, turned, method, align=False)
        assert off.alignment.how == "off" and len(off.faces) < len(base.faces)


def test_transform_round_trips_through_the_matches_file(example_parts, tmp_path):
    original, updated = example_parts
    m = _motion(2, 30.0)
    turned = from_shape(moved(updated.shape, m))
    got = match(original, turned, "exact")
    data = json.loads(json.dumps(to_json(got, original, turned)))
    assert data["transform"]["how"] == "found"
    back = from_json(data)
    assert np.allclose(back.alignment.matrix, got.alignment.matrix, atol=1e-9)
    path = tmp_path / "m.json"
    path.write_text(json.dumps(data))
    given_ = read_transform(str(path))
    assert given_.how == "given" and given_.applied
    again = match(original, turned, "exact", align=given_)
    assert again.mapping("faces") == got.mapping("faces")


@pytest.mark.parametrize(
    "text, why",
    [
        ('{"matrix": [1, 2, 3]}', "4x4"),
        ('{"matrix": [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}', "not a rotation"),
        ('{"matrix": [[-1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}', "not a rotation"),
        ('{"rotation": 5}', "needs a 'matrix'"),
        ("not json", "not a JSON"),
    ],
)
def test_bad_transform_files_are_refused(tmp_path, text, why):
    path = tmp_path / "t.json"
    path.write_text(text)
    with pytest.raises(BadInputError, match=why):
        read_transform(str(path))


def test_alignment_off_is_identity():
    a = Alignment.identity("off")
    assert not a.applied and a.describe() == "alignment off"


@pytest.mark.parametrize("name", ["holes", "fillets", "sphere", "nurbs"])
def test_moved_features_equal_features_of_the_moved_shape(name):
    """The numpy fast path of placed() equals reading the moved shape again."""
    from brepmatch.kernel.placement import nurbs_converted

    shape = {
        "holes": parts.box_with_holes,
        "fillets": parts.filleted_chamfered_block,
        "sphere": parts.sphere,
        "nurbs": lambda: nurbs_converted(parts.filleted_chamfered_block())[0],
    }[name]()
    m = _motion(11, 60.0)
    fast, slow = placed(from_shape(shape), m).features, from_shape(moved(shape, m)).features
    size = from_shape(shape).size()
    for field in ("face", "edge", "loop", "vertex", "edge_samples"):
        assert np.allclose(getattr(fast, field), getattr(slow, field), atol=1e-6 * size), field
    assert np.allclose(fast.face_grid, slow.face_grid, atol=1e-5 * size)  # float32 grids
    assert (fast.surfaces.code == slow.surfaces.code).all()


def test_inch_against_mm_is_reported_not_applied():
    """The same block written in inches without units: 25.4 times smaller. The scale is
    reported; nothing is matched across it."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Transform
    from OCP.gp import gp_Pnt, gp_Trsf

    shape = parts.box_with_holes()
    trsf = gp_Trsf()
    trsf.SetScale(gp_Pnt(0, 0, 0), 1 / 25.4)
    small = BRepBuilderAPI_Transform(shape, trsf, True).Shape()
    small = moved(small, _motion(4, 3.0))
    a = register(from_shape(shape), from_shape(small))
    assert a.how == "scaled" and a.scale == pytest.approx(1 / 25.4) and not a.applied
    assert "rescale" in a.describe() and a.to_json()["scale"] == pytest.approx(1 / 25.4)
    assert register(from_shape(shape), from_shape(moved(shape, _motion(4)))).how == "found"
