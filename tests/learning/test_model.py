import numpy as np
import parts
import pytest
import torch
from models import KINDS, small_model, variation_pair

from brepmatch.errors import BadInputError
from brepmatch.inference.clr import clr_match
from brepmatch.learning.clr import contrastive_loss
from brepmatch.learning.inputs import PartTensors, input_dims, load_pair, pair_tensors, save_pair
from brepmatch.learning.model import MatchModel
from brepmatch.learning.train import CLR_CONFIG, DEFAULT_CONFIG, pair_loss, sample_prior
from brepmatch.learning.weights import as_network, load_model, save_model
from brepmatch.loading.part import from_shape
from brepmatch.matching.exact import exact_match
from brepmatch.matching.result import Match, Matches


@pytest.fixture(scope="module")
def pair():
    return variation_pair()


def test_shapes_and_cache_round_trip(pair, tmp_path):
    src, up, t, p = pair
    m = small_model()
    ha = m.encoder(p.a)
    for ty, n in p.a.counts().items():
        assert ha[ty].shape == (n, 32)
    enc = m.encode(p)
    za, zb = m.condition(enc, {k: torch.as_tensor(t.pairs(k)[:3]) for k in KINDS})
    assert zb["faces"].shape == (up.counts()["faces"], 32)
    i = torch.arange(3)
    assert m.score("faces", za, zb, p, i, i).shape == (3,)
    save_pair(p, tmp_path / "p.safetensors")
    q = load_pair(tmp_path / "p.safetensors")
    assert torch.equal(q.a.x["faces"], p.a.x["faces"]) and torch.equal(q.truth["edges"], p.truth["edges"])


def _permute_faces(p: PartTensors, perm: torch.Tensor) -> PartTensors:
    inv = torch.argsort(perm)  # new index of old face f is inv[f]
    x = dict(p.x)
    x["faces"] = p.x["faces"][perm]
    pos = dict(p.pos)
    pos["faces"] = p.pos["faces"][perm]
    code = dict(p.code)
    code["faces"] = p.code["faces"][perm]
    return PartTensors(
        x=x,
        grid=p.grid[perm],
        samples=p.samples,
        pos=pos,
        code=code,
        loop_face=inv[p.loop_face],
        coedge_loop=p.coedge_loop,
        coedge_edge=p.coedge_edge,
        edge_vertices=p.edge_vertices,
        face_adjacency=inv[p.face_adjacency],
    )


def test_renumbering_faces_renumbers_the_output(pair):
    _, _, _, p = pair
    m = small_model().eval()
    perm = torch.randperm(p.a.counts()["faces"], generator=torch.Generator().manual_seed(1))
    with torch.no_grad():
        h = m.encoder(p.a)
        hp = m.encoder(_permute_faces(p.a, perm))
    assert torch.allclose(hp["faces"], h["faces"][perm], atol=1e-5)
    assert torch.allclose(hp["edges"], h["edges"], atol=1e-5)


def test_training_steps_lower_the_loss(pair):
    _, _, _, p = pair
    m = small_model()
    opt = torch.optim.Adam(m.parameters(), lr=3e-3)
    prior = sample_prior(p.truth, p.a.counts(), p.b.counts(), np.random.default_rng(0), frac=0.5, wrong=False)
    before = float(pair_loss(m, p, prior, 2.0)[0].detach())
    for _ in range(15):
        loss, _ = pair_loss(m, p, prior, 2.0)
        opt.zero_grad()
        loss.backward()
        opt.step()
    after = float(pair_loss(m, p, prior, 2.0)[0].detach())
    assert after < 0.7 * before


def test_model_files(tmp_path):
    m = small_model()
    path = tmp_path / "m.safetensors"
    save_model(m, path, {"note": "test"})
    back, card = load_model(path, network="model")
    assert card == {"note": "test"}
    for a, b in zip(m.state_dict().values(), back.state_dict().values()):
        assert torch.equal(a.float(), b)
    with pytest.raises(BadInputError, match="not found"):
        load_model(tmp_path / "none.safetensors")
    (tmp_path / "bad.safetensors").write_bytes(b"garbage")
    with pytest.raises(BadInputError, match="not a safetensors"):
        load_model(tmp_path / "bad.safetensors")
    with pytest.raises(BadInputError, match="not 'clr'"):
        load_model(path, network="clr")
    other = MatchModel({**DEFAULT_CONFIG, "dims": input_dims(), "hidden": 16})
    save_model(other, tmp_path / "o.safetensors")
    import json

    from safetensors.torch import load_file, save_file

    st = load_file(str(tmp_path / "o.safetensors"))
    cfg = {**other.config, "hidden": 32}
    save_file(st, str(tmp_path / "mis.safetensors"), metadata={"format": "brepmatch.model", "config": json.dumps(cfg)})
    with pytest.raises(BadInputError, match="does not fit"):
        load_model(tmp_path / "mis.safetensors")


