"""``brepmatch train`` end to end on a tiny procedural dataset: cache, seeded priors, resume, fine-tune."""

import csv
import json

import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st
from safetensors.torch import load_file

from brepmatch.cli.main import main
from brepmatch.learning.inputs import cache_is_current, load_pair
from brepmatch.learning.train import sample_prior

KINDS = ("faces", "edges", "vertices")
SMALL = '{"hidden": 16, "gat_layers": 1, "heads": 2, "face_layers": 1}'


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    out = tmp_path_factory.mktemp("train") / "ds"
    assert (
        main(
            [
                "generate",
                "--procedural",
                "10",
                "--out",
                str(out),
                "--variations",
                "1-1",
                "--seed",
                "3",
                "--workers",
                "2",
                "--quiet",
            ]
        )
        == 0
    )
    return out


def _train(dataset, out, *extra):
    return main(["train", str(dataset), "--out", str(out), "--max-pairs", "3", "--workers", "1", "--quiet", *extra])


def test_cache_holds_the_seeds_of_inference_and_old_caches_are_rebuilt(dataset, tmp_path):
    from brepmatch.learning.inputs import save_pair
    from brepmatch.learning.train import build_cache
    from brepmatch.loading.part import load
    from brepmatch.matching.seeds import model_seeds

    ids = json.loads((dataset / "splits.json").read_text())["train"][:2]
    files = build_cache(dataset, ids, workers=1, progress=False)
    assert [f.stem for f in files] == ids and all(cache_is_current(f) for f in files)
    p = load_pair(files[0])
    d = dataset / "pairs" / ids[0]
    a, b = load(d / "original.step", isolate=False), load(d / "updated.step", isolate=False)
    seeds = model_seeds(a, b)
    for k in KINDS:
        assert np.array_equal(p.seeds[k].numpy().reshape(-1, 2), seeds.pairs(k).reshape(-1, 2))
    # a cache file of the previous version (no seeds) is rebuilt, not trusted
    p.seeds = {}
    from safetensors.torch import save_file

    save_pair(p, files[0])
    raw = load_file(str(files[0]))
    save_file(raw, str(files[0]), metadata={"format": "brepmatch.pair", "version": "1"})
    assert not cache_is_current(files[0])
    build_cache(dataset, ids, workers=1, progress=False)
    assert cache_is_current(files[0]) and load_pair(files[0]).seeds.keys() == set(KINDS)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10**6), st.floats(0.0, 1.0))
def test_seeded_priors_keep_every_seed_and_add_only_free_true_pairs(seed, frac):
    rng = np.random.default_rng(seed)
    n = 30
    truth, seeds = {}, {}
    for k in KINDS:
        perm = rng.permutation(n)
        t = torch.tensor(np.stack([np.arange(n), perm], 1)[: rng.integers(0, n + 1)], dtype=torch.int64)
        s = t[rng.permutation(t.shape[0])[: rng.integers(0, t.shape[0] + 1)]]
        if s.shape[0] and rng.random() < 0.5:  # a wrong seed, as inference may have
            s = torch.cat([s, torch.tensor([[n, n]])])
        truth[k], seeds[k] = t, s
    counts = {k: n + 1 for k in KINDS}
    prior = sample_prior(truth, counts, counts, rng, frac=frac, wrong=False, seeds=seeds)
    for k in KINDS:
        p, s, t = prior[k], seeds[k], truth[k]
        assert torch.equal(p[: s.shape[0]], s)
        assert len(set(p[:, 0].tolist())) == p.shape[0] == len(set(p[:, 1].tolist()))  # one-to-one
        added = p[s.shape[0] :]
        true = set(map(tuple, t.tolist()))
        assert all(tuple(r) in true for r in added.tolist())
        free = [r for r in t.tolist() if r[0] not in set(s[:, 0].tolist()) and r[1] not in set(s[:, 1].tolist())]
        assert added.shape[0] == int(round(frac * len(free)))


