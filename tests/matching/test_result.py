import json

import pytest

from brepmatch.errors import BadInputError
from brepmatch.matching.result import Match, Matches, from_json, read_json, write_json_atomic


def test_round_trip_and_one_to_one(tmp_path):
    m = Matches(faces=[Match(0, 1, 1.0, "exact"), Match(2, 0, 0.8, "model", (3,))], method="model", threshold=0.7)
    data = {"format": "brepmatch.matches", "version": 1, "method": "model", "threshold": 0.7,
            "faces": [{"original": x.original, "updated": x.updated, "score": x.score, "source": x.source,
                       **({"also": list(x.also)} if x.also else {})} for x in m.faces], "edges": [], "vertices": []}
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
