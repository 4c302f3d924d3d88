import numpy as np
import parts
from hypothesis import given, settings
from hypothesis import strategies as st

from brepmatch.features import layout, surfaces
from brepmatch.features.faces import GRID
from brepmatch.features.frame import Frame
from brepmatch.kernel.geometry import tight_bbox
from brepmatch.loading.part import from_shape

F, E = layout.FACE, layout.EDGE


def test_layout_widths_match_matrices():
    p = from_shape(parts.box_with_holes())
    assert p.features.face.shape == (p.graph.n_faces, F.width)
    assert p.features.edge.shape == (p.graph.n_edges, E.width)
    assert p.features.loop.shape == (p.graph.n_loops, layout.LOOP.width)
    assert p.features.vertex.shape == (p.graph.n_vertices, layout.VERTEX.width)
    assert p.features.face_grid.shape == (p.graph.n_faces, GRID, GRID, 7)
    for m in (p.features.face, p.features.edge, p.features.loop, p.features.vertex):
        assert np.isfinite(m).all()
    assert (p.features.face[:, F["surface"]].sum(axis=1) == 1).all()


def test_box_face_features():
    p = from_shape(parts.box(30.0, 20.0, 10.0))
    f = p.features.face
    assert sorted(f[:, F["area"]][:, 0].round(9)) == [200, 200, 300, 300, 600, 600]
    assert np.allclose(sorted(f[:, F["perimeter"]][:, 0]), [60, 60, 80, 80, 100, 100])
    assert np.allclose(p.features.bbox(), [0, 0, 0, 30, 20, 10])
    # every grid sample of a rectangle is inside, on the face's plane, normal pointing out
    g = p.features.face_grid
    assert (g[..., 6] == 1).all()
    centre = np.array([15.0, 10.0, 5.0])
    outward = np.einsum("fijk,fijk->fij", g[..., 3:6], g[..., :3] - centre)
    assert (outward > 0).all()


def test_inside_mask_of_plate_with_hole():
    p = from_shape(parts.hole(parts.box(20.0, 20.0, 5.0), 10.0, 10.0, 4.0))
    f = p.features
    top = int(np.argmax(f.face[:, F["centroid"]][:, 2] + 100 * f.face[:, F["surface"]][:, 0]))
    inside = f.face_grid[top, ..., 6].mean()
    assert abs(inside - (1 - np.pi * 16 / 400)) < 0.03
    pts = f.face_grid[top][f.face_grid[top, ..., 6] == 1][:, :3]
    assert (np.hypot(pts[:, 0] - 10, pts[:, 1] - 10) >= 4.0 - 1e-6).all()


def test_cylinder_features_and_grid_on_surface():
    p = from_shape(parts.cylinder(5.0, 12.0))
    f = p.features
    cyl = int(np.flatnonzero(f.surfaces.code == surfaces.CYLINDER)[0])
    assert np.isclose(f.face[cyl, F["radius"]][0], 5.0)
    assert np.allclose(np.abs(f.face[cyl, F["axis"]]), [0, 0, 1])
    pts = f.face_grid[cyl, ..., :3].reshape(-1, 3)
    assert np.allclose(np.hypot(pts[:, 0], pts[:, 1]), 5.0)
    nrm = f.face_grid[cyl, ..., 3:6].reshape(-1, 3)
    assert np.allclose(nrm[:, :2] * 5.0, pts[:, :2], atol=1e-5)  # outward radial normals


def test_boxes_are_tight():
    p = from_shape(parts.box_with_holes())
    for i, e in enumerate(p.index.edges):
        assert np.allclose(p.features.edge[i, E["bbox"]], tight_bbox(e), atol=1e-6)
    for i, f in enumerate(p.index.faces):
        assert np.allclose(p.features.face[i, F["bbox"]], tight_bbox(f), atol=1e-6)


