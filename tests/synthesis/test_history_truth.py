"""Ground truth whose answer is known by construction."""

import json

import numpy as np
import parts
from hypothesis import given, settings
from hypothesis import strategies as st

from brepmatch.features.layout import EDGE, FACE
from brepmatch.kernel import ops
from brepmatch.kernel.history import History
from brepmatch.loading.part import from_shape
from brepmatch.synthesis import edits as ed

KINDS = ("faces", "edges", "vertices")


_truth = parts.history_truth


def test_fillet_one_box_edge():
    src = from_shape(parts.box(30.0, 20.0, 10.0))
    edge = parts.edge_at(src.shape, 15.0, 0.0, 10.0)
    e_idx = next(i for i, e in enumerate(src.index.edges) if e.IsSame(edge))
    hist = History(src.index)
    shape, modified = ops.fillet(src.shape, [edge], 2.0)
    hist.apply(shape, modified)
    up, t = _truth(src, hist, shape)
    assert up.counts()["faces"] == 7
    assert len(t["faces"]) == 6  # all six faces survive; the fillet face is new
    matched_updated = {r["updated"] for r in t["faces"].values()}
    new_face = (set(range(7)) - matched_updated).pop()
    assert up.features.surfaces.code[new_face] == 1  # the cylindrical fillet face
    assert e_idx not in t["edges"]  # the filleted edge is gone
    gone = set(src.graph.edge_vertices[e_idx].tolist())
    assert gone.isdisjoint(t["vertices"]) and len(t["vertices"]) == 6


def test_through_hole_added_to_plate():
    src = from_shape(parts.box(40.0, 30.0, 5.0))
    hist = History(src.index)
    shape, modified = ops.cut(src.shape, ops.cylinder((20.0, 15.0, -1.0), (0, 0, 1), 3.0, 10.0))
    hist.apply(shape, modified)
    up, t = _truth(src, hist, shape)
    assert len(t["faces"]) == 6 and up.counts()["faces"] == 7
    sources = sorted(r["source"] for r in t["faces"].values())
    assert sources.count("modified") == 2 and sources.count("kept") == 4  # top and bottom got a hole
    assert len(t["edges"]) == 12 and len(t["vertices"]) == 8


def test_push_face_out_moves_it():
    src = from_shape(parts.box(30.0, 20.0, 10.0))
    rng = np.random.default_rng(1)
    hist = History(src.index)
    shape, params = ed.push_pull(src.shape, src, rng, hist)
    up, t = _truth(src, hist, shape)
    assert up.counts() == src.counts()
    assert len(t["faces"]) == 6 and len(t["edges"]) == 12 and len(t["vertices"]) == 8
    f = params["faces"][0]
    moved = t["faces"][f]["updated"]
    delta = up.features.face[moved, FACE["centroid"]] - src.features.face[f, FACE["centroid"]]
    assert np.allclose(delta, np.asarray(params["normal"]) * params["distance"], atol=1e-6)


def test_hole_resized_keeps_its_identity():
    src = from_shape(parts.hole(parts.box(40.0, 30.0, 8.0), 20.0, 15.0, 4.0))
    rng = np.random.default_rng(0)
    hist = History(src.index)
    shape, params = ed.hole_resize(src.shape, src, rng, hist)
    up, t = _truth(src, hist, shape)
    h = params["face"]
    new = t["faces"][h]["updated"]
    assert np.isclose(up.features.surfaces.radii[new, 0], params["new_radius"])
    assert t["faces"][h]["source"] == "modified"
    assert len(t["faces"]) == src.counts()["faces"] == up.counts()["faces"]


def test_history_never_alters_the_source():
    src = from_shape(parts.box_with_holes())
    before = src.features.face.copy()
    for seed in range(3):
        from brepmatch.synthesis.variation import make_variation

        try:
            make_variation(src, "complete", np.random.default_rng(seed))
        except Exception:
            pass
    assert ops.is_valid(src.shape)
    again = from_shape(src.shape)
    assert np.allclose(again.features.face, before)


def _top_faces(part, z):
    c = part.features.face[:, FACE["centroid"]]
    return [int(i) for i in np.flatnonzero(np.isclose(c[:, 2], z) & (part.features.surfaces.code == 0))]


