import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from brepmatch.inference import candidates as cand_mod
from brepmatch.inference.candidates import candidates, shifted_candidates


@settings(max_examples=40, deadline=None)
@given(
    pitch=st.floats(0.2, 2.0),
    steps=st.integers(3, 12),
    cols=st.integers(1, 4),
    lateral=st.floats(-0.3, 0.3),
    seed=st.integers(0, 1000),
)
def test_shifted_candidates_find_a_stack_that_moved_past_its_spacing(pitch, steps, cols, lateral, seed):
    """A stack of identical features moved by several spacings: the static nearest candidates
    miss the true partners; the shift-predicted ones put each first."""
    n = 24
    idx = np.arange(n * cols)
    pos_a = np.stack([(idx // n) * 5.0, np.zeros(n * cols), (idx % n) * pitch], axis=1).astype(np.float32)
    shift = np.array([lateral, 0.0, steps * pitch + 0.3 * pitch], dtype=np.float32)
    perm = np.random.default_rng(seed).permutation(n * cols)  # updated numbering
    pos_b = (pos_a + shift)[perm]
    truth = {(int(perm[j]), j) for j in range(n * cols)}
    same = np.zeros((n * cols, 8), np.float32)  # identical features: embeddings cannot tell them apart
    static = {tuple(p) for p in candidates(pos_a, pos_b, same, same, k_space=2, k_embed=0).tolist()}
    assert len(truth - static) > 0
    all_b = np.ones(n * cols, dtype=bool)
    zero = np.zeros((n * cols, 3), np.float32)
    got = shifted_candidates(
        pos_a, pos_b, zero, np.broadcast_to(shift, (n * cols, 3)), ~all_b, all_b, all_b, all_b, k=1
    )
    assert {tuple(p) for p in got.tolist()} == truth


def test_shifted_candidates_only_pair_with_free_entities():
    pos = np.array([[0.0, 0, 0], [1.0, 0, 0], [2.0, 0, 0]], np.float32)
    none = np.zeros(3, dtype=bool)
    one = np.array([False, True, False])
    free = np.array([True, False, True])
    zero = np.zeros((3, 3), np.float32)
    got = shifted_candidates(pos, pos, zero, zero, none, one, free, one, k=3)
    assert sorted(got.tolist()) == [[0, 1], [2, 1]]  # updated 1 asks; original 1 is taken
    got = shifted_candidates(pos, pos, zero, zero, one, none, one, free, k=3)
    assert sorted(got.tolist()) == [[1, 0], [1, 2]]


@settings(max_examples=30, deadline=None)
@given(na=st.integers(1, 30), nb=st.integers(1, 30), seed=st.integers(0, 1000), chunk=st.sampled_from([1, 7, 2048]))
def test_candidates_are_the_sorted_union_of_nearest_and_most_similar(na, nb, seed, chunk):
    rng = np.random.default_rng(seed)
    pos_a, pos_b = rng.random((na, 3)).astype(np.float32), rng.random((nb, 3)).astype(np.float32)
    emb_a, emb_b = rng.standard_normal((na, 8)).astype(np.float32), rng.standard_normal((nb, 8)).astype(np.float32)
    old, cand_mod.CHUNK = cand_mod.CHUNK, chunk  # distance rows in blocks of any size give the same
    try:
        got = candidates(pos_a, pos_b, emb_a, emb_b, k_space=3, k_embed=2)
    finally:
        cand_mod.CHUNK = old
    dist = np.linalg.norm(pos_b[:, None, :].astype(np.float64) - pos_a[None, :, :], axis=2)
    near = np.argsort(dist, axis=1)[:, : min(3, na)]
    unit = lambda e: e / np.linalg.norm(e, axis=1, keepdims=True)  # noqa: E731
    top = np.argsort(-(unit(emb_b) @ unit(emb_a).T), axis=1)[:, : min(2, na)]
    want = {(int(a), j) for j in range(nb) for a in near[j]} | {(int(a), j) for j in range(nb) for a in top[j]}
    assert got.tolist() == sorted(map(list, want))
    assert got.dtype == np.int64


def test_no_candidates_without_entities():
    z = np.zeros((0, 3), np.float32)
    assert candidates(
        z, np.ones((2, 3), np.float32), np.zeros((0, 4), np.float32), np.ones((2, 4), np.float32)
    ).shape == (0, 2)


@settings(max_examples=30, deadline=None)
@given(na=st.integers(1, 30), nb=st.integers(1, 30), seed=st.integers(0, 1000))
def test_candidates_from_both_sides_add_each_originals_nearest_updated(na, nb, seed):
    rng = np.random.default_rng(seed)
    pos_a, pos_b = rng.random((na, 3)).astype(np.float32), rng.random((nb, 3)).astype(np.float32)
    emb_a, emb_b = rng.standard_normal((na, 8)).astype(np.float32), rng.standard_normal((nb, 8)).astype(np.float32)
    one = candidates(pos_a, pos_b, emb_a, emb_b, k_space=3, k_embed=2)
    both = candidates(pos_a, pos_b, emb_a, emb_b, k_space=3, k_embed=2, both_sides=True)
    dist = np.linalg.norm(pos_a[:, None, :].astype(np.float64) - pos_b[None, :, :], axis=2)
    near = np.argsort(dist, axis=1)[:, : min(3, nb)]
    want = {tuple(p) for p in one.tolist()} | {(i, int(j)) for i in range(na) for j in near[i]}
    assert both.tolist() == sorted(map(list, want))
