import csv
import json

from brepmatch.cli.main import main


def test_evaluate_end_to_end(tmp_path, capsys):
    ds = tmp_path / "ds"
    assert (
        main(["generate", "--procedural", "3", "--out", str(ds), "--variations", "2-2", "--workers", "1", "--quiet"])
        == 0
    )
    out = tmp_path / "ev"
    code = main(
        [
            "evaluate",
            str(ds),
            "--split",
            "all",
            "--methods",
            "exact,adjacency",
            "--workers",
            "2",
            "--out",
            str(out),
            "--quiet",
        ]
    )
    assert code == 0
    text = capsys.readouterr().out
    assert "== exact" in text and "== adjacency" in text and "unsettled" in text
    rows = list(csv.DictReader(open(out / "metrics.csv")))
    assert rows and set(rows[0]) == {
        "method",
        "threshold",
        "entity",
        "true_positive",
        "true_negative",
        "missed",
        "incorrect",
        "false_positive",
        "pairs",
        "entities",
    }
    for r in rows:
        total = sum(float(r[c]) for c in ("true_positive", "true_negative", "missed", "incorrect", "false_positive"))
        assert abs(total - 1.0) < 1e-5
    exact = {r["entity"]: r for r in rows if r["method"] == "exact"}
    # exact matching is never wrong against truth that takes exact matches as authoritative
    assert all(float(r["incorrect"]) == 0 and float(r["false_positive"]) == 0 for r in exact.values())
    pairs = json.loads((ds / "splits.json").read_text())
    n_pairs = sum(len(v) for v in pairs.values())
    assert all(int(r["pairs"]) == n_pairs for r in rows)
    assert (out / "pairs.csv").exists() and (out / "tradeoff_all.png").stat().st_size > 1000
    assert (out / "classes_adjacency_unsettled.png").exists()


def test_bad_dataset(tmp_path, capsys):
    assert main(["evaluate", str(tmp_path), "--quiet"]) == 2
    assert "not a dataset" in capsys.readouterr().err


def test_worst_pairs_ranks_by_wrong_face_labels():
    from brepmatch.evaluation.gallery import worst_pairs
    from brepmatch.evaluation.harness import Record

    recs = [
        Record("p1", "m", 0.7, "all", "faces", (5, 0, 0, 2, 1), 0.1),
        Record("p2", "m", 0.7, "all", "faces", (5, 0, 0, 4, 0), 0.1),
        Record("p3", "m", 0.7, "all", "faces", (5, 0, 0, 0, 0), 0.1),
        Record("p2", "m", 0.5, "all", "faces", (5, 0, 0, 9, 0), 0.1),
        Record("p1", "m", 0.7, "unsettled", "faces", (5, 0, 0, 9, 0), 0.1),
    ]
    assert worst_pairs(recs, "m", 0.7, 5) == [("p2", 4), ("p1", 3)]
    assert worst_pairs(recs, "m", 0.7, 1) == [("p2", 4)]


def test_review_files_are_counted(tmp_path, capsys):
    from brepmatch.loading.part import example_pair, load
    from brepmatch.viewing import review as rv

    a, b = (load(p) for p in example_pair())
    r = rv.new_review(a, b, None, "exact")
    counts = {"original": a.counts(), "updated": b.counts()}
    rv.judge(r, "faces", 0, "wrong", 1, counts)
    rv.judge(r, "faces", 1, "correct", None, counts)
    rv.judge(r, "edges", 2, "missed", 0, counts)
    rv.save_review(r, tmp_path / "r.json")
    assert main(["evaluate", "--review", str(tmp_path / "r.json")]) == 0
    out = capsys.readouterr().out.splitlines()
    judged = next(line for line in out if line.startswith("judged")).split()
    wrong = next(line for line in out if line.startswith("wrong ")).split()
    assert judged[1:] == ["2", "1", "0"] and wrong[1] == "1"
    assert next(line for line in out if line.startswith("wrong %")).split()[2] == "50.0%"


def test_research_commands_read_files_within_the_configured_limits(tmp_path, capsys):
    """``generate`` and ``evaluate`` read their files with the limits from the environment,
    as every other command does: a corpus file or a pair over the size limit is skipped."""
    from brepmatch.loading.part import example_pair

    corpus = tmp_path / "corpus"
    corpus.mkdir()
    (corpus / "bracket.step").write_bytes(example_pair()[0].read_bytes())
    tiny = {"BREPMATCH_MAX_FILE_MB": "0.001"}
    ds = tmp_path / "ds"
    args = ["generate", "--corpus", str(corpus), "--out", str(ds), "--variations", "4-4", "--workers", "1", "--quiet"]
    assert main(args, environ=tiny) == 0
    card = json.loads((ds / "dataset.json").read_text())
    assert card["pairs"] == 0 and "over the 1.02 KiB limit" in json.dumps(card["parts"])
    ds = tmp_path / "ds2"  # the same corpus within the default limits
    assert main([*args[:4], str(ds), *args[5:]]) == 0
    assert json.loads((ds / "dataset.json").read_text())["pairs"] > 0
    capsys.readouterr()
    code = main(["evaluate", str(ds), "--split", "all", "--methods", "exact", "--quiet"], environ=tiny)
    err = capsys.readouterr().err
    assert code == 2 and "over the 1.02 KiB limit" in err and "no pair could be evaluated" in err, (code, err)