@settings(max_examples=8, deadline=None)
@given(d=st.floats(-4.0, 12.0).filter(lambda x: abs(x) > 0.05))
def test_a_moved_face_group_keeps_every_partner_and_its_neighbours_stretch(d):
    """One side of a part across a slot (both coplanar top faces) moved by d: every face,
    edge and vertex keeps its partner; the group moves by d along its normal; the walls
    that meet it stretch by d; faces away from it stay unchanged."""
    src = from_shape(parts.slotted_block())
    group = ed.face_group(src, _top_faces(src, 20.0)[0], "coplanar", np.random.default_rng(0))
    assert sorted(group) == sorted(_top_faces(src, 20.0)) and len(group) == 2
    up, t = _truth(src, *_offset_shape(src, group, d))
    for k in KINDS:
        assert len(t[k]) == src.counts()[k] == up.counts()[k]
    cs, cu = src.features.face[:, FACE["centroid"]], up.features.face[:, FACE["centroid"]]
    area_s, area_u = src.features.face[:, FACE["area"]][:, 0], up.features.face[:, FACE["area"]][:, 0]
    for f in range(src.counts()["faces"]):
        g = t["faces"][f]["updated"]
        if f in group:
            assert np.allclose(cu[g] - cs[f], [0.0, 0.0, d], atol=1e-6)
        elif np.isclose(cs[f, 2], 0.0) or np.isclose(cs[f, 2], 5.0):  # bottom and slot floor
            assert np.isclose(area_u[g], area_s[f]) and t["faces"][f]["source"] == "kept"
        else:  # a vertical wall that meets the moved faces grows by d times the edges it shares
            adj = src.graph.face_adjacency
            shared = adj[(adj[:, 0] == f) & np.isin(adj[:, 1], group), 2]
            length = src.features.edge[shared, EDGE["length"]][:, 0].sum()
            assert length > 0 and np.isclose(area_u[g] - area_s[f], d * length, rtol=1e-6)


def _offset_shape(src, group, d):
    hist = History(src.index)
    shape, modified = ops.offset_faces(src.shape, [src.index.faces[i] for i in group], [d] * len(group))
    hist.apply(shape, modified)
    return hist, shape


def test_tangent_group_is_the_fillet_chain():
    src = from_shape(parts.filleted_chamfered_block())
    fillet = int(np.flatnonzero(src.features.surfaces.code == 1)[0])
    group = ed.face_group(src, fillet, "tangent", np.random.default_rng(0))
    # the fillet and the two faces it blends into, nothing across a sharp edge
    assert fillet in group and len(group) == 3
    up, t = _truth(src, *_offset_shape(src, group, 1.0))
    assert len(t["faces"]) == src.counts()["faces"]


def _offset_edits(src, seeds: int):
    """(history, shape, params) of each ``offset_group`` edit of ``src`` that succeeds, by seed."""
    for seed in range(seeds):
        hist = History(src.index)
        try:
            shape, params = ed.offset_group(src.shape, src, np.random.default_rng(seed), hist)
        except (ed.EditFailed, ops.OpFailed):
            continue
        yield hist, shape, params


def test_offset_group_edit_keeps_the_part_one_valid_solid():
    src = from_shape(parts.box_with_holes())
    made = 0
    for hist, shape, params in _offset_edits(src, 12):
        assert ops.solid_count(shape) == 1 and ops.is_valid(shape) and not ops.self_intersects(shape)
        assert params["mode"] in ed.GROUP_MODES and params["faces"]
        up, t = _truth(src, hist, shape)
        assert all(f in t["faces"] for f in params["faces"])  # every moved face keeps its partner
        made += 1
    assert made >= 6


def test_wall_extent_is_the_height_of_the_walls_next_to_a_group():
    """Slotted block: the walls next to one top face are 20 mm tall; those next to the slot
    floor are 15 (the slot's sides) and 20 (the front and back), median 17.5."""
    src = from_shape(parts.slotted_block())
    up = np.array([0.0, 0.0, 1.0])
    assert np.isclose(ed._wall_extent(src, _top_faces(src, 20.0)[:1], up), 20.0)
    assert np.isclose(ed._wall_extent(src, _top_faces(src, 5.0), up), 17.5)


def test_offset_group_draws_distances_from_the_part_or_from_the_walls():
    src = from_shape(parts.slotted_block())
    seen = set()
    for _, _, params in _offset_edits(src, 16):
        seen.add(params["scale"])
        if params["scale"] == "walls":
            f = params["faces"][0]
            n = np.cross(src.features.surfaces.frame[f, 1], src.features.surfaces.frame[f, 2])
            walls = ed._wall_extent(src, params["faces"], n / np.linalg.norm(n))
            lo, hi_out, hi_in = ed.LOCAL_REACH
            d = params["distance"]
            assert lo * walls - 1e-9 <= abs(d) <= (hi_out if d > 0 else hi_in) * walls + 1e-9
    assert seen == {"walls", "part"}


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_a_log_stretch_lengthens_the_part_by_its_distance(seed):
    """Stretching a box with log-drawn reach: the extent along the axis changes by exactly the
    distance, shrinking never removes the near side, and every face keeps its partner."""
    src = from_shape(parts.box(30.0, 20.0, 10.0))
    hist = History(src.index)
    shape, p = ed.stretch(src.shape, src, np.random.default_rng(seed), hist, reach=(0.1, 3.0), log=True)
    up, t = _truth(src, hist, shape)
    ext = lambda part: np.ptp(part.features.vertex[:, p["axis"]])  # noqa: E731
    assert np.isclose(ext(up), ext(src) + p["distance"], atol=1e-6)
    assert ext(up) > 0.05 * ext(src)
    assert 0.1 * ext(src) * 0.6 - 1e-9 <= abs(p["distance"]) <= 3.0 * ext(src) + 1e-9
    assert len(t["faces"]) == 6 == up.counts()["faces"]


