"""The NumPy network computes what the PyTorch modules training uses compute, stage by stage:
the reference is :mod:`brepmatch.learning.model` with the same weights."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st
from models import KINDS, small_model, variation_pair

from brepmatch.errors import BadInputError
from brepmatch.inference import ops
from brepmatch.inference.arrays import pair_arrays
from brepmatch.inference.conditioner import ConditionState, Gat, typed_gat
from brepmatch.inference.network import Network
from brepmatch.inference.scorer import same_kind_neighbours
from brepmatch.inference.weights import EDGE_TYPES, expected_shapes, read_weights
from brepmatch.learning import model as tm
from brepmatch.learning.ops import scatter, softmax
from brepmatch.learning.weights import as_network, save_model

ATOL = 2e-5


@pytest.fixture(scope="module")
def setup():
    src, up, t, p = variation_pair()
    m = small_model()
    return src, up, t, p, m, as_network(m), pair_arrays(src, up)


def _close(a: np.ndarray, b: torch.Tensor) -> bool:
    return a.shape == tuple(b.shape) and np.allclose(a, b.numpy(), atol=ATOL)


def test_inputs_are_the_training_tensors(setup):
    _, _, _, p, _, _, arr = setup
    for side_t, side_a in ((p.a, arr.a), (p.b, arr.b)):
        for t in side_t.x:
            assert np.array_equal(side_a.x[t], side_t.x[t].numpy())
        assert np.array_equal(side_a.grid, side_t.grid.numpy())
        assert np.array_equal(side_a.edge_vertices, side_t.edge_vertices.numpy())


def test_encoder_conditioner_and_scores_equal_pytorch(setup):
    _, _, t, p, m, net, arr = setup
    matches = {k: t.pairs(k)[::2].reshape(-1, 2).astype(np.int64) for k in KINDS}
    with torch.no_grad():
        enc = m.encode(p)
        za, zb = m.condition(enc, {k: torch.as_tensor(v) for k, v in matches.items()})
        sh = m.shifts(p, {k: torch.as_tensor(v) for k, v in matches.items()})
    e = net.encode(arr)
    for ty in e.ha:
        assert _close(e.ha[ty], enc[0][ty]) and _close(e.hb[ty], enc[1][ty])
    state = net.condition_state(e, matches)
    na, nb = state.outputs()
    for ty in na:
        assert _close(na[ty], za[ty]) and _close(nb[ty], zb[ty])
    nsh = net.shifts(arr, net.neighbours(arr), matches)
    rng = np.random.default_rng(0)
    for k in KINDS:
        i = rng.integers(0, arr.a.counts()[k], 40)
        j = rng.integers(0, arr.b.counts()[k], 40)
        with torch.no_grad():
            ti, tj = torch.as_tensor(i), torch.as_tensor(j)
            want = torch.sigmoid(m.score(k, za, zb, p, ti, tj, sh))
        got = net.probability(k, na, nb, arr, i, j, nsh, net.static(k, arr, i, j))
        assert _close(got, want)


def test_incremental_conditioning_equals_a_full_pass(setup):
    _, _, t, _, _, net, arr = setup
    enc = net.encode(arr)
    truth = {k: t.pairs(k).reshape(-1, 2).astype(np.int64) for k in KINDS}
    state = ConditionState(net.conditioner, enc, {k: v[: len(v) // 3] for k, v in truth.items()})
    for lo, hi in ((1, 2), (2, 3)):
        dirty = state.add({k: v[len(v) * lo // 3 : len(v) * hi // 3] for k, v in truth.items()})
        assert 0 < int(dirty.sum()) <= dirty.shape[0]
    za, zb = state.outputs()
    ra, rb = ConditionState(net.conditioner, enc, truth).outputs()
    for ty in za:
        assert np.allclose(za[ty], ra[ty], atol=1e-5) and np.allclose(zb[ty], rb[ty], atol=1e-5)
    assert not state.add({k: v[:0] for k, v in truth.items()}).any()


def test_same_kind_neighbours_equal_pytorch(setup):
    _, _, _, p, _, _, arr = setup
    for k in KINDS:
        assert np.array_equal(same_kind_neighbours(arr.a, k), tm.same_kind_neighbours(p.a, k).numpy())


def _random_graph(n: int, e: int, seed: int):
    rng = np.random.default_rng(seed)
    src, dst = rng.integers(0, n, e), rng.integers(0, n, e)
    keep = (dst != n - 1) & (src != dst)  # the last node has no incoming edge; no self loops
    return src[keep], dst[keep], rng.integers(0, len(EDGE_TYPES), int(keep.sum()))


def test_typed_gat_equals_pytorch_on_all_nodes_and_on_a_subset():
    from brepmatch.learning.ops import GATParameters

    torch.manual_seed(0)
    conv = GATParameters(16, 4, heads=4, edge_dim=len(EDGE_TYPES)).eval()
    torch.nn.init.normal_(conv.bias)
    params = {f"conditioner.convs.0.{k}": v.detach().numpy() for k, v in conv.state_dict().items()}
    gat = Gat.of(params, 0, heads=4)
    n = 40
    x = np.random.default_rng(1).standard_normal((n, 16)).astype(np.float32)
    src, dst, et = _random_graph(n, 150, 1)
    with torch.no_grad():
        ref = tm.typed_gat(conv, torch.as_tensor(x), *(torch.as_tensor(a) for a in (src, dst, et))).numpy()
    assert np.allclose(typed_gat(gat, x, src, dst, et), ref, atol=1e-5)
    nodes = np.zeros(n, dtype=bool)
    nodes[::3] = True
    nodes[n - 1] = True
    assert np.allclose(typed_gat(gat, x, src, dst, et, nodes), ref[nodes], atol=1e-5)


@settings(max_examples=40, deadline=None)
@given(n=st.integers(1, 30), rows=st.integers(0, 80), width=st.sampled_from([1, 2, 3, 8]), seed=st.integers(0, 10**6))
def test_group_reductions_equal_pytorch(n, rows, width, seed):
    rng = np.random.default_rng(seed)
    src = rng.standard_normal((rows, width)).astype(np.float32)
    index = rng.integers(0, n, rows)
    ts, ti = torch.as_tensor(src), torch.as_tensor(index)
    for name, fn in (("sum", ops.scatter_sum), ("mean", ops.scatter_mean), ("max", ops.scatter_max)):
        for x, tx in ((src, ts), (src[:, 0], ts[:, 0])):
            assert np.allclose(fn(np.ascontiguousarray(x), index, n), scatter(tx, ti, n, name).numpy(), atol=1e-6)
    assert np.allclose(ops.group_softmax(src, index, n), softmax(ts, ti, n).numpy(), atol=1e-6)


def test_layers_equal_pytorch():
    rng = np.random.default_rng(0)
    x = rng.standard_normal((5, 7, 6, 6)).astype(np.float32)
    for stride in (1, 2):
        conv = torch.nn.Conv2d(7, 3, 3, padding=1, stride=stride)
        w, b = conv.weight.detach().numpy(), conv.bias.detach().numpy()
        with torch.no_grad():
            assert np.allclose(ops.conv3x3(x, w, b, stride), conv(torch.as_tensor(x)).numpy(), atol=1e-5)
    v = (rng.standard_normal((9, 12)) * 30).astype(np.float32)
    norm = torch.nn.LayerNorm(12)
    torch.nn.init.normal_(norm.weight)
    with torch.no_grad():
        ref = norm(torch.as_tensor(v)).numpy()
        assert np.allclose(ops.silu(v), torch.nn.functional.silu(torch.as_tensor(v)).numpy(), atol=1e-5)
    assert np.allclose(ops.layer_norm(v, norm.weight.detach().numpy(), norm.bias.detach().numpy()), ref, atol=1e-5)
    with np.errstate(all="raise"):  # no overflow far out
        assert np.array_equal(ops.sigmoid(np.array([-200.0, 200.0], np.float32)), [0.0, 1.0])


def test_every_weight_of_a_model_file_is_read_and_checked(tmp_path):
    m = small_model()
    path = tmp_path / "m.safetensors"
    save_model(m, path)
    params, config, _ = read_weights(path, network="model")
    assert set(params) == set(expected_shapes(config)) == set(m.state_dict())
    assert all(np.array_equal(params[k], v.numpy()) for k, v in m.state_dict().items())
    with pytest.raises(BadInputError, match="not found"):
        Network.load(tmp_path / "none.safetensors")
    (tmp_path / "bad.safetensors").write_bytes(b"garbage")
    with pytest.raises(BadInputError, match="not a safetensors"):
        Network.load(tmp_path / "bad.safetensors")
    with pytest.raises(BadInputError, match="not 'clr'"):
        Network.load(path, network="clr")
    from safetensors.numpy import save_file

    cfg = {**m.config, "hidden": 16}
    save_file(
        params, str(tmp_path / "mis.safetensors"), metadata={"format": "brepmatch.model", "config": json.dumps(cfg)}
    )
    with pytest.raises(BadInputError, match="does not fit"):
        Network.load(tmp_path / "mis.safetensors")
    short = {k: v for k, v in params.items() if "scorer" not in k}
    save_file(
        short, str(tmp_path / "short.safetensors"), metadata={"format": "brepmatch.model", "config": json.dumps(config)}
    )
    with pytest.raises(BadInputError, match="does not fit"):
        Network.load(tmp_path / "short.safetensors")


def test_the_shipped_model_loads_without_pytorch():
    import subprocess
    import sys

    code = "import sys\nfrom brepmatch.inference.network import Network\nNetwork.load()\nprint('torch' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_pair_features_are_finite_for_a_negative_area(setup):
    """A face whose area integrates negative (seen after re-encodings) gives finite features,
    in NumPy and in PyTorch alike."""
    from dataclasses import replace

    from brepmatch.features import layout
    from brepmatch.inference.scorer import pair_features

    _, _, _, p, _, _, arr = setup
    col = layout.FACE["area"].start
    x = arr.a.x["faces"].copy()
    x[0, col] = -abs(x[0, col]) - 0.1
    a = replace(arr.a, x={**arr.a.x, "faces": x})
    i, j = np.zeros(3, dtype=np.int64), np.arange(3)
    got = pair_features("faces", a, arr.b, i, j)
    assert np.isfinite(got).all()
    pa = replace(p.a, x={**p.a.x, "faces": torch.as_tensor(x)})
    want = tm.pair_features("faces", pa, p.b, torch.as_tensor(i), torch.as_tensor(j))
    assert _close(got, want)
