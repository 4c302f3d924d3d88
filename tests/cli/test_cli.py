import json
import subprocess
import sys

import numpy as np
import parts
import pytest
from clirun import run

from brepmatch.cli.main import main
from brepmatch.kernel.io import write_step
from brepmatch.loading.part import example_pair


def test_match_example_pair_writes_spec_file(tmp_path, capsys):
    old, new = example_pair()
    out = tmp_path / "m.json"
    code, stdout, _ = run(capsys, "match", str(old), str(new), "-o", str(out))
    assert code == 0
    assert "faces 12: " in stdout and " unchanged, " in stdout and "matched" not in stdout
    data = json.loads(out.read_text())
    assert data["format"] == "brepmatch.matches" and data["version"] == 4
    assert data["method"] == "model" and data["threshold"] == 0.7  # the shipped model is the default
    for side, path in (("original", old), ("updated", new)):
        assert data[side]["path"] == str(path) and len(data[side]["sha256"]) == 64
    for kind in ("faces", "edges", "vertices"):
        rows = data[kind]
        assert rows, kind
        assert len({r["original"] for r in rows}) == len(rows) == len({r["updated"] for r in rows})
        assert all(r["score"] == 1.0 for r in rows if r["source"] == "exact")
        # seeds (exact; faces overlapping one face and no other, scored by the overlap) and the model's
        assert all(0.7 <= r["score"] <= 1.0 and r["source"] in ("exact", "overlap", "model") for r in rows)
    # the model adds matches beyond the exact ones on this pair (a hole moved, a fillet added)
    exact = out.with_name("e.json")
    assert run(capsys, "match", str(old), str(new), "--method", "exact", "-o", str(exact))[0] == 0
    assert len(data["faces"]) > len(json.loads(exact.read_text())["faces"])


def test_inspect_json_is_spec_form(capsys):
    old, _ = example_pair()
    code, stdout, _ = run(capsys, "inspect", str(old), "--json")
    assert code == 0
    d = json.loads(stdout)
    assert d["units"] == "mm" and d["solids"] == 1
    assert [f["index"] for f in d["faces"]] == list(range(len(d["faces"])))
    f = d["faces"][0]
    assert {"index", "surface", "area", "centroid", "bbox"} <= set(f)
    assert len(f["bbox"]) == 6 and len(f["centroid"]) == 3
    assert {"index", "curve", "length", "centroid", "bbox"} <= set(d["edges"][0])
    assert {"index", "point"} <= set(d["vertices"][0])


def test_inspect_table(capsys):
    old, _ = example_pair()
    code, stdout, _ = run(capsys, "inspect", str(old))
    assert code == 0 and "surfaces:" in stdout and "face" in stdout


def test_inspect_features_lists_the_holes_and_their_patterns(capsys, tmp_path):
    path = tmp_path / "flange.step"
    write_step(parts.flange(6), path)
    code, stdout, _ = run(capsys, "inspect", str(path), "--json", "--features")
    d = json.loads(stdout)
    assert code == 0 and len(d["holes"]) == 7 and all(h["through"] and h["form"] == "simple" for h in d["holes"])
    (ring,) = d["patterns"]
    assert ring["kind"] == "circular" and ring["counts"] == [6] and abs(ring["pitches"][0] - 60.0) < 1e-6
    assert sorted(ring["members"]) == sorted(k for k, h in enumerate(d["holes"]) if abs(h["diameter"] - 4) < 1e-6)
    code, stdout, _ = run(capsys, "inspect", str(path), "--features")
    assert code == 0 and "circular" in stdout and "60°" in stdout and "no hole" not in stdout
    # without --features, inspect's form is as before
    assert "holes" not in json.loads(run(capsys, "inspect", str(path), "--json")[1])


def test_seeds_are_kept(tmp_path, capsys):
    old, new = example_pair()
    seeds = tmp_path / "s.json"
    seeds.write_text(json.dumps({"faces": [{"original": 0, "updated": 1}], "edges": [], "vertices": []}))
    out = tmp_path / "m.json"
    assert run(capsys, "match", str(old), str(new), "--seeds", str(seeds), "-o", str(out))[0] == 0
    faces = json.loads(out.read_text())["faces"]
    assert {"original": 0, "updated": 1, "score": 1.0, "source": "seed", "change": "modified"} in faces
    assert sum(1 for r in faces if r["original"] == 0 or r["updated"] == 1) == 1


BAD = {
    "missing": lambda d: d / "none.step",
    "directory": lambda d: d,
    "empty": lambda d: (d / "e.step").write_bytes(b"") or d / "e.step",
    "not_cad": lambda d: (d / "t.step").write_text("plain text\n") or d / "t.step",
    "truncated": lambda d: (d / "tr.step").write_bytes(example_pair()[0].read_bytes()[:5000]) or d / "tr.step",
}


