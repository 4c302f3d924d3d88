"""The array operations the network needs, in NumPy: linear maps, activations, layer norm,
a 3 × 3 convolution, and reductions of rows into groups (scatter sum / mean / max and a
softmax within groups), each the function of the PyTorch call named in its docstring.

Arrays are float32 as the weights are; index arrays are int64. Group reductions add in row
order (``ufunc.at``), as PyTorch's CPU ``scatter_add_`` does.
"""

from __future__ import annotations

import numpy as np


def linear(x: np.ndarray, weight: np.ndarray, bias: np.ndarray | None = None) -> np.ndarray:
    """``torch.nn.functional.linear``: x Wᵀ + b; x (n, i), weight (o, i)."""
    out = x @ weight.T
    return out if bias is None else out + bias


def sigmoid(x: np.ndarray) -> np.ndarray:
    """The logistic function, without overflow for large |x|."""
    return (0.5 * (np.tanh(0.5 * x) + 1.0)).astype(x.dtype, copy=False)


def silu(x: np.ndarray) -> np.ndarray:
    """``torch.nn.SiLU``: x · sigmoid(x)."""
    return x * sigmoid(x)


def leaky_relu(x: np.ndarray, slope: float) -> np.ndarray:
    return np.where(x >= 0, x, x * np.float32(slope))


def layer_norm(x: np.ndarray, weight: np.ndarray, bias: np.ndarray, eps: float = 1e-5) -> np.ndarray:
    """``torch.nn.LayerNorm`` over the last axis (biased variance)."""
    mean = x.mean(axis=-1, keepdims=True)
    centred = x - mean
    var = (centred * centred).mean(axis=-1, keepdims=True)
    return centred / np.sqrt(var + np.float32(eps)) * weight + bias


def conv3x3(x: np.ndarray, weight: np.ndarray, bias: np.ndarray, stride: int = 1) -> np.ndarray:
    """``torch.nn.Conv2d(c_in, c_out, 3, padding=1, stride=stride)``: x (n, c_in, h, w),
    weight (c_out, c_in, 3, 3); returns (n, c_out, h', w')."""
    n, c, h, w = x.shape
    padded = np.zeros((n, c, h + 2, w + 2), dtype=x.dtype)
    padded[:, :, 1:-1, 1:-1] = x
    win = np.lib.stride_tricks.sliding_window_view(padded, (3, 3), axis=(2, 3))[:, :, ::stride, ::stride]
    # win: (n, c_in, h', w', 3, 3) -> (n, h', w', c_in·9) against weight (c_out, c_in·9)
    cols = win.transpose(0, 2, 3, 1, 4, 5).reshape(n, win.shape[2], win.shape[3], c * 9)
    out = cols @ weight.reshape(weight.shape[0], -1).T + bias
    return out.transpose(0, 3, 1, 2)


def _flat(index: np.ndarray, width: int, n: int) -> np.ndarray:
    """Flat positions (m·width,) of the elements of rows ``index`` in an (n, width) array."""
    dt = np.int32 if n * width < 2**31 else np.int64
    rows: np.ndarray = index.astype(dt)[:, None] * width
    cols: np.ndarray = np.arange(width, dtype=dt)
    return (rows + cols).reshape(-1).astype(dt, copy=False)


def scatter_sum(src: np.ndarray, index: np.ndarray, n: int) -> np.ndarray:
    """Rows of ``src`` (m, …) summed into ``n`` rows by ``index`` (m,); empty rows 0."""
    out = np.zeros((n,) + src.shape[1:], dtype=src.dtype)
    if src.ndim == 1 or src.shape[0] == 0:
        np.add.at(out, index, src)
        return out
    width = int(np.prod(src.shape[1:]))
    flat_out, flat_src = out.reshape(n, width), np.ascontiguousarray(src).reshape(src.shape[0], width)
    if src.dtype == np.float32 and flat_out.shape[1] % 2 == 0:
        # two float32 columns as one complex64: complex addition adds both, with half the work
        flat_out, flat_src = flat_out.view(np.complex64), flat_src.view(np.complex64)
    width = flat_out.shape[1]
    np.add.at(flat_out.reshape(-1), _flat(index, width, n), flat_src.reshape(-1))
    return out


def scatter_mean(src: np.ndarray, index: np.ndarray, n: int) -> np.ndarray:
    """Means of the rows of ``src`` per ``index`` group; empty rows 0."""
    count = np.maximum(np.bincount(index, minlength=n)[:n], 1).astype(src.dtype)
    out = scatter_sum(src, index, n)
    return out / count.reshape((-1,) + (1,) * (src.ndim - 1))


def scatter_max(src: np.ndarray, index: np.ndarray, n: int) -> np.ndarray:
    """Maxima of the rows of ``src`` per ``index`` group; empty rows 0."""
    out = np.full((n,) + src.shape[1:], -np.inf, dtype=src.dtype)
    if src.ndim == 1:
        np.maximum.at(out, index, src)
    else:
        width = int(np.prod(src.shape[1:]))
        np.maximum.at(out.reshape(-1), _flat(index, width, n), np.ascontiguousarray(src).reshape(-1))
    out[np.isneginf(out)] = 0.0
    return out


def group_softmax(src: np.ndarray, index: np.ndarray, n: int) -> np.ndarray:
    """Softmax of the rows of ``src`` within each group of equal ``index`` (PyTorch
    Geometric's ``softmax``, 1e-16 added to each group's sum)."""
    top = scatter_max(src, index, n)
    out = np.exp(src - top[index])
    total = scatter_sum(out, index, n) + np.float32(1e-16)
    return out / total[index]
