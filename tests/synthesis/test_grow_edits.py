"""The ``grow`` family: moves drawn as shares of the part's largest extent, thin directions
first (a thin plate pulled as thick as it is long), checked by construction on plates."""

import numpy as np
import parts
from hypothesis import given, settings
from hypothesis import strategies as st

from brepmatch.features.layout import FACE
from brepmatch.kernel import ops
from brepmatch.kernel.history import History
from brepmatch.loading.part import from_shape
from brepmatch.synthesis import edits as ed
from brepmatch.synthesis.variation import MAX_VOLUME_CHANGE, plan

KINDS = ("faces", "edges", "vertices")
PLATE = (60.0, 40.0, 3.0)  # mm: the largest extent 60, the thin one 3


def _plate():
    return from_shape(parts.box(*PLATE))


_truth = parts.history_truth


def _in_size_reach(d: float) -> bool:
    lo, hi = ed.SIZE_REACH
    return lo * max(PLATE) - 1e-9 <= d <= hi * max(PLATE) + 1e-9


def test_thin_first_draws_a_plates_broad_faces_by_inverse_extent():
    """Odds inverse to the extent along the normal: the two 60 x 40 faces (3 mm apart) are
    drawn with probability (2/3) / (2/3 + 2/40 + 2/60) = 0.889 of the six."""
    src = _plate()
    faces = np.arange(6)
    broad = set(np.flatnonzero(np.isclose(np.abs(ed._outward_plane_normals(src)[:, 2]), 1.0)).tolist())
    assert len(broad) == 2
    rng = np.random.default_rng(0)
    draws = [ed._thin_first(src, faces, rng) for _ in range(400)]
    share = np.mean([f in broad for f in draws])
    assert abs(share - (2 / 3) / (2 / 3 + 2 / 40 + 2 / 60)) < 0.05


def test_thin_axis_prefers_the_thin_extent():
    box = np.array([0.0, 0.0, 0.0, *PLATE])
    rng = np.random.default_rng(1)
    axes = [ed._thin_axis(box, rng) for _ in range(400)]
    expected = (1 / 3) / (1 / 60 + 1 / 40 + 1 / 3)
    assert abs(np.mean(np.equal(axes, 2)) - expected) < 0.05


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_a_grown_push_pull_keeps_every_partner_and_the_walls_stretch(seed):
    """A plate face pulled out by a share of the part's length: every face, edge and vertex keeps
    its partner, the pulled face moves by the distance along its normal, and each of the four
    walls it meets grows by the distance times the edge it shares."""
    src = _plate()
    hist = History(src.index)
    shape, p = ed.push_pull(src.shape, src, np.random.default_rng(seed), hist, reach=(0.2, 1.5), size_share=1.0)
    up, t = _truth(src, hist, shape)
    assert p["distance"] > 0 and _in_size_reach(p["distance"])
    for k in KINDS:
        assert len(t[k]) == src.counts()[k] == up.counts()[k]
    f = p["faces"][0]
    n = np.asarray(p["normal"])
    cs, cu = src.features.face[:, FACE["centroid"]], up.features.face[:, FACE["centroid"]]
    area_s, area_u = src.features.face[:, FACE["area"]][:, 0], up.features.face[:, FACE["area"]][:, 0]
    assert np.allclose(cu[t["faces"][f]["updated"]] - cs[f], n * p["distance"], atol=1e-6)
    walls = [w for w in range(6) if abs(ed._outward_plane_normals(src)[w] @ n) < 1e-9]
    assert len(walls) == 4
    for w in walls:
        shared = _shared_length(src, f, w)
        assert np.isclose(area_u[t["faces"][w]["updated"]] - area_s[w], p["distance"] * shared, rtol=1e-6)


def _shared_length(part, a: int, b: int) -> float:
    """Length (mm) of the edges faces a and b share."""
    adj = part.graph.face_adjacency
    edges = adj[(adj[:, 0] == a) & (adj[:, 1] == b), 2]
    return float(part.features.edge[edges, ed.E["length"]][:, 0].sum())


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_a_grown_offset_group_moves_out_by_a_share_of_the_part(seed):
    """An offset group drawn by size: outwards, by SIZE_REACH of the largest extent, every face of
    the group keeping its partner and the part one valid solid, its volume grown."""
    src = from_shape(parts.box_with_holes())
    hist = History(src.index)
    try:
        shape, p = ed.offset_group(src.shape, src, np.random.default_rng(seed), hist, size_share=1.0)
    except (ed.EditFailed, ops.OpFailed):
        return
    assert p["scale"] == "size" and p["distance"] > 0
    box = src.features.bbox()
    lo, hi = ed.SIZE_REACH
    assert lo * np.max(box[3:] - box[:3]) - 1e-9 <= p["distance"] <= hi * np.max(box[3:] - box[:3]) + 1e-9
    assert ops.solid_count(shape) == 1 and ops.is_valid(shape)
    up, t = _truth(src, hist, shape)
    assert all(f in t["faces"] for f in p["faces"])
    assert ops.volume(shape) > ops.volume(src.shape)


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_a_grown_stretch_lengthens_the_plate_by_its_distance(seed):
    """A size-drawn stretch always lengthens: the extent along its axis grows by exactly the
    distance, a share of the plate's length, and every face keeps its partner."""
    src = _plate()
    hist = History(src.index)
    shape, p = ed.stretch(src.shape, src, np.random.default_rng(seed), hist, reach=(0.1, 3.0), log=True, size_share=1.0)
    up, t = _truth(src, hist, shape)
    ext = lambda part: np.ptp(part.features.vertex[:, p["axis"]])  # noqa: E731
    assert p["distance"] > 0 and _in_size_reach(p["distance"])
    assert np.isclose(ext(up), ext(src) + p["distance"], atol=1e-6)
    assert len(t["faces"]) == 6 == up.counts()["faces"]


def test_without_size_share_no_move_is_drawn_by_size():
    """The direct family's edits never draw the size scale (its datasets stay reproducible)."""
    src = from_shape(parts.slotted_block())
    for seed in range(10):
        try:
            _, p = ed.DIRECT["offset_group"](src.shape, src, np.random.default_rng(seed), History(src.index))
        except (ed.EditFailed, ops.OpFailed):
            continue
        assert p["scale"] in ("walls", "part")


def test_the_grow_recipe_plans_grow_moves_then_sketches():
    rng = np.random.default_rng(0)
    for _ in range(20):
        fam = plan("grow", rng)
        n = fam.count("grow")
        assert 1 <= n <= 4 and fam[:n] == ["grow"] * n and set(fam[n:]) <= {"across"} and len(fam) - n <= 2
    assert MAX_VOLUME_CHANGE["grow"] > MAX_VOLUME_CHANGE["direct"]