@pytest.mark.parametrize("kind", BAD)
def test_bad_input_exits_2_with_one_line_and_no_output(tmp_path, kind):
    bad_dir = tmp_path / "in"
    bad_dir.mkdir()
    bad = BAD[kind](bad_dir)
    out = tmp_path / "m.json"
    old, _ = example_pair()
    for argv in (["inspect", str(bad)], ["match", str(old), str(bad), "-o", str(out)]):
        p = subprocess.run([sys.executable, "-m", "brepmatch.cli.main", *argv], capture_output=True, text=True)
        assert p.returncode == 2, p.stderr
        lines = p.stderr.strip().splitlines()
        assert len(lines) == 1 and str(bad) in lines[0] and "Traceback" not in p.stderr
        assert not out.exists()


def test_bad_usage_exits_2(capsys, tmp_path):
    old, new = example_pair()
    assert run(capsys, "match", str(old), str(new), "--method", "nope")[0] == 2
    assert run(capsys, "match", str(old), str(new), "--threshold", "2")[0] == 2
    code, _, err = run(capsys, "match", str(old))  # one part only (NEW is optional for --pairs)
    assert code == 2 and "give OLD and NEW" in err
    with pytest.raises(SystemExit) as e:
        main(["match", "--threads", "x"])
    assert e.value.code == 2
    assert run(capsys, "match", str(old), str(new), "--threads", "0")[0] == 2
    bad_seeds = tmp_path / "s.json"
    bad_seeds.write_text('{"faces": [{"original": 999, "updated": 0}]}')
    code, _, err = run(capsys, "match", str(old), str(new), "--seeds", str(bad_seeds))
    assert code == 2 and "out of range" in err


def test_multi_solid_reported(step_file, capsys):
    p = step_file(parts.multi_solid())
    code, stdout, _ = run(capsys, "inspect", str(p))
    assert code == 0 and "3 solid(s)" in stdout


def test_model_method_without_a_model_is_a_clear_error(tmp_path, capsys, monkeypatch):
    old, new = example_pair()
    monkeypatch.setenv("BREPMATCH_MODEL", str(tmp_path / "missing.safetensors"))
    from brepmatch import methods

    methods._MODELS.clear()
    code, _, err = run(capsys, "match", str(old), str(new), "--method", "model")
    assert code == 2 and "model file not found" in err and len(err.strip().splitlines()) == 1


def test_match_aligns_a_turned_part_and_takes_a_given_transform(tmp_path, capsys):
    from brepmatch.kernel.io import write_brep
    from brepmatch.kernel.placement import moved
    from brepmatch.loading.part import load
    from brepmatch.matching.alignment import rotation_about

    old, new = example_pair()
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = rotation_about([0.0, 0.0, 1.0], 90.0), (10.0, 20.0, -5.0)
    turned = tmp_path / "turned.brep"
    write_brep(moved(load(new).shape, m), turned)
    out = tmp_path / "m.json"
    code, stdout, _ = run(capsys, "match", str(old), str(turned), "--method", "exact", "-o", str(out))
    assert code == 0 and "alignment found" in stdout and "90.000°" in stdout
    data = json.loads(out.read_text())
    assert data["transform"]["how"] == "found"
    assert np.allclose(data["transform"]["matrix"], m, atol=1e-9)
    given = tmp_path / "g.json"
    code, stdout, _ = run(
        capsys, "match", str(old), str(turned), "--method", "exact", "--transform", str(out), "-o", str(given)
    )
    assert code == 0 and "alignment given" in stdout
    assert json.loads(given.read_text())["faces"] == data["faces"]
    code, stdout, _ = run(capsys, "match", str(old), str(turned), "--method", "exact", "--no-align")
    assert (
        code == 0
        and "alignment off" in stdout
        and "faces 12: 0 unchanged, 0 modified, 0 moved, 12 added, 11 removed" in stdout
    )
    code, _, err = run(capsys, "match", str(old), str(turned), "--transform", str(out), "--no-align")
    assert code == 2 and "exclude each other" in err


def test_seeds_and_matches_for_other_parts_are_refused(tmp_path, capsys, step_file):
    old, new = example_pair()
    m = tmp_path / "m.json"
    assert run(capsys, "match", str(old), str(new), "--method", "exact", "-o", str(m))[0] == 0
    a, b = step_file(parts.box_with_holes(), "a.step"), step_file(parts.box_with_holes(), "b.step")
    code, _, err = run(capsys, "match", str(a), str(b), "--method", "exact", "--seeds", str(m))
    assert code == 2 and "made for another original part" in err
    code, _, err = run(capsys, "render", str(a), str(b), "--matches", str(m), "-o", str(tmp_path / "p.png"))
    assert code == 2 and "made for another original part" in err and not (tmp_path / "p.png").exists()
    bare = tmp_path / "bare.json"
    bare.write_text(json.dumps({"faces": [{"original": 0, "updated": 0}]}))
    code, _, err = run(capsys, "match", str(a), str(b), "--method", "exact", "--seeds", str(bare))
    assert code == 0 and "no sha256 to check" in err