def test_edge_points_and_mid_by_arc_length():
    p = from_shape(parts.filleted_chamfered_block())
    e = p.features.edge
    v = p.features.vertex[:, :3]
    ev = p.graph.edge_vertices
    assert np.allclose(e[:, E["start"]], v[ev[:, 0]], atol=1e-6)
    assert np.allclose(e[:, E["end"]], v[ev[:, 1]], atol=1e-6)
    s = p.features.edge_samples[..., :3]
    seg = np.linalg.norm(np.diff(s, axis=1), axis=-1)
    assert np.allclose(seg.sum(axis=1), e[:, E["length"]][:, 0], rtol=5e-3)  # chords of arcs
    half = seg[:, : seg.shape[1] // 2].sum(axis=1)
    assert np.allclose(half, 0.5 * seg.sum(axis=1), rtol=1e-3)


def test_pair_frame_maps_into_unit_box():
    a = from_shape(parts.box(30.0, 20.0, 10.0))
    b = from_shape(parts.box_with_holes())
    frame = Frame.of_boxes(a.features.bbox(), b.features.bbox())
    for part in (a, b):
        n = part.features.in_frame(frame)
        box = n.face[:, F["bbox"]]
        assert box.min() >= -0.5 - 1e-12 and box.max() <= 0.5 + 1e-12
        assert np.allclose(n.face[:, F["area"]], part.features.face[:, F["area"]] / frame.scale**2)
        back = frame.points_back(n.vertex[:, :3])
        assert np.allclose(back, part.features.vertex[:, :3])


def test_canonical_cylinder_point_is_nearest_to_reference():
    p = from_shape(parts.hole(parts.box(20.0, 20.0, 5.0), 10.0, 10.0, 4.0))
    f = p.features
    cyl = int(np.flatnonzero(f.surfaces.code == surfaces.CYLINDER)[0])
    origin = f.face[cyl, F["origin"]]
    assert np.allclose(origin, [10.0, 10.0, 2.5])


unit = st.floats(-1, 1, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(st.tuples(unit, unit, unit).filter(lambda v: np.linalg.norm(v) > 1e-3))
def test_sign_normalise_picks_one_of_v_and_minus_v(v):
    d = np.array([v])
    a, b = surfaces.sign_normalise(d), surfaces.sign_normalise(-d)
    assert np.allclose(a, b)
    assert np.allclose(a, d) or np.allclose(a, -d)


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 5), st.tuples(unit, unit, unit).filter(lambda v: np.linalg.norm(v) > 1e-3), st.floats(0, 2e-5))
def test_sign_normalise_is_stable_under_a_registration_error(axis, about, angle):
    """A direction along an axis, turned by the error a registered motion may carry (up to
    2e-5 rad), keeps its canonical sign (it flipped with the old 1e-7 tolerance)."""
    from brepmatch.matching.alignment import rotation_about

    d = np.eye(3)[axis % 3] * (1 if axis < 3 else -1)
    turned = rotation_about(np.asarray(about), np.degrees(angle)) @ d
    assert np.allclose(surfaces.sign_normalise(turned[None]), surfaces.sign_normalise(d[None]), atol=1e-4)


@settings(max_examples=200, deadline=None)
@given(
    st.floats(0.1, 50),
    st.floats(-7, 7),
    st.floats(0.01, 2 * np.pi),
    st.tuples(unit, unit, unit).filter(lambda v: np.linalg.norm(v) > 1e-2),
)
def test_circle_arc_box_matches_dense_sampling(r, t0, span, axis):
    z = np.array(axis) / np.linalg.norm(axis)
    x = np.cross(z, [1.0, 0, 0] if abs(z[0]) < 0.9 else [0, 1.0, 0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    frame = np.array([[[1.0, 2.0, 3.0], x, y, z]])
    box = surfaces.circle_arc_bbox(frame, np.array([r]), np.array([[t0, t0 + span]]))[0]
    t = np.linspace(t0, t0 + span, 20001)
    pts = frame[0, 0] + r * (np.cos(t)[:, None] * x + np.sin(t)[:, None] * y)
    want = np.r_[pts.min(axis=0), pts.max(axis=0)]
    assert np.allclose(box, want, atol=r * 1e-6 + 1e-9)


def test_points_in_polygon_with_hole():
    sq = np.array([[0, 0], [4, 0], [4, 4], [0, 4], [0, 0]], float)
    hole = np.array([[1, 1], [1, 3], [3, 3], [3, 1], [1, 1]], float)
    segs = np.concatenate([np.stack([p[:-1], p[1:]], 1) for p in (sq, hole)])
    pts = np.array([[0.5, 0.5], [2, 2], [3.5, 2], [5, 5], [-1, 2]])
    assert surfaces.points_in_polygon(pts, segs).tolist() == [True, False, True, False, False]
