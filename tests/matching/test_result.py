import json

import pytest

from brepmatch.errors import BadInputError
from brepmatch.matching.result import Match, Matches, from_json, read_json, write_json_atomic


def test_round_trip_and_one_to_one(tmp_path):
    m = Matches(faces=[Match(0, 1, 1.0, "exact"), Match(2, 0, 0.8, "model", (3,))], method="model", threshold=0.7)
    data = {
        "format": "brepmatch.matches",
        "version": 1,
        "method": "model",
        "threshold": 0.7,
        "faces": [
            {
                "original": x.original,
                "updated": x.updated,
                "score": x.score,
                "source": x.source,
                **({"also": list(x.also)} if x.also else {}),
            }
            for x in m.faces
        ],
        "edges": [],
        "vertices": [],
    }
    p = tmp_path / "m.json"
    write_json_atomic(data, p)
    back, _ = read_json(p)
    assert back.faces == m.faces
    with pytest.raises(BadInputError, match="twice"):
        from_json({"faces": [{"original": 0, "updated": 1}, {"original": 0, "updated": 2}]})
    with pytest.raises(BadInputError, match="out of range"):
        from_json({"edges": [{"original": 5, "updated": 1}]}, counts=({"faces": 1, "edges": 2, "vertices": 1},) * 2)
    with pytest.raises(BadInputError, match="bad entry"):
        from_json({"vertices": [{"original": "x"}]})


def test_bad_files(tmp_path):
    p = tmp_path / "bad.json"
    p.write_text("{not json")
    with pytest.raises(BadInputError, match="not a JSON"):
        read_json(p)
    with pytest.raises(BadInputError, match="no such file"):
        read_json(tmp_path / "none.json")


def test_atomic_write_leaves_old_content_on_failure(tmp_path):
    p = tmp_path / "m.json"
    p.write_text('{"old": true}')
    with pytest.raises(TypeError):
        write_json_atomic({"x": object()}, p)
    assert json.loads(p.read_text()) == {"old": True}
    assert [f.name for f in tmp_path.iterdir()] == ["m.json"]


def test_files_for_other_parts_are_refused_by_hash_first(example_parts, tmp_path):
    """A matches file made for the example pair, given for other parts: refused by its sha256
    even where its indices would fit; without hashes it is checked by index ranges, and a note
    says so."""
    import json as _json

    import parts as _parts
    from brepmatch import read_matches
    from brepmatch.errors import BadInputError as _Bad
    from brepmatch.loading.part import from_shape
    from brepmatch.matching.methods import match
    from brepmatch.matching.result import read_for_parts, to_json

    original, updated = example_parts
    data = to_json(match(original, updated, "exact"), original, updated)
    path = tmp_path / "m.json"
    path.write_text(_json.dumps(data))
    assert len(read_for_parts(path, original, updated)[0].faces) == len(data["faces"])
    assert read_for_parts(path, original, updated)[2] == []
    other = from_shape(_parts.box_with_holes(), sha256="0" * 64)
    with pytest.raises(_Bad, match="made for another original part"):
        read_for_parts(path, other, updated)
    with pytest.raises(_Bad, match="made for another updated part"):
        read_for_parts(path, original, from_shape(_parts.box(), sha256="1" * 64))
    del data["original"], data["updated"]
    path.write_text(_json.dumps(data))
    with pytest.raises(_Bad, match="index out of range"):
        read_for_parts(path, from_shape(_parts.box()), from_shape(_parts.box()))
    with pytest.warns(UserWarning, match="no sha256"):
        assert len(read_matches(path, original, updated).faces) == len(data["faces"])
