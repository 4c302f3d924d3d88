from brepmatch.evaluation.metrics import classify
from brepmatch.matching.result import Match, Matches


def M(faces=(), edges=(), vertices=()):
    mk = lambda rows: [Match(*r) if len(r) <= 4 else Match(r[0], r[1], 1.0, "truth", r[4]) for r in rows]  # noqa: E731
    return Matches(faces=mk(faces), edges=mk(edges), vertices=mk(vertices))


def test_every_class():
    # updated faces 0..5: 0 TP, 1 incorrect, 2 missed, 3 TN, 4 FP, 5 TN
    truth = M(faces=[(10, 0), (11, 1), (12, 2)])
    pred = M(faces=[(10, 0), (99, 1), (13, 4)])
    c = classify(pred, truth, {"faces": 6, "edges": 0, "vertices": 0})["faces"]
    assert c.values.tolist() == [1, 2, 1, 1, 1]
    assert abs(c.correct() - 3 / 6) < 1e-12 and abs(c.wrong() - 2 / 6) < 1e-12


def test_one_to_many_truth():
    # original 5 became updated 0 (main) and 1, 2 (also)
    truth = M(edges=[(5, 0, 1.0, "truth", (1, 2))])
    n = {"faces": 0, "edges": 4, "vertices": 0}
    c = classify(M(edges=[(5, 0)]), truth, n)["edges"]
    assert c.values.tolist() == [1, 3, 0, 0, 0]  # 1, 2 and 3 correctly left alone
    c = classify(M(edges=[(5, 1)]), truth, n)["edges"]
    assert c.values.tolist() == [1, 3, 0, 0, 0]  # matched to an "also" entity: fine, main counts TN
    c = classify(M(edges=[(7, 2)]), truth, n)["edges"]
    assert c.values.tolist() == [0, 2, 1, 1, 0]  # 2 matched elsewhere; main 0 missed
    c = classify(M(edges=[(5, 3)]), truth, n)["edges"]
    assert c.values.tolist() == [0, 2, 1, 0, 1]  # 3 has no partner: FP; main missed


def test_empty_parts_and_subset():
    n = {"faces": 0, "edges": 0, "vertices": 0}
    c = classify(M(), M(), n)
    assert all(x.entities == 0 for x in c.values()) and c["faces"].correct() == 0.0
    truth = M(vertices=[(0, 0), (1, 1)])
    pred = M(vertices=[(0, 0)])
    sub = classify(
        pred, truth, {"faces": 0, "edges": 0, "vertices": 2}, {"faces": set(), "edges": set(), "vertices": {1}}
    )
    assert sub["vertices"].values.tolist() == [0, 0, 1, 0, 0]


def test_unlabelled_entities_are_not_scored():
    # updated edges 0..4; truth labels 0 -> original 10; edge 1 and original 20 carry no id
    truth = M(edges=[(10, 0)])
    n = {"faces": 0, "edges": 5, "vertices": 0}
    skip = {"original": {"edges": [20]}, "updated": {"edges": [1]}}
    pred = M(edges=[(10, 0), (11, 1), (20, 2), (12, 3)])
    c = classify(pred, truth, n, unlabelled=skip)["edges"]
    # 0 TP; 1 skipped (no id); 2 matched to an id-less original: cannot be judged, skipped;
    # 3 FP (both carry ids, truth pairs neither); 4 TN
    assert c.values.tolist() == [1, 1, 0, 0, 1] and c.entities == 3
    assert classify(pred, truth, n)["edges"].values.tolist() == [1, 1, 0, 0, 3]


def test_a_match_to_a_piece_of_a_split_original_counts_as_a_match_to_it():
    # original edge 10 was split into pieces 10 and 11; it became updated 0 (and piece 1, "also")
    truth = M(edges=[(10, 0, 1.0, "truth", (1,))])
    n = {"faces": 0, "edges": 2, "vertices": 0}
    pred = M(edges=[(10, 0), (11, 1)])
    split = {"edges": [[11, 10]]}
    assert classify(pred, truth, n, split_original=split)["edges"].values.tolist() == [2, 0, 0, 0, 0]
    # without knowing the pieces, the second looks matched elsewhere
    assert classify(pred, truth, n)["edges"].values.tolist() == [1, 0, 0, 1, 0]
