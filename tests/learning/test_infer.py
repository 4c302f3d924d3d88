import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from brepmatch.learning.infer import _eligible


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
    g = torch.Generator().manual_seed(seed)
    key = torch.unique(torch.randint(0, na * nb, (m,), generator=g))
    c = torch.stack([key // nb, key % nb], dim=1)
    p = torch.rand(c.shape[0], generator=g)
    if coarse:  # ties and scores right at the edges
        p = (p * 10).round() / 10
    full = _eligible(p, c, na, nb, threshold, margin, mutual)
    live = p >= threshold - margin
    part = _eligible(p[live], c[live], na, nb, threshold, margin, mutual)
    assert torch.equal(full[live], part) and not full[~live].any()
