"""The one pipeline: every front end gives the same matches file, options are checked by the
library itself, outputs are checked before the work, and the pair's warnings are said."""

from __future__ import annotations

import json
import shutil

import pytest
from fastapi.testclient import TestClient
from parts import box, multi_solid

from brepmatch.cli.main import main
from brepmatch.errors import BadInputError
from brepmatch.loading.part import example_pair, from_shape, load
from brepmatch.pipeline import MatchOptions, match_pair
from brepmatch.service.app import Settings, make_app


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    """The example pair copied to one folder (absolute paths, so every front end names them alike)."""
    root = tmp_path_factory.mktemp("pair")
    old, new = example_pair()
    shutil.copy(old, root / "old.step")
    shutil.copy(new, root / "new.step")
    return root, root / "old.step", root / "new.step"


def test_cli_pairs_service_and_api_write_the_same_bytes(pair, tmp_path, capsys):
    root, old, new = pair
    assert main(["match", str(old), str(new), "-o", str(tmp_path / "cli.json"), "--quiet"]) == 0
    (tmp_path / "pairs.csv").write_text(f"name,original,updated\nbatch,{old},{new}\n")
    assert main(["match", "--pairs", str(tmp_path / "pairs.csv"), "-o", str(tmp_path / "out"), "--quiet"]) == 0
    api = match_pair(old, new, output=tmp_path / "api.json")
    with TestClient(make_app(Settings(root=root, timeout_s=120))) as client:
        served = client.post("/match", data={"original_path": str(old), "updated_path": str(new)})
    assert served.status_code == 200
    cli = (tmp_path / "cli.json").read_bytes()
    assert cli == (tmp_path / "out" / "batch.json").read_bytes()
    assert cli == (tmp_path / "api.json").read_bytes() == api.text.encode()
    assert cli == (json.dumps(served.json(), indent=1) + "\n").encode()
    assert json.loads(cli)["original"]["path"] == str(old)


def test_an_upload_is_named_as_the_client_named_it(pair):
    root, old, new = pair
    files = {"original": ("bracket_v1.step", old.read_bytes()), "updated": ("bracket_v2.step", new.read_bytes())}
    with TestClient(make_app(Settings(timeout_s=120))) as client:
        got = client.post("/match", files=files, data={"method": "exact"}).json()
        transferred = client.post("/transfer", files=files, data={"refs": '[{"element": "Face1"}]', "method": "exact"})
    assert got["original"]["path"] == "bracket_v1.step" and got["updated"]["path"] == "bracket_v2.step"
    answers = transferred.json()
    # the CLI's answers file: format, version and both parts' headers, named as uploaded
    assert answers["format"] == "brepmatch.refs" and answers["version"] == 1
    assert answers["original"]["path"] == "bracket_v1.step" and answers["answers"][0]["answer"] == "matched"


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"method": "nope"}, "unknown method 'nope'"),
        ({"threshold": 1.5}, "threshold must be in [0, 1]"),
        ({"threshold": -0.1}, "threshold must be in [0, 1]"),
        ({"delta": 0.0}, "delta must be a positive distance"),
        ({"delta": float("nan")}, "delta must be a positive distance"),
    ],
)
def test_the_library_refuses_bad_options(kwargs, words):
    with pytest.raises(BadInputError, match=words.replace("[", r"\[").replace("]", r"\]")):
        MatchOptions(**kwargs)


def test_an_output_that_cannot_be_written_is_refused_before_any_work(pair, tmp_path, capsys):
    _, old, new = pair
    for bad, words in ((tmp_path, "is a folder"), (old / "m.json", "is not a folder")):
        with pytest.raises(BadInputError, match=words):
            match_pair(old, new, MatchOptions(method="exact"), output=bad)
        code = main(["match", str(old), str(new), "-o", str(bad)])
        err = capsys.readouterr().err
        assert code == 2 and words in err and len(err.strip().splitlines()) == 1
    code = main(["transfer", str(old), str(new), "-o", str(old / "n.step")])
    assert code == 2 and "is not a folder" in capsys.readouterr().err


def test_the_same_file_twice_is_said(pair, capsys):
    _, old, _ = pair
    got = match_pair(old, old, MatchOptions(method="exact"))
    assert any("are the same file" in w for w in got.warnings)
    assert main(["match", str(old), str(old)]) == 0
    assert "are the same file" in capsys.readouterr().err
    assert main(["match", str(old), str(old), "--quiet"]) == 0
    assert capsys.readouterr().err == ""


def test_several_solids_are_matched_body_by_body(tmp_path):
    many = from_shape(multi_solid(), path="many")
    got = match_pair(many, from_shape(multi_solid(), path="again"), MatchOptions(method="exact"))
    assert got.warnings == []
    assert [row["change"] for row in got.document["bodies"]] == ["unchanged"] * 3
    assert {entry["body"] for entry in got.document["faces"]} == {0, 1, 2}
    assert match_pair(from_shape(box(), path="one"), from_shape(box(), path="two")).document["version"] == 4


def test_a_given_matches_file_is_used_instead_of_matching(pair, tmp_path):
    _, old, new = pair
    first = match_pair(old, new, MatchOptions(method="exact"), output=tmp_path / "m.json")
    again = match_pair(old, new, matches_file=tmp_path / "m.json")
    assert again.text == first.text
    other = load(old)
    with pytest.raises(BadInputError, match="made for another"):
        match_pair(other, other, matches_file=tmp_path / "m.json")


def test_body_pairs_matched_in_workers_give_the_same_matches(tmp_path, monkeypatch):
    """The fast path (body pairs matched in forked workers, parts read body by body) against the
    reference (one process): byte-identical matches files."""
    import numpy as np
    import parts

    from brepmatch import methods
    from brepmatch.kernel.xde import write_step_assembly
    from brepmatch.loading import kernel_pass

    monkeypatch.setattr(kernel_pass, "PARALLEL_MIN_FACES", 1)
    monkeypatch.setattr(methods, "PARALLEL_MIN_FACES", 1)

    def at(x, y=0.0):
        m = np.eye(4)
        m[:3, 3] = (x, y, 0.0)
        return m

    old, new = tmp_path / "old.step", tmp_path / "new.step"
    shapes = [
        ("Bracket", parts.box_with_holes()),
        ("Pin", parts.cylinder()),
        ("Block", parts.filleted_chamfered_block()),
    ]
    write_step_assembly("Rig", shapes, [(0, "b", at(0)), (1, "p", at(0, 60)), (2, "k", at(80))], old)
    write_step_assembly("Rig", shapes, [(0, "b", at(0)), (1, "p", at(9, 64)), (2, "k", at(80))], new)
    one = match_pair(old, new, MatchOptions(method="adjacency", workers=1))
    two = match_pair(old, new, MatchOptions(method="adjacency", workers=2))
    assert one.text == two.text and len(one.matches.bodies) == 3
