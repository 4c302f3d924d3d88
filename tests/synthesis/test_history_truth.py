"""Ground truth whose answer is known by construction."""

import numpy as np

import parts
from brepmatch.features.layout import FACE
from brepmatch.kernel import ops
from brepmatch.loading.part import from_shape
from brepmatch.synthesis import edits as ed
from brepmatch.synthesis.history import History
from brepmatch.synthesis.variation import truth

KINDS = ("faces", "edges", "vertices")


def _truth(src, hist, shape):
    up = from_shape(shape)
    ident = {k: np.arange(src.counts()[k]) for k in KINDS}
    identu = {k: np.arange(up.counts()[k]) for k in KINDS}
    rows = truth(src, up, hist, ident, identu)
    return up, {k: {r["original"]: r for r in rows[k]} for k in KINDS}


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
