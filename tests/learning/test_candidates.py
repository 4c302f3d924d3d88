import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from brepmatch.learning.candidates import candidates, shifted_candidates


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
    idx = torch.arange(n * cols)
    pos_a = torch.stack(
        [(idx // n).double() * 5.0, torch.zeros_like(idx, dtype=torch.float64), (idx % n).double() * pitch], dim=1
    ).float()
    shift = torch.tensor([lateral, 0.0, steps * pitch + 0.3 * pitch])
    perm = torch.randperm(n * cols, generator=torch.Generator().manual_seed(seed))  # updated numbering
    pos_b = (pos_a + shift)[perm]
    truth = {(int(perm[j]), j) for j in range(n * cols)}
    same = torch.zeros(n * cols, 8)  # identical features: embeddings cannot tell them apart
    static = {tuple(p) for p in candidates(pos_a, pos_b, same, same, k_space=2, k_embed=0).tolist()}
    assert len(truth - static) > 0
    all_b = torch.ones(n * cols, dtype=torch.bool)
    got = shifted_candidates(
        pos_a, pos_b, torch.zeros(n * cols, 3), shift.expand(n * cols, 3), ~all_b, all_b, all_b, all_b, k=1
    )
    assert {tuple(p) for p in got.tolist()} == truth


def test_shifted_candidates_only_pair_with_free_entities():
    pos = torch.tensor([[0.0, 0, 0], [1.0, 0, 0], [2.0, 0, 0]])
    none = torch.zeros(3, dtype=torch.bool)
    one = torch.tensor([False, True, False])
    free = torch.tensor([True, False, True])
    got = shifted_candidates(pos, pos, torch.zeros(3, 3), torch.zeros(3, 3), none, one, free, one, k=3)
    assert sorted(got.tolist()) == [[0, 1], [2, 1]]  # updated 1 asks; original 1 is taken
    got = shifted_candidates(pos, pos, torch.zeros(3, 3), torch.zeros(3, 3), one, none, one, free, k=3)
    assert sorted(got.tolist()) == [[1, 0], [1, 2]]


@settings(max_examples=30, deadline=None)
@given(na=st.integers(1, 30), nb=st.integers(1, 30), seed=st.integers(0, 1000))
def test_candidates_are_the_sorted_union_of_nearest_and_most_similar(na, nb, seed):
    g = torch.Generator().manual_seed(seed)
    pos_a, pos_b = torch.rand(na, 3, generator=g), torch.rand(nb, 3, generator=g)
    emb_a, emb_b = torch.randn(na, 8, generator=g), torch.randn(nb, 8, generator=g)
    got = candidates(pos_a, pos_b, emb_a, emb_b, k_space=3, k_embed=2)
    near = torch.cdist(pos_b, pos_a).topk(min(3, na), dim=1, largest=False).indices
    sim = torch.nn.functional.normalize(emb_b, dim=1) @ torch.nn.functional.normalize(emb_a, dim=1).T
    top = sim.topk(min(2, na), dim=1).indices
    want = {(int(a), j) for j in range(nb) for a in near[j]} | {(int(a), j) for j in range(nb) for a in top[j]}
    assert got.tolist() == sorted(map(list, want))
