import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from brepmatch.inference.search import eligible, runner_up


@settings(max_examples=60, deadline=None)
@given(
    na=st.integers(1, 12),
    nb=st.integers(1, 12),
    m=st.integers(1, 80),
    seed=st.integers(0, 10_000),
    threshold=st.sampled_from([0.3, 0.5, 0.7, 0.9]),
    margin=st.sampled_from([0.0, 0.1, 0.2, 0.5]),
    mutual=st.booleans(),
    coarse=st.booleans(),
)
def test_dropping_candidates_below_threshold_minus_margin_keeps_the_same_eligible_pairs(
    na, nb, m, seed, threshold, margin, mutual, coarse
):
    rng = np.random.default_rng(seed)
    key = np.unique(rng.integers(0, na * nb, m))
    c = np.stack([key // nb, key % nb], axis=1)
    p = rng.random(c.shape[0]).astype(np.float32)
    if coarse:  # ties and scores right at the edges
        p = ((p * 10).round() / 10).astype(np.float32)
    full = eligible(p, c, na, nb, threshold, margin, mutual)
    live = p >= threshold - margin
    part = eligible(p[live], c[live], na, nb, threshold, margin, mutual)
    assert np.array_equal(full[live], part) and not full[~live].any()


def test_runner_up_scores():
    p = np.array([0.9, 0.5, 0.8, 0.8, 0.3], np.float32)
    idx = np.array([0, 0, 1, 1, 2])
    assert np.allclose(runner_up(p, idx, 3), [0.5, 0.9, 0.8, 0.8, 0.0])


# --- the search on a real pair, with a small random model -------------------------------------

import pytest  # noqa: E402
from models import KINDS, small_model, variation_pair  # noqa: E402

from brepmatch.features.layout import FACE  # noqa: E402
from brepmatch.inference import conditioner  # noqa: E402
from brepmatch.inference.network import Network  # noqa: E402
from brepmatch.inference.search import model_match  # noqa: E402
from brepmatch.kernel import ops  # noqa: E402
from brepmatch.learning.weights import as_network  # noqa: E402
from brepmatch.loading.part import from_shape  # noqa: E402
from brepmatch.matching.exact import exact_match  # noqa: E402
from brepmatch.matching.result import Match, Matches  # noqa: E402


@pytest.fixture(scope="module")
def pair():
    src, up, _, _ = variation_pair()
    return src, up, as_network(small_model()), exact_match(src, up)


def test_inference_keeps_seeds_and_is_one_to_one(pair):
    src, up, net, base = pair
    seed = Match(0, up.counts()["faces"] - 1, 1.0, "seed")
    faces = [x for x in base.faces if x.original != seed.original and x.updated != seed.updated] + [seed]
    seeded = type(base)(faces, list(base.edges), list(base.vertices))
    r = model_match(net, src, up, seeded, threshold=0.05)
    r.check_one_to_one()
    assert seed in r.faces
    assert all(x.source == "model" for x in r.faces if x not in seeded.faces)
    only = model_match(net, src, up, seeded, threshold=1.0)
    assert {k: len(only.of(k)) for k in KINDS} == {k: len(seeded.of(k)) for k in KINDS}
    model_match(net, src, up, seeded, threshold=0.05, iterate=False).check_one_to_one()


def test_batched_rounds_stay_one_to_one_and_above_threshold(pair):
    src, up, net, base = pair
    for batch in (1, None):
        r = model_match(net, src, up, base, threshold=0.3, batch=batch)
        r.check_one_to_one()
        assert all(x.score >= 0.3 for k in KINDS for x in r.of(k))


def test_margin_leaves_ambiguous_pairs_unmatched(pair):
    src, up, net, base = pair
    loose = model_match(net, src, up, base, threshold=0.05, margin=0.0)
    assert sum(len(loose.of(k)) for k in KINDS) > sum(len(base.of(k)) for k in KINDS)
    # no pair can beat all its rivals by a full 1.0: only the seeds remain
    strict = model_match(net, src, up, base, threshold=0.05, margin=1.0)
    assert {k: len(strict.of(k)) for k in KINDS} == {k: len(base.of(k)) for k in KINDS}


def test_rescoring_only_changed_candidates_gives_the_full_rescoring_result(pair, monkeypatch):
    class FullState(conditioner.ConditionState):
        """Recomputes every layer and reports every node changed."""

        def add(self, matches):
            super().add(matches)
            full = conditioner.Encoding(self.enc.ha, self.enc.hb, self.enc.off, np.stack([self.src, self.dst]), self.et)
            self.xs = conditioner.ConditionState(self.cond, full, {}).xs
            return np.ones(self.xs[0].shape[0], dtype=bool)

    src, up, net, base = pair
    fast = model_match(net, src, up, base, threshold=0.2, batch=2, margin=0.0, lazy=0.0)
    monkeypatch.setattr(Network, "condition_state", lambda self, enc, mt: FullState(self.conditioner, enc, mt))
    full = model_match(net, src, up, base, threshold=0.2, batch=2, margin=0.0, lazy=0.0)
    assert len(fast.faces) + len(fast.edges) > len(base.faces) + len(base.edges) + 4  # several rounds ran
    for k in KINDS:
        assert [(x.original, x.updated) for x in fast.of(k)] == [(x.original, x.updated) for x in full.of(k)]
        assert np.allclose([x.score for x in fast.of(k)], [x.score for x in full.of(k)], atol=1e-5)


def test_hiding_the_matches_scores_with_the_unconditioned_gat(pair, monkeypatch):
    """``condition=False`` still runs the conditioner, on no matches, and never again."""
    src, up, net, base = pair
    calls = []
    real = Network.condition_state
    monkeypatch.setattr(Network, "condition_state", lambda self, enc, mt: calls.append(mt) or real(self, enc, mt))
    model_match(net, src, up, base, threshold=0.2, condition=False).check_one_to_one()
    assert calls == [{}]


def test_verified_keeps_the_proposals_the_model_vouches_for_and_only_between_free_entities(pair):
    from brepmatch.inference.search import verified
    from brepmatch.matching.result import Matches

    src, up, net, base = pair
    got = model_match(net, src, up, base, threshold=0.9)
    free_a = sorted(set(range(src.counts()["faces"])) - {m.original for m in got.faces})
    free_b = sorted(set(range(up.counts()["faces"])) - {m.updated for m in got.faces})
    assert free_a and free_b
    taken = got.faces[0]
    proposals = Matches(
        [Match(a, b, 1.0, "adjacency") for a, b in zip(free_a, free_b)] + [Match(taken.original, free_b[0], 1.0, "x")],
        [],
        [],
    )
    everything = verified(net, src, up, got, proposals, 0.0)
    everything.check_one_to_one()
    added = [m for m in everything.faces if m not in got.faces]
    assert {(m.original, m.updated) for m in added} == set(zip(free_a, free_b))  # the taken one is refused
    assert all(m in everything.faces for m in got.faces)
    nothing = verified(net, src, up, got, proposals, 1.01)
    assert [(m.original, m.updated) for m in nothing.faces] == [(m.original, m.updated) for m in got.faces]


def test_closure_matches_the_sole_edge_between_matched_faces_and_only_with_closure_on(pair):
    """Seeded with a box's faces matched to a longer box's (and nothing the model may accept),
    the search closes all 12 edges, each between the partners of its faces."""
    net = pair[2]
    a = from_shape(ops.box((0, 0, 0), (30, 20, 10)))
    b = from_shape(ops.box((0, 0, 0), (45, 20, 10)))
    ca = a.features.face[:, FACE["centroid"]] * np.array([1.5, 1, 1])
    cb = b.features.face[:, FACE["centroid"]]
    faces = [Match(i, int(np.argmin(np.linalg.norm(cb - c, axis=1))), 1.0, "seed") for i, c in enumerate(ca)]
    r = model_match(net, a, b, Matches(faces, [], []), threshold=1.01, closure="rounds")
    r.check_one_to_one()
    assert len(r.edges) == 12 and {m.source for m in r.edges} == {"closure"}
    partner = {m.original: m.updated for m in r.faces}
    fa, fb = a.graph.edge_faces(), b.graph.edge_faces()
    for m in r.edges:
        assert sorted(partner[int(f)] for f in fa[m.original]) == sorted(fb[m.updated].tolist())
    assert model_match(net, a, b, Matches(faces, [], []), threshold=1.01).edges == []
    at_end = model_match(net, a, b, Matches(faces, [], []), threshold=1.01, closure="end")
    assert [(m.original, m.updated) for m in at_end.edges] == [(m.original, m.updated) for m in r.edges]


def test_closing_at_the_end_adds_only_closed_edges_to_the_search_result(pair):
    src, up, net, base = pair
    plain = model_match(net, src, up, base, threshold=0.3)
    end = model_match(net, src, up, base, threshold=0.3, closure="end")
    end.check_one_to_one()
    for k in ("faces", "vertices"):
        assert end.of(k) == plain.of(k)
    assert end.edges[: len(plain.edges)] == plain.edges
    assert {m.source for m in end.edges[len(plain.edges) :]} <= {"closure"}
