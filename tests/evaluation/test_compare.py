"""Two runs compared pair by pair, with a paired bootstrap of the difference."""

from __future__ import annotations

import csv

import pytest

from brepmatch.errors import BadInputError
from brepmatch.evaluation.compare import compare, read_counts

HEAD = ["pair", "method", "threshold", "subset", "entity", "true_positive", "true_negative", "missed"]
HEAD += ["incorrect", "false_positive", "entities", "correct", "wrong", "seconds"]


def _run(path, wrong_by_pair: dict[str, int], method="model"):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(HEAD)
        for p, wrong in wrong_by_pair.items():
            for k in ("faces", "edges", "vertices"):
                w.writerow([p, method, "0.7", "all", k, 10 - wrong, 2, 1, wrong, 0, 13, 0, 0, 0.1])
                w.writerow([p, method, "0.7", "unsettled", k, 1, 0, 0, 5, 5, 11, 0, 0, 0.1])
    return path


def test_identical_runs_differ_by_nothing(tmp_path):
    a = read_counts(_run(tmp_path / "a.csv", {f"p{i}": i % 3 for i in range(12)}), "model", "0.7")
    for d in compare(a, a, draws=200):
        assert d.a == d.b and d.low == d.high == 0.0


def test_one_more_wrong_label_in_every_pair_is_n_more_in_every_draw(tmp_path):
    base = {f"p{i}": i % 3 for i in range(12)}
    a = read_counts(_run(tmp_path / "a.csv", base), "model", "0.7")
    b = read_counts(_run(tmp_path / "b.csv", {p: w + 1 for p, w in base.items()}), "model", "0.7")
    got = {(d.kind, d.measure): d for d in compare(a, b, draws=200)}
    assert got["faces", "wrong"].b - got["faces", "wrong"].a == 12  # the unsettled subset is not read
    assert got["faces", "wrong"].low == got["faces", "wrong"].high == 12.0
    assert got["edges", "correct"].low == got["edges", "correct"].high == -12.0


def test_a_difference_in_one_pair_gives_an_interval_from_none_to_several(tmp_path):
    base = {f"p{i}": 0 for i in range(20)}
    a = read_counts(_run(tmp_path / "a.csv", base), "model", "0.7")
    b = read_counts(_run(tmp_path / "b.csv", base | {"p7": 3}), "model", "0.7")
    d = next(d for d in compare(a, b, draws=2000) if d.kind == "vertices" and d.measure == "wrong")
    assert d.b - d.a == 3 and d.low == 0.0 and d.high >= 6.0


def test_runs_on_other_pairs_or_without_the_method_are_refused(tmp_path):
    a = read_counts(_run(tmp_path / "a.csv", {"p0": 0, "p1": 1}), "model", "0.7")
    b = read_counts(_run(tmp_path / "b.csv", {"p0": 0, "p2": 1}), "model", "0.7")
    with pytest.raises(BadInputError):
        compare(a, b)
    with pytest.raises(BadInputError):
        read_counts(tmp_path / "a.csv", "exact", "")
