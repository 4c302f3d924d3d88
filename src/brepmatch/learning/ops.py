"""The few graph operations the model needs, in plain PyTorch: scatter reductions, a softmax
over groups, and the parameters of a typed graph-attention layer.

They compute exactly what PyTorch Geometric's ``scatter``, ``softmax`` and ``GATConv`` compute
on the CPU (the same PyTorch calls in the same order: ``tests/learning/test_ops.py`` checks
equality bit for bit), without importing PyTorch Geometric, whose import alone took 2.1 s of
every ``match`` process (``benchmarks/speed.py``).
"""

from __future__ import annotations

import math

import torch
from torch import nn


def _broadcast(index: torch.Tensor, ref: torch.Tensor) -> torch.Tensor:
    return index.view((-1,) + (1,) * (ref.dim() - 1)).expand_as(ref)


def scatter(src: torch.Tensor, index: torch.Tensor, dim_size: int, reduce: str = "sum") -> torch.Tensor:
    """Reduce the rows of ``src`` into ``dim_size`` rows by ``index`` (dimension 0):
    ``sum``, ``mean`` (empty rows 0) or ``max`` (empty rows 0)."""
    size = (dim_size,) + tuple(src.shape[1:])
    if reduce == "sum":
        return src.new_zeros(size).scatter_add_(0, _broadcast(index, src), src)
    if reduce == "mean":
        count = src.new_zeros(dim_size).scatter_add_(0, index, src.new_ones(src.shape[0])).clamp(min=1)
        out = src.new_zeros(size).scatter_add_(0, _broadcast(index, src), src)
        return out / count.view((-1,) + (1,) * (out.dim() - 1)).expand_as(out)
    if reduce == "max":
        return src.new_zeros(size).scatter_reduce_(0, _broadcast(index, src), src, reduce="amax", include_self=False)
    raise ValueError(f"unknown reduction {reduce!r}")


def softmax(src: torch.Tensor, index: torch.Tensor, num_nodes: int) -> torch.Tensor:
    """Softmax of the rows of ``src`` within each group of equal ``index``."""
    src_max = scatter(src.detach(), index, num_nodes, "max")
    out = (src - src_max.index_select(0, index)).exp()
    out_sum = scatter(out, index, num_nodes, "sum") + 1e-16
    return out / out_sum.index_select(0, index)


def _glorot(t: torch.Tensor) -> None:
    bound = math.sqrt(6.0 / (t.size(-2) + t.size(-1)))
    with torch.no_grad():
        t.uniform_(-bound, bound)


class _Linear(nn.Module):
    """A bias-free linear map whose weight is left for the caller to draw (``nn.Linear``
    draws its own at construction, which would shift every later random draw)."""

    def __init__(self, in_features: int, out_features: int) -> None:
        super().__init__()
        self.weight = nn.Parameter(torch.empty(out_features, in_features))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return nn.functional.linear(x, self.weight)


class GATParameters(nn.Module):
    """The parameters of a multi-head graph-attention layer with typed edges, named as
    PyTorch Geometric's ``GATConv(in, out, heads, edge_dim=types)`` names them (``lin``,
    ``att_src``, ``att_dst``, ``lin_edge``, ``att_edge``, ``bias``), so weight files load
    either way, and initialised by the same random draws in the same order. The layer's
    computation is :func:`brepmatch.learning.model.typed_gat`."""

    def __init__(self, in_channels: int, out_channels: int, heads: int, edge_dim: int) -> None:
        super().__init__()
        self.in_channels, self.out_channels, self.heads = in_channels, out_channels, heads
        self.negative_slope, self.dropout = 0.2, 0.0
        self.lin = _Linear(in_channels, heads * out_channels)
        _glorot(self.lin.weight)  # GATConv's Linear draws once when built, once when reset
        self.att_src = nn.Parameter(torch.empty(1, heads, out_channels))
        self.att_dst = nn.Parameter(torch.empty(1, heads, out_channels))
        self.lin_edge = _Linear(edge_dim, heads * out_channels)
        _glorot(self.lin_edge.weight)
        self.att_edge = nn.Parameter(torch.empty(1, heads, out_channels))
        self.bias = nn.Parameter(torch.empty(heads * out_channels))
        self.reset_parameters()

    def reset_parameters(self) -> None:
        for t in (self.lin.weight, self.lin_edge.weight, self.att_src, self.att_dst, self.att_edge):
            _glorot(t)
        with torch.no_grad():
            self.bias.zero_()
