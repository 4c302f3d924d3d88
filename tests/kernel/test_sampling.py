"""The one kernel pass: the plan asks for exactly what only the kernel can give, and the
samples answer it row for row."""

from __future__ import annotations

import numpy as np
import parts
import pytest

from brepmatch.features import faces as ff
from brepmatch.features.compute import compute, plan
from brepmatch.features.edges import EDGE_SAMPLES
from brepmatch.features.surfaces import CONE, PLANE, TORUS
from brepmatch.kernel import sampling
from brepmatch.kernel.placement import nurbs_converted
from brepmatch.kernel.topology import extract
from brepmatch.loading.part import from_shape


def _pass(shape):
    index, raw = extract(shape)
    desc = sampling.describe(index, raw)
    todo = plan(desc, raw)
    return index, raw, desc, todo, sampling.sample(index, desc.curves, todo)


def _torus_cut_block():
    """A block with a B-spline torus cut into it: tori are not recognised, so its faces stay free-form."""
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeTorus

    ring = nurbs_converted(BRepPrimAPI_MakeTorus(8.0, 3.0).Shape())[0]
    return BRepAlgoAPI_Cut(parts.box(30, 30, 10), ring).Shape()


SHAPES = {
    "analytic": parts.filleted_chamfered_block,
    "b-spline": lambda: nurbs_converted(parts.filleted_chamfered_block())[0],
    "free-form torus": _torus_cut_block,
}


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_the_plan_asks_for_what_only_the_kernel_gives_and_is_answered_row_for_row(name):
    converted = name != "analytic"
    index, raw, desc, todo, got = _pass(SHAPES[name]())
    native = desc.surfaces.native
    assert np.array_equal(todo.grid_faces, np.flatnonzero(native > CONE))
    assert set(todo.pcurve_faces.tolist()) == set(np.flatnonzero(native != PLANE).tolist())
    assert (desc.surfaces.code[todo.normal_faces] > TORUS).all()
    if not converted:  # analytic: the kernel is asked for nothing but the descriptors
        assert len(todo.edges) == len(todo.grid_faces) == len(todo.normal_faces) == 0
    elif name == "b-spline":  # every curve written free-form: the kernel samples every edge
        assert len(todo.edges) == int((~raw.edge_degenerate).sum())
    else:  # an unrecognised free-form face: its normals along the edges it shares come from the kernel
        assert len(todo.normal_faces) > 0
    assert got.edge_points.shape == (len(todo.edges), EDGE_SAMPLES, 3)
    assert got.grid_points.shape[:2] == (len(todo.grid_faces), ff.GRID * ff.GRID) or len(todo.grid_faces) == 0
    assert len(got.pcurves) == len(todo.pcurve_faces)
    assert np.allclose(np.linalg.norm(got.normals, axis=1), 1.0)


def test_the_pass_gives_the_features_load_gives():
    shape = nurbs_converted(parts.box_with_holes())[0]
    index, raw, desc, todo, got = _pass(shape)
    graph, feats = compute(desc, got, raw, lambda which: sampling.tight_boxes(index.faces, which))
    part = from_shape(shape)
    for a, b in (
        (feats.face, part.features.face),
        (feats.edge, part.features.edge),
        (feats.face_grid, part.features.face_grid),
    ):
        assert np.array_equal(a, b)
    assert np.array_equal(graph.edge_convexity, part.graph.edge_convexity)


def test_tight_boxes_are_the_kernels():
    index, *_ = _pass(parts.sphere())
    box = sampling.tight_boxes(index.faces, np.array([0]))
    assert box.shape == (1, 6) and np.allclose(box[0], [-5, -5, -5, 5, 5, 5], atol=1e-6)


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_mid_params_are_the_middle_of_the_numpy_samples(name):
    from brepmatch.features.edges import _analytic_samples, kernel_sampled, mid_params

    _, raw, desc, _, _ = _pass(SHAPES[name]())
    want = _analytic_samples(desc.curves, raw.edge_degenerate)[2][:, EDGE_SAMPLES // 2]
    got = mid_params(desc.curves, raw.edge_degenerate)
    other = kernel_sampled(desc.curves, raw.edge_degenerate)
    assert np.isnan(got[other]).all()
    keep = np.setdiff1d(np.arange(len(got)), other)
    assert np.array_equal(got[keep], want[keep])