def test_train_resumes_and_fine_tunes_from_a_model(dataset, tmp_path):
    out = tmp_path / "m.safetensors"
    cfg = json.loads(SMALL) | {"seed_priors": 0.5}
    assert _train(dataset, out, "--epochs", "1", "--config", json.dumps(cfg)) == 0
    log = tmp_path / "m.training" / "log.csv"
    assert len(list(csv.DictReader(log.open()))) == 1
    assert _train(dataset, out, "--epochs", "2", "--config", json.dumps(cfg)) == 0  # resumes at epoch 2
    rows = list(csv.DictReader(log.open()))
    assert [r["epoch"] for r in rows] == ["1", "2"]
    # fine-tuning at learning rate 0 leaves the starting weights as they are
    tuned = tmp_path / "t.safetensors"
    assert _train(dataset, tuned, "--epochs", "1", "--init", str(out), "--config", json.dumps(cfg | {"lr": 0.0})) == 0
    a, b = load_file(str(out)), load_file(str(tuned))
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)
    assert json.loads(tuned.with_suffix(".json").read_text())["card"]["init"] == str(out)
    assert [r["epoch"] for r in csv.DictReader((tmp_path / "t.training" / "log.csv").open())] == ["0", "1"]
    # with a learning rate, they move
    moved = tmp_path / "v.safetensors"
    assert _train(dataset, moved, "--epochs", "1", "--init", str(out), "--config", json.dumps(cfg)) == 0
    assert any(not torch.equal(a[k], load_file(str(moved))[k]) for k in a)
    # another network is refused with a one-line error
    other = json.loads(SMALL) | {"hidden": 8}
    assert (
        _train(dataset, tmp_path / "x.safetensors", "--epochs", "1", "--init", str(out), "--config", json.dumps(other))
        == 2
    )


def test_mixed_in_datasets_add_training_pairs(dataset, tmp_path):
    out = tmp_path / "m.safetensors"
    assert _train(dataset, out, "--epochs", "1", "--config", SMALL, "--mix", f"{dataset}:val:2") == 0
    card = json.loads(out.with_suffix(".json").read_text())["card"]
    n_val = min(2, len(json.loads((dataset / "splits.json").read_text())["val"]))
    assert n_val >= 1 and card["train_pairs"] == 3 + n_val and card["mix"] == [f"{dataset}:val:2"]
    assert _train(dataset, tmp_path / "x.safetensors", "--mix", f"{dataset}:nosuch") == 2
    assert _train(dataset, tmp_path / "y.safetensors", "--mix", f"{dataset}:val:two") == 2


def test_pairs_the_truth_cannot_judge_are_left_out_of_the_loss():
    """An unlabelled updated entity is never judged; an unlabelled original only where the
    updated entity has no true partner; extra pieces of a split original never."""
    from brepmatch.learning.inputs import PairTensors
    from brepmatch.learning.train import judged

    t = torch.tensor([[0, 0], [1, 1]])
    pair = PairTensors(
        a=None,
        b=None,
        truth={"faces": t},
        unlabelled_a={"faces": torch.tensor([2])},
        pieces_a={"faces": torch.tensor([3])},
        unjudged_b={"faces": torch.tensor([4])},
    )
    pair.a = type("P", (), {"counts": lambda self: {"faces": 5}})()
    pair.b = pair.a
    c = torch.tensor([[0, 0], [2, 1], [2, 3], [3, 0], [1, 4], [0, 3]])
    assert judged(c, pair, "faces").tolist() == [True, True, False, False, False, True]


def test_reencoded_copies_join_the_training_pairs(dataset, tmp_path):
    """``--reencode`` adds cached copies of the training pairs, their updated parts re-encoded;
    validation stays as generated; bad specs are refused in one line."""
    out = tmp_path / "r.safetensors"
    assert _train(dataset, out, "--epochs", "1", "--config", SMALL, "--reencode", "bspline=1,split=1") == 0
    card = json.loads(out.with_suffix(".json").read_text())["card"]
    assert card["reencode"] == {"bspline": 1.0, "split": 1.0}
    assert 3 < card["train_pairs"] <= 9  # each of 3 pairs, and its copies the kernel could make
    cached = sorted(p.name for p in (dataset / ".cache").glob("*~*.safetensors"))
    assert cached and all(n.split("~")[1] in ("bspline.safetensors", "split.safetensors") for n in cached)
    for bad in ("bspline=2", "nurbs=0.5", "bspline"):
        assert _train(dataset, tmp_path / "x.safetensors", "--reencode", bad) == 2


def test_reencoded_ids_are_a_fixed_draw():
    from brepmatch.learning.train import reencoded_ids

    ids = [f"p{i:03d}-00" for i in range(400)]
    assert reencoded_ids(ids, {"bspline": 0.0}) == []
    assert len(reencoded_ids(ids, {"bspline": 1.0})) == 400
    some = reencoded_ids(ids, {"bspline": 0.25, "split": 0.25})
    assert some == reencoded_ids(ids, {"bspline": 0.25, "split": 0.25})
    assert 150 < len(some) < 250 and all("~" in s for s in some)


