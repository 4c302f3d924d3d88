import numpy as np
import parts

from brepmatch.features.layout import EDGE, FACE
from brepmatch.kernel import ops
from brepmatch.loading.part import from_shape, load
from brepmatch.matching.adjacency import adjacency_match
from brepmatch.matching.exact import exact_match
from brepmatch.matching.overlap import overlap_match
from brepmatch.methods import METHODS, match


def test_overlap_matches_the_shrunk_faces_of_a_filleted_box():
    a = from_shape(parts.box(30.0, 20.0, 10.0))
    shape, _ = ops.fillet(a.shape, [parts.edge_at(a.shape, 15.0, 0.0, 10.0)], 2.0)
    b = from_shape(shape)
    ex = exact_match(a, b)
    m = overlap_match(a, b)
    assert len(ex.faces) == 2 and len(m.faces) == 6  # the 4 faces next to the fillet by overlap
    for x in m.faces:
        fa, fb = a.features.face[x.original], b.features.face[x.updated]
        assert np.allclose(fa[FACE["surface"]], fb[FACE["surface"]])
        assert np.allclose(np.abs(fa[FACE["axis"]]), np.abs(fb[FACE["axis"]]))
    assert {x.source for x in m.faces} == {"exact", "overlap"}
    assert all(0.8 <= x.score <= 1.0 for x in m.faces)
    m.check_one_to_one()


def test_adjacency_matches_a_moved_end_face_and_its_edges():
    a = from_shape(ops.box((0, 0, 0), (30, 20, 10)))
    b = from_shape(ops.box((0, 0, 0), (36, 20, 10)))
    m = adjacency_match(a, b)
    assert {k: len(m.of(k)) for k in ("faces", "edges", "vertices")} == {"faces": 6, "edges": 12, "vertices": 8}
    end_a = int(np.argmax(a.features.face[:, FACE["centroid"]][:, 0]))  # the x=30 face
    adj = [x for x in m.faces if x.source == "adjacency"]
    assert len(adj) == 1 and adj[0].original == end_a
    assert np.isclose(b.features.face[adj[0].updated, FACE["centroid"]][0], 36.0)
    # its four edges follow it; the far end stays exact
    moved_edges = [x for x in m.edges if x.source == "adjacency"]
    assert len(moved_edges) == 4
    for x in moved_edges:
        assert np.isclose(b.features.edge[x.updated, EDGE["centroid"]][0], 36.0)


def test_methods_are_pluggable_and_respect_seeds():
    old, new = (load(p) for p in __import__("brepmatch").example_pair())
    for name in ("exact", "overlap", "adjacency"):
        assert name in METHODS
        r = match(old, new, name)
        r.check_one_to_one()
        seeds = __import__("brepmatch").Matches(faces=[__import__("brepmatch").Match(0, 11, 1.0, "seed")])
        s = match(old, new, name, seeds=seeds)
        assert any(m.original == 0 and m.updated == 11 and m.source == "seed" for m in s.faces)
        s.check_one_to_one()


def test_seed_subsets_for_the_ablations_are_fixed_fractions():
    from brepmatch.evaluation.ablations import EVALUATED_THRESHOLDED
    from brepmatch.matching.result import Match, Matches
    from brepmatch.matching.seeds import seed_subset

    base = Matches(faces=[Match(i, i + 1) for i in range(20)], edges=[Match(i, i) for i in range(7)])
    half = seed_subset(base, 0.3)
    assert len(half.faces) == 6 and len(half.edges) == 2 and half.vertices == []
    assert set(half.faces) <= set(base.faces) and seed_subset(base, 0.3).faces == half.faces
    assert seed_subset(base, 0.0).faces == [] and seed_subset(base, 1.0).faces == base.faces
    assert {
        "model",
        "clr",
        "model-single",
        "model-nocond",
        "model-seed30",
        "model-seed0",
        "model-nomargin",
    } <= EVALUATED_THRESHOLDED


def test_user_methods_are_the_real_ones_and_ablations_are_for_evaluate(capsys):
    from brepmatch.cli.main import main
    from brepmatch.evaluation.ablations import ABLATIONS, EVALUATED
    from brepmatch.vocabulary import METHOD_NAMES

    assert tuple(METHODS) == METHOD_NAMES
    assert set(EVALUATED) == set(METHODS) | set(ABLATIONS) and not set(ABLATIONS) & set(METHODS)
    old, new = __import__("brepmatch").example_pair()
    assert main(["match", str(old), str(new), "--method", "model-adjacency"]) == 2
    assert "unknown method 'model-adjacency'" in capsys.readouterr().err


def test_the_model_seeded_by_overlap_keeps_every_overlap_match_of_a_filleted_box():
    """``model-overlap`` fixes overlap matching's matches as seeds: the four faces that only
    overlap finds (they shrank next to the fillet) stay matched as overlap matched them."""
    from brepmatch.evaluation.ablations import EVALUATED

    a = from_shape(parts.box(30.0, 20.0, 10.0))
    shape, _ = ops.fillet(a.shape, [parts.edge_at(a.shape, 15.0, 0.0, 10.0)], 2.0)
    b = from_shape(shape)
    ov = overlap_match(a, b)
    got = match(a, b, "model", threshold=0.7, matcher=EVALUATED["model-overlap"], align=False)
    # the same pairs, and found as seeds (the model alone finds them too, as "model")
    assert {(m.original, m.updated, m.source) for m in ov.faces} <= {
        (m.original, m.updated, m.source) for m in got.faces
    }
    assert {m.source for m in got.faces} == {"exact", "overlap"}
    got.check_one_to_one()


def _block_cut(x0, x1, y0, y1, depth):
    """A 40 x 30 x 10 block and the same with the box [x0, x1] x [y0, y1] x [10 - depth, 11] cut away."""
    a = from_shape(ops.box((0, 0, 0), (40, 30, 10)))
    cut, _ = ops.cut(a.shape, ops.box((x0, y0, 10 - depth), (x1 - x0, y1 - y0, depth + 1)))
    return a, from_shape(cut)


def test_unique_overlaps_skip_a_face_split_in_two_but_keep_one_that_shrank():
    from brepmatch.matching.overlap import unique_face_overlaps

    top = lambda p: {i for i in range(p.graph.n_faces) if np.isclose(p.features.face[i, FACE["centroid"]][2], 10)}  # noqa: E731
    a, notched = _block_cut(10, 20, -1, 10, 4)  # a notch out of the front top edge: the top shrinks
    got = unique_face_overlaps(a, notched)
    (t,) = top(a)
    assert any(m.original == t and m.updated in top(notched) and m.source == "overlap" for m in got.faces)
    a, slotted = _block_cut(10, 16, -1, 31, 4)  # a slot across: the top is split in two pieces
    assert len(top(slotted)) == 2
    assert not any(m.original == t for m in unique_face_overlaps(a, slotted).faces)
    assert any(m.original == t for m in overlap_match(a, slotted).faces)  # plain overlap takes one
