"""``brepmatch annotate``: names and colours put on a part's entities, read back, carried, and
gated on by ``diff --only-named`` (the docs' CI job, end to end)."""

from __future__ import annotations

import json

from clirun import run

from brepmatch.cli.main import main
from brepmatch.loading.part import example_pair


def test_names_and_colours_are_written_and_read_back(tmp_path, capsys):
    old, _ = example_pair()
    out = tmp_path / "named.step"
    code, stdout, _ = run(
        capsys,
        "annotate",
        str(old),
        "-o",
        str(out),
        "--name",
        "face:9=datum A",
        "--colour",
        "Face10=#e5322d",
        "--name",
        "Edge1=front edge",
    )
    assert code == 0 and "2 names, 1 colours" in stdout
    assert main(["inspect", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["faces"][9]["attributes"] == {"name": "datum A", "colour": [0.898039, 0.196078, 0.176471]}
    assert data["edges"][0]["attributes"] == {"name": "front edge"}
    assert sum("attributes" in f for f in data["faces"]) == 1


def test_bad_entities_and_colours_exit_2(tmp_path, capsys):
    old, _ = example_pair()
    out = tmp_path / "n.step"
    for argv, words in (
        (["--name", "face:11=x"], "the part has 11 faces"),
        (["--name", "Face0=x"], "names no entity"),
        (["--colour", "Face1=red"], "not a colour"),
        (["--name", "Face1"], "ENTITY=VALUE"),
        ([], "give --name or --colour"),
    ):
        code, _, err = run(capsys, "annotate", str(old), "-o", str(out), *argv)
        assert code == 2 and words in err and err.count("\n") == 1, (argv, err)
    assert not out.exists()


def test_a_named_face_is_carried_and_gated_on(tmp_path, capsys):
    old, new = example_pair()
    named = tmp_path / "named.step"
    assert main(["annotate", str(old), "-o", str(named), "--name", "face:9=datum A", "--quiet"]) == 0
    gate = ("--only-named", "datum A", "--fail-on", "modified,moved,removed")
    code, out, _ = run(capsys, "diff", str(named), str(new), *gate)
    assert code == 1 and 'face moved o9 → u10 cylinder "datum A": moved 6.0 mm along +X' in out
    assert "only the entities named 'datum A':" in out
    # the name travels with the matches onto the new file, where it can be gated on next time
    carried = tmp_path / "new_named.step"
    assert main(["transfer", str(named), str(new), "-o", str(carried), "--quiet"]) == 0
    assert main(["inspect", str(carried), "--json"]) == 0
    faces = json.loads(capsys.readouterr().out)["faces"]
    assert [f["index"] for f in faces if f.get("attributes", {}).get("name") == "datum A"] == [10]
    code, out, _ = run(capsys, "diff", str(carried), str(carried), *gate)
    assert code == 0
