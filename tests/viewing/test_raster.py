"""The z-buffer equals a per-pixel reference; pictures frame the whole part."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from brepmatch.viewing import raster


def _reference(cam, positions, triangles):
    """Per pixel centre, per triangle: the nearest covering triangle (the slow, plain way)."""
    w, h = cam.size
    tri = raster.project(cam, positions)[triangles]
    depth = np.full((h, w), -np.inf)
    ids = np.full((h, w), -1)
    for t in range(len(tri)):
        for r in range(h):
            for c in range(w):
                inside, z = raster._cover(tri[t : t + 1], np.array([[c + 0.5]]), np.array([[r + 0.5]]))
                if inside[0, 0] and z[0, 0] > depth[r, c]:
                    depth[r, c], ids[r, c] = z[0, 0], t
    return depth, ids


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10**6), n=st.integers(1, 12))
def test_rasterise_equals_the_per_pixel_reference(seed, n):
    rng = np.random.default_rng(seed)
    positions = rng.uniform(-10, 10, (3 * n, 3))
    triangles = np.arange(3 * n).reshape(n, 3)
    cam = raster.frame(positions, 28, -58, (24, 20))
    depth, ids = raster.rasterise(cam, positions, triangles)
    ref_depth, ref_ids = _reference(cam, positions, triangles)
    same = (ids == ref_ids) | np.isclose(depth, ref_depth)  # ties between coincident depths
    assert same.all() and np.allclose(np.where(ids >= 0, depth, 0), np.where(ref_ids >= 0, ref_depth, 0))


@settings(max_examples=20, deadline=None)
@given(
    elev=st.floats(-89, 89),
    azim=st.floats(-180, 180),
    scale=st.floats(1e-2, 1e3),
    w=st.integers(40, 400),
    h=st.integers(40, 400),
)
def test_framing_keeps_every_point_inside_the_margin(elev, azim, scale, w, h):
    pts = np.random.default_rng(1).normal(size=(50, 3)) * scale
    cam = raster.frame(pts, elev, azim, (w, h))
    xy = raster.project(cam, pts)[:, :2]
    m = raster.MARGIN * min(w, h) - 1e-6
    assert (xy[:, 0] >= m).all() and (xy[:, 0] <= w - m).all() and (xy[:, 1] >= m).all() and (xy[:, 1] <= h - m).all()


def test_hidden_edges_are_hidden():
    """A square in front of another: the far square's edges behind it are not drawn."""
    near = np.array([[0, 0, 1], [10, 0, 1], [10, 10, 1], [0, 10, 1]], float)
    far = near - [[-2, -2, 5]]
    positions = np.r_[near, far]
    triangles = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    cam = raster.frame(positions, 90, -90, (100, 100))  # looking down Z
    depth, ids = raster.rasterise(cam, positions, triangles)
    assert set(np.unique(ids)) == {-1, 0, 1, 2, 3}
    inner = np.array([[5, 5, -4], [8, 5, -4]], float)  # an edge on the far square, behind the near one
    outer = np.array([[11, 11, -4], [11.9, 11, -4]], float)  # on the far square, in sight
    r, _ = raster.visible_edge_pixels(cam, depth, [inner], tolerance=2.5 / cam.scale)
    assert len(r) == 0
    r, _ = raster.visible_edge_pixels(cam, depth, [outer], tolerance=2.5 / cam.scale)
    assert len(r) > 0


def test_a_picture_of_several_bodies_draws_every_body(tmp_path):
    """render draws every body of a multi-body pair: each body's faces are tessellated."""
    import parts

    from brepmatch.kernel.mesh import tessellate
    from brepmatch.loading.part import from_shape
    from brepmatch.methods import match
    from brepmatch.viewing.render import render

    part = from_shape(parts.multi_solid())
    mesh = tessellate(part.shape, part.size())
    drawn = set(mesh.triangle_face.tolist())
    assert all(set(b.faces.tolist()) <= drawn for b in part.bodies) and len(part.bodies) == 3
    out = tmp_path / "bodies.png"
    render(part, part, match(part, part, "exact"), out)
    assert out.stat().st_size > 1000