def _plane_of(part, f):
    """(unit outward normal, offset along it) of planar face f."""
    n = ed._outward_plane_normals(part)[f]
    n = n / np.linalg.norm(n)
    return n, float(part.features.face[f, FACE["centroid"]] @ n)


def _face_at(part, point):
    """The face whose centroid is nearest ``point``."""
    c = part.features.face[:, FACE["centroid"]]
    return int(np.argmin(np.linalg.norm(c - np.asarray(point), axis=1)))


def _cut_box(x0, x1, y0, y1, depth):
    """A 40 x 30 x 10 block with the rectangle [x0, x1] x [y0, y1] of its top cut ``depth`` deep."""
    src = from_shape(parts.box(40.0, 30.0, 10.0))
    hist = History(src.index)
    assert np.allclose(ops.sketch_axes((0, 0, 1))[0], (0, 1, 0))  # a sketch's x is the block's y here
    centre = ((x0 + x1) / 2, (y0 + y1) / 2, 10.0)
    sketch = ops.sketch_face(centre, (0, 0, 1), "rectangle", (y1 - y0) / 2, (x1 - x0) / (y1 - y0))
    tool, _ = ops.prism(sketch, (0.0, 0.0, -depth))
    shape = ed._finish(src.shape, hist, ops.cut(src.shape, tool))
    return src, *_truth(src, hist, shape)


def test_a_notch_across_an_edge_keeps_every_face_and_adds_its_walls():
    src, up, t = _cut_box(10.0, 20.0, -5.0, 10.0, 4.0)
    assert up.counts()["faces"] == 10 and len(t["faces"]) == 6  # floor, back wall, two side walls new
    top, front = _face_at(src, (20, 15, 10)), _face_at(src, (20, 0, 5))
    assert t["faces"][top]["source"] == "modified" and t["faces"][front]["source"] == "modified"
    area = lambda p, f: float(p.features.face[f, FACE["area"]][0])  # noqa: E731
    assert np.isclose(area(up, t["faces"][top]["updated"]), 40 * 30 - 10 * 10)
    assert np.isclose(area(up, t["faces"][front]["updated"]), 40 * 10 - 10 * 4)


def test_a_slot_across_a_face_splits_it_the_larger_piece_scored():
    src, up, t = _cut_box(10.0, 16.0, -5.0, 35.0, 4.0)  # right of the slot 24 mm wide, left 10 mm
    top = _face_at(src, (20, 15, 10))
    row = t["faces"][top]
    assert len(row.get("also", [])) == 1
    big, small = up.features.face[[row["updated"], row["also"][0]], FACE["area"]][:, 0]
    assert np.isclose(big, 24 * 30) and np.isclose(small, 10 * 30)


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 10_000), st.sampled_from(["notch", "ledge"]))
def test_a_sketch_across_a_boundary_leaves_every_kept_face_on_its_plane(seed, name):
    """Constructive edits move no surface: every true partner lies on its original's plane, and
    the result is one valid solid (or the edit is refused)."""
    src = from_shape(parts.box_with_holes())
    hist = History(src.index)
    try:
        shape, params = getattr(ed, name)(src.shape, src, np.random.default_rng(seed), hist)
    except (ed.EditFailed, ops.OpFailed):
        return
    json.dumps(params)  # the edit's record goes into the pair's edits.json as is
    if ops.solid_count(shape) != 1 or not ops.is_valid(shape):
        return  # the generator refuses these (variation.make_variation)
    up, t = _truth(src, hist, shape)
    for f, row in t["faces"].items():
        if src.features.surfaces.code[f] != 0:
            continue
        for g in [row["updated"], *row.get("also", [])]:
            (n0, d0), (n1, d1) = _plane_of(src, f), _plane_of(up, g)
            assert np.allclose(n0, n1, atol=1e-6) and abs(d0 - d1) < 1e-6