def test_a_pair_with_inputs_out_of_range_is_not_cached(dataset, tmp_path, monkeypatch):
    """A broken face (a centroid 1e14 mm away) must not reach training: its pair is skipped."""
    from brepmatch.learning import train as tr

    real = tr.pair_tensors

    def broken(*args, **kwargs):
        pair = real(*args, **kwargs)
        pair.b.pos["faces"][0, 0] = 2.4e12
        return pair

    monkeypatch.setattr(tr, "pair_tensors", broken)
    pair_dir = next(p for p in sorted((dataset / "pairs").iterdir()) if p.is_dir())
    name, msg = tr._cache_one((pair_dir, tmp_path, None))
    assert name == pair_dir.name and msg and "out of range" in msg
    assert not list(tmp_path.glob("*.safetensors"))


def test_keep_last_writes_the_last_epoch_whatever_its_val_loss(dataset, tmp_path):
    out = tmp_path / "m.safetensors"
    cfg = json.loads(SMALL)
    assert _train(dataset, out, "--epochs", "1", "--config", json.dumps(cfg)) == 0
    # a learning rate this large makes the fine-tune worse on val: kept with --keep last only
    wild = json.dumps(cfg | {"lr": 5.0})
    best, last = tmp_path / "b.safetensors", tmp_path / "l.safetensors"
    assert _train(dataset, best, "--epochs", "1", "--init", str(out), "--config", wild) == 0
    assert _train(dataset, last, "--epochs", "1", "--init", str(out), "--config", wild, "--keep", "last") == 0
    rows = list(csv.DictReader((tmp_path / "l.training" / "log.csv").open()))
    assert float(rows[1]["val_loss"]) > float(rows[0]["val_loss"])  # the epoch was worse on val
    a, b = load_file(str(out)), load_file(str(best))
    assert all(torch.equal(a[k], b[k]) for k in a)  # best: the start is kept
    c, d = load_file(str(last)), load_file(str(tmp_path / "l.training" / "last.safetensors"))
    assert all(torch.equal(c[k], d[k]) for k in d)  # last: the epoch's own weights
    assert json.loads(last.with_suffix(".json").read_text())["card"]["keep"] == "last"


def _grads(model, pair, prior, teacher, hold):
    from brepmatch.learning.train import pair_loss

    model.zero_grad()
    loss, _ = pair_loss(model, pair, prior, 3.0, teacher, hold)
    loss.backward()
    return [q.grad.clone() for q in model.parameters() if q.grad is not None]


def test_hold_pulls_only_where_the_student_left_the_teacher(dataset, tmp_path):
    """The hold term's gradient is zero where the student scores as the teacher does (a copy of
    itself) and not zero once the teacher differs; ``hold`` without ``--init`` is refused."""
    import copy

    from brepmatch.learning.inputs import input_dims
    from brepmatch.learning.train import DEFAULT_CONFIG, MatchModel

    torch.manual_seed(0)
    model = MatchModel({**DEFAULT_CONFIG, **json.loads(SMALL), "dims": input_dims()})
    pair = load_pair(next(iter(sorted((dataset / ".cache").glob("*-*.safetensors")))))
    prior = sample_prior(pair.truth, pair.a.counts(), pair.b.counts(), np.random.default_rng(0), frac=0.3, wrong=False)
    plain = _grads(model, pair, prior, None, 0.0)
    same = _grads(model, pair, prior, copy.deepcopy(model), 5.0)
    assert all(torch.allclose(a, b, atol=1e-6) for a, b in zip(plain, same))
    other = copy.deepcopy(model)
    with torch.no_grad():
        for q in other.parameters():
            q.add_(0.3 * torch.randn_like(q))
    moved = _grads(model, pair, prior, other, 5.0)
    assert any(not torch.allclose(a, b, atol=1e-4) for a, b in zip(plain, moved))
    held = json.dumps(json.loads(SMALL) | {"hold": 1.0})
    assert _train(dataset, tmp_path / "h.safetensors", "--epochs", "1", "--config", held) == 2


def test_hold_trains_end_to_end_on_replayed_pairs(dataset, tmp_path):
    out = tmp_path / "m.safetensors"
    assert _train(dataset, out, "--epochs", "1", "--config", SMALL) == 0
    held = json.dumps(json.loads(SMALL) | {"hold": 1.0})
    tuned = tmp_path / "t.safetensors"
    mix = ("--mix", f"{dataset}:val:2")
    assert _train(dataset, tuned, "--epochs", "1", "--init", str(out), "--config", held, *mix) == 0
    meta = json.loads(tuned.with_suffix(".json").read_text())
    assert meta["config"]["hold"] == 1.0 and meta["card"]["mix"] == [f"{dataset}:val:2"]
