"""Registration by the whole shape: parts an edit changed all over, turned and moved."""

from __future__ import annotations

import numpy as np
import parts
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from brepmatch.errors import BadInputError
from brepmatch.kernel.ops import fuse
from brepmatch.loading.part import from_shape, placed
from brepmatch.matching import shape_fit
from brepmatch.matching.alignment import Alignment, from_json, random_motion, rotation_angle_deg
from brepmatch.matching.registration import _decide, look_alikes, register

HOLES = ((10.0, 10.0, 3.0), (30.0, 10.0, 2.0), (20.0, 22.0, 4.0))


def _holed(x: float, y: float, z: float, holes=HOLES):
    s = parts.box(x, y, z)
    for hx, hy, r in holes:
        s = parts.hole(s, hx, hy, r)
    return s


@pytest.fixture(scope="module")
def grown():
    """A block with three different holes, and the block made wider, deeper and thicker from
    one corner: no face keeps its area, no edge its length."""
    return from_shape(_holed(40.0, 30.0, 8.0)), from_shape(_holed(48.0, 33.0, 10.0))


@given(st.integers(0, 2**32 - 1))
@settings(max_examples=4, deadline=None)
def test_block_grown_all_over_is_registered_by_its_shape(grown, seed):
    original, updated = grown
    m = random_motion(np.random.default_rng(seed), 80.0)
    turned = placed(updated, m)
    assert _decide(look_alikes(original, turned), turned).how == "identity"  # look-alikes find nothing
    a = register(original, turned)
    assert a.how == "found" and a.by == "shape" and a.applied
    assert rotation_angle_deg(a.matrix[:3, :3].T @ m[:3, :3]) < 0.1
    # the kept corner's planes put it in place: exactly, or by the thickness change (top or
    # bottom kept: the surfaces alone cannot tell)
    assert np.linalg.norm(a.matrix[:3, 3] - m[:3, 3]) < 2.0 + 1e-3
    assert "whole shape" in a.describe() and a.to_json()["by"] == "shape"


def test_block_grown_in_place_is_left_alone(grown):
    original, updated = grown
    a = register(original, updated)
    assert a.how == "identity" and not a.applied


def test_symmetric_block_grown_and_turned_is_ambiguous():
    original, updated = from_shape(parts.box(40.0, 30.0, 8.0)), from_shape(parts.box(48.0, 33.0, 10.0))
    a = register(original, placed(updated, random_motion(np.random.default_rng(3), 80.0)))
    assert a.how == "ambiguous" and not a.applied and len(a.candidates) >= 2
    assert a.by == "shape" and "symmetric" in a.describe()


def _stepped(length: float):
    """A shaft of two coaxial steps along z; ``length`` of the thin step."""
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeCylinder
    from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt

    thin = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(0, 0, 10.0), gp_Dir(0, 0, 1)), 4.0, length).Shape()
    return fuse(parts.cylinder(8.0, 10.0), thin)[0]


def test_turned_part_moved_off_its_axis_is_ambiguous():
    original, updated = from_shape(_stepped(20.0)), from_shape(_stepped(35.0))
    turned = placed(updated, random_motion(np.random.default_rng(5), 60.0))
    assert shape_fit.turned_apart(original, turned) and not shape_fit.turned_apart(original, updated)
    a = register(original, turned)
    assert a.how == "ambiguous" and not a.applied
    assert register(original, updated).how == "identity"


@given(st.integers(0, 2**32 - 1))
@settings(max_examples=20, deadline=None)
def test_rotations_from_directions_include_the_motion(seed):
    """Whatever the turn, one rotation from the parts' dominant directions is it."""
    p = from_shape(parts.box_with_holes())
    m = random_motion(np.random.default_rng(seed), 50.0)
    rots = shape_fit.rotations(shape_fit.directions(p), shape_fit.directions(placed(p, m)))
    assert min(rotation_angle_deg(r.T @ m[:3, :3]) for r in rots) < 0.01


@given(st.integers(0, 2**32 - 1), st.integers(1, 60), st.integers(1, 60))
@settings(max_examples=30, deadline=None)
def test_nearest_on_a_grid_equals_brute_force(seed, n, m):
    """The grid path of ``_nearest`` (large clouds) finds what brute force finds."""
    rng = np.random.default_rng(seed)
    p, q = rng.uniform(0, 10, size=(n, 3)), rng.uniform(0, 10, size=(m, 3))
    radius = float(rng.uniform(0.5, 4.0))
    fast_j, fast_d = shape_fit._nearest(p, q, radius)
    old = shape_fit.BRUTE_FORCE
    try:
        shape_fit.BRUTE_FORCE = 0
        grid_j, grid_d = shape_fit._nearest(p, q, radius)
    finally:
        shape_fit.BRUTE_FORCE = old
    assert np.allclose(fast_d, grid_d, rtol=0, atol=1e-9)
    same = fast_j == grid_j
    # ties aside, the same neighbour
    tie = np.isclose(np.linalg.norm(p - q[np.maximum(grid_j, 0)], axis=1), fast_d) & (grid_j >= 0)
    assert (same | tie).all()


def test_overlaps_equal_one_translation_at_a_time(grown):
    original, updated = grown
    a, b = shape_fit.cloud(original), shape_fit.cloud(updated)
    ts = np.random.default_rng(0).normal(scale=3.0, size=(7, 3))
    size = max(original.size(), updated.size())
    batch = shape_fit.overlaps(a, b, np.eye(3), ts, size)
    one = [shape_fit.overlap(a, b, np.eye(3), t, size) for t in ts]
    assert np.allclose(batch, one) and 0.0 <= batch.min() and batch.max() <= 1.0 + 1e-9


def test_cloud_weighs_every_face_alike(grown):
    original, _ = grown
    c = shape_fit.cloud(original)
    assert c.weights.sum() == pytest.approx(1.0) and len(np.unique(c.codes)) == 2  # planes, cylinders
    assert np.allclose(np.linalg.norm(c.normals, axis=1), 1.0, atol=1e-5)


def test_by_is_read_back_and_checked():
    a = Alignment(np.eye(4), "found", 40, 5, 100, by="shape")
    back = from_json(a.to_json(), "t.json")
    assert back.by == "shape" and back.explained == 40
    assert from_json({"matrix": np.eye(4).tolist()}, "t.json").by == "look-alikes"
    with pytest.raises(BadInputError, match="unknown transform 'by'"):
        from_json({"matrix": np.eye(4).tolist(), "by": "magic"}, "t.json")
