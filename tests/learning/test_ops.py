"""The model's graph operations equal PyTorch Geometric's, bit for bit (it is no longer
imported at run time; the tests keep it as the reference)."""

from __future__ import annotations

import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from brepmatch.learning.ops import GATParameters, scatter, softmax

pyg_utils = pytest.importorskip("torch_geometric.utils")


@settings(max_examples=40, deadline=None)
@given(n=st.integers(1, 30), rows=st.integers(0, 80), width=st.integers(1, 5), seed=st.integers(0, 10**6))
def test_scatter_and_softmax_equal_pytorch_geometric(n, rows, width, seed):
    g = torch.Generator().manual_seed(seed)
    src = torch.randn(rows, width, generator=g)
    index = torch.randint(0, n, (rows,), generator=g)
    for reduce in ("sum", "mean", "max"):
        for x in (src, src[:, 0]):
            want = pyg_utils.scatter(x, index, dim=0, dim_size=n, reduce=reduce)
            assert torch.equal(scatter(x, index, n, reduce), want)
    assert torch.equal(softmax(src, index, n), pyg_utils.softmax(src, index, num_nodes=n))


def test_gat_parameters_are_named_and_drawn_as_gatconv():
    from torch_geometric.nn import GATConv

    torch.manual_seed(3)
    ref = GATConv(64, 8, heads=8, edge_dim=11, add_self_loops=True, fill_value="mean")
    torch.manual_seed(3)
    own = GATParameters(64, 8, heads=8, edge_dim=11)
    a, b = ref.state_dict(), own.state_dict()
    assert a.keys() == b.keys()
    assert all(torch.equal(a[k], b[k]) for k in a)
    assert (own.negative_slope, own.dropout) == (ref.negative_slope, ref.dropout)
