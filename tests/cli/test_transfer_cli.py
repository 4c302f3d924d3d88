"""``brepmatch transfer`` and ``match -o -`` from the shell."""

from __future__ import annotations

import json

from clirun import run

from brepmatch.kernel.topology import entity_lists
from brepmatch.kernel.xde import write_step_with_attributes
from brepmatch.loading.part import example_pair, load


def _named_example(tmp_path):
    old, new = example_pair()
    shape = load(old).shape
    faces = entity_lists(shape)[0]
    path = tmp_path / "old.step"
    write_step_with_attributes(shape, {"faces": [{"name": f"f{i}"} for i in range(len(faces))]}, path)
    return path, new


def test_match_to_stdout_keeps_stdout_pure_json(capsys):
    old, new = example_pair()
    code, out, err = run(capsys, "match", str(old), str(new), "--method", "exact", "-o", "-")
    assert code == 0
    data = json.loads(out)  # nothing else on stdout
    assert data["version"] == 4 and "faces 12: " in err


def test_transfer_writes_step_and_answers_references(tmp_path, capsys):
    old, new = _named_example(tmp_path)
    refs = tmp_path / "refs.json"
    refs.write_text(json.dumps({"refs": [{"id": "a", "name": "f0"}, {"element": "Edge1"}]}))
    out = tmp_path / "new_named.step"
    answers = tmp_path / "answers.json"
    code, stdout, err = run(
        capsys, "transfer", str(old), str(new), "-o", str(out), "--refs", str(refs), "--answers", str(answers)
    )
    assert code == 0 and stdout == ""
    assert "attributes carried onto" in err and "references:" in err
    data = json.loads(answers.read_text())
    assert data["format"] == "brepmatch.refs" and [a["ref"].get("id") for a in data["answers"]] == ["a", None]
    assert all(a["answer"] in ("matched", "split", "merged", "ambiguous", "lost") for a in data["answers"])
    names = {a.get("name") for a in load(out).attributes["faces"]}
    assert "f0" in names


def test_transfer_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    old, new = _named_example(tmp_path)
    refs = tmp_path / "refs.json"
    refs.write_text(json.dumps([{"name": "no such face"}]))
    for argv, why in (
        (["transfer", str(old), str(new)], "nothing to do"),
        (["transfer", str(old), str(new), "-o", str(tmp_path / "x.json")], ".step, .stp or .brep"),
        (["transfer", str(old), str(new), "--refs", str(refs)], "names no entity"),
        (["transfer", str(old), str(new), "--refs", str(tmp_path / "none.json")], "no such file"),
    ):
        code, out, err = run(capsys, *argv)
        assert code == 2 and why in err and len(err.strip().splitlines()) == 1, (argv, err)
    assert not (tmp_path / "x.json").exists()


def test_match_pairs_in_one_run(tmp_path, capsys):
    """A batch: each pair's file, one line per pair that failed, exit 2 when any did."""
    from brepmatch.matching.result import from_json

    old, new = example_pair()
    bad = tmp_path / "bad.step"
    bad.write_text("not a CAD file")
    (tmp_path / "pairs.csv").write_text(
        f"name,original,updated\nex,{old},{new}\nself,{old},{old}\nbroken,{old},bad.step\n"
    )
    code, out, err = run(
        capsys, "match", "--pairs", str(tmp_path / "pairs.csv"), "-o", str(tmp_path / "out"), "--quiet"
    )
    assert code == 2 and "pair broken:" in err and len(err.strip().splitlines()) == 1
    ex = json.loads((tmp_path / "out" / "ex.json").read_text())
    assert run(capsys, "match", str(old), str(new), "-o", str(tmp_path / "single.json"), "--quiet")[0] == 0
    assert ex["faces"] == json.loads((tmp_path / "single.json").read_text())["faces"]
    assert len(from_json(json.loads((tmp_path / "out" / "self.json").read_text())).faces) == 11
    assert "broken" in (tmp_path / "out" / "errors.csv").read_text() and not (tmp_path / "out" / "broken.json").exists()
