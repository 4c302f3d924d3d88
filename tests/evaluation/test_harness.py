import csv
import json

from brepmatch.cli.main import main


def test_evaluate_end_to_end(tmp_path, capsys):
    ds = tmp_path / "ds"
    assert main(["generate", "--procedural", "3", "--out", str(ds), "--variations", "2-2", "--workers", "1",
                 "--quiet"]) == 0
    out = tmp_path / "ev"
    code = main(["evaluate", str(ds), "--split", "all", "--methods", "exact,adjacency", "--workers", "2",
                 "--out", str(out), "--quiet"])
    assert code == 0
    text = capsys.readouterr().out
    assert "== exact" in text and "== adjacency" in text and "unsettled" in text
    rows = list(csv.DictReader(open(out / "metrics.csv")))
    assert rows and set(rows[0]) == {"method", "threshold", "entity", "true_positive", "true_negative", "missed",
                                     "incorrect", "false_positive", "pairs", "entities"}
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