def test_clr_loss_and_matching(pair):
    src, up, _, p = pair
    m = MatchModel({**CLR_CONFIG, "dims": input_dims(), "hidden": 32})
    loss = contrastive_loss(m, p)
    assert loss is not None and torch.isfinite(loss)
    base = exact_match(src, up)
    r = clr_match(as_network(m), src, up, base, threshold=0.5)
    r.check_one_to_one()
    with torch.no_grad():  # the NumPy matcher scores by the PyTorch encoder's cosine similarity
        ha, hb = m.eval().encoder(p.a), m.encoder(p.b)
    for k in KINDS:
        assert all(x in r.of(k) for x in base.of(k))
        for x in r.of(k):
            if x.source == "clr":
                cos = torch.nn.functional.cosine_similarity(ha[k][x.original], hb[k][x.updated], dim=0)
                assert x.score >= 0.5 and abs(x.score - (1 + float(cos)) / 2) < 1e-5


def test_same_kind_neighbours_match_brute_force(pair):
    import itertools

    from brepmatch.learning.model import same_kind_neighbours

    _, _, _, p = pair
    ev = [set(v for v in row if v >= 0) for row in p.a.edge_vertices.tolist()]
    brute = {(a, b) for a, b in itertools.permutations(range(len(ev)), 2) if ev[a] & ev[b]}
    assert set(map(tuple, same_kind_neighbours(p.a, "edges").T.tolist())) == brute
    verts = {(a, b) for row in p.a.edge_vertices.tolist() for a, b in itertools.permutations(row, 2) if a != b}
    assert set(map(tuple, same_kind_neighbours(p.a, "vertices").T.tolist())) == verts


def test_shift_features_favour_the_partner_that_moved_with_its_neighbours():
    from brepmatch.kernel import ops
    from brepmatch.learning.model import neighbour_shifts, shift_features

    src = from_shape(parts.box_with_holes())
    moved = from_shape(ops.translate(src.shape, (3.0, 1.0, 0.0))[0])
    truth = Matches(**{k: [Match(i, i) for i in range(src.counts()[k])] for k in KINDS})
    p = pair_tensors(src, moved, truth)
    half = {k: p.truth[k][::2] for k in KINDS}
    sh = neighbour_shifts(p, half)
    for k in KINDS:
        t = p.truth[k][1::2]
        good = shift_features(k, p, sh, t[:, 0], t[:, 1])
        bad = shift_features(k, p, sh, t[:, 0], t[:, 1].roll(1))
        has = good[:, 0] > 0
        assert has.any()
        assert torch.all(good[has, 1] > 0.9) and torch.all(bad[has, 1] < good[has, 1])
    empty = neighbour_shifts(p, {})
    assert all(float(v[1].sum()) == 0 for v in empty.values())


def _random_graph(n: int, e: int, seed: int):
    from brepmatch.inference.weights import EDGE_TYPES

    g = torch.Generator().manual_seed(seed)
    src, dst = torch.randint(0, n, (e,), generator=g), torch.randint(0, n, (e,), generator=g)
    dst[:3] = src[:3]  # a few self loops, which GATConv drops and re-adds
    keep = dst != n - 1  # the last node has no incoming edge
    return src[keep], dst[keep], torch.randint(0, len(EDGE_TYPES), (int(keep.sum()),), generator=g)


def test_typed_gat_equals_gatconv():
    from torch_geometric.nn import GATConv

    from brepmatch.inference.weights import EDGE_TYPES
    from brepmatch.learning.model import typed_gat

    torch.manual_seed(0)
    conv = GATConv(16, 4, heads=4, edge_dim=len(EDGE_TYPES), add_self_loops=True, fill_value="mean").eval()
    torch.nn.init.normal_(conv.bias)
    n = 40
    x = torch.randn(n, 16)
    src, dst, et = _random_graph(n, 150, 1)
    with torch.no_grad():
        ref = conv(x, torch.stack([src, dst]), torch.nn.functional.one_hot(et, len(EDGE_TYPES)).float())
        keep = src != dst
        out = typed_gat(conv, x, src[keep], dst[keep], et[keep])
        assert torch.allclose(out, ref, atol=1e-5)
        # the project's own parameter module, loaded with GATConv's weights, computes the same
        from brepmatch.learning.ops import GATParameters

        own = GATParameters(16, 4, heads=4, edge_dim=len(EDGE_TYPES)).eval()
        own.load_state_dict(conv.state_dict())
        assert torch.equal(typed_gat(own, x, src[keep], dst[keep], et[keep]), out)


def test_factored_scorer_equals_the_mlp_on_concatenated_features(pair):
    from brepmatch.learning.model import neighbour_shifts, pair_features, shift_features

    _, _, t, p = pair
    m = small_model().eval()
    with torch.no_grad():
        enc = m.encode(p)
        za, zb = m.condition(enc, {})
        sh = neighbour_shifts(p, {k: torch.as_tensor(t.pairs(k)[::2]).reshape(-1, 2) for k in KINDS})
        for k in KINDS:
            i = torch.randint(0, p.a.counts()[k], (30,))
            j = torch.randint(0, p.b.counts()[k], (30,))
            x, y = za[k][i], zb[k][j]
            feats = torch.cat([pair_features(k, p.a, p.b, i, j), shift_features(k, p, sh, i, j)], dim=1)
            ref = m.scorer.mlps[k](torch.cat([x, y, (x - y).abs(), x * y, feats], dim=1)).squeeze(1)
            assert torch.allclose(m.score(k, za, zb, p, i, j, sh), ref, atol=1e-5)
