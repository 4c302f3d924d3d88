import json

import pytest

from brepmatch.errors import BadInputError
from brepmatch.matching.result import KINDS, Match, Matches, from_json, read_json, write_json_atomic
from brepmatch.methods import match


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
    from brepmatch.matching.result import read_for_parts, to_json
    from brepmatch.methods import match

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


def test_version_2_file_lists_changes_added_removed_and_a_summary(example_parts):
    """What a program needs without joining two inspect outputs: each match's change, the
    unmatched entities of both sides, and counts; the whole file follows the JSON Schema."""
    from brepmatch.matching.result import KINDS, to_json, validate
    from brepmatch.methods import match

    original, updated = example_parts
    data = to_json(match(original, updated, "model"), original, updated)
    validate(data)
    assert data["version"] == 4
    for kind in KINDS:
        rows = data[kind]
        assert all(r["change"] in ("unchanged", "moved", "modified") for r in rows)
        named_u = {u for r in rows for u in (r["updated"], *r.get("also", ()))}
        named_o = {o for r in rows for o in (r["original"], *r.get("merged", ()))}
        assert set(data["added"][kind]) == set(range(data["updated"][kind])) - named_u
        assert set(data["removed"][kind]) == set(range(data["original"][kind])) - named_o
        s = data["summary"][kind]
        assert s["matched"] == len(rows) == s["unchanged"] + s["moved"] + s["modified"]
        assert (s["added"], s["removed"]) == (len(data["added"][kind]), len(data["removed"][kind]))
    assert data["summary"]["faces"]["modified"] > 0  # the example's hole moved


def test_schema_rejects_what_the_reader_would_refuse():
    from brepmatch.matching.result import validate

    base = {"format": "brepmatch.matches", "version": 1, "faces": [], "edges": [], "vertices": []}
    validate(base)  # a version-1 file: the lists alone
    for bad in (
        {**base, "faces": [{"original": -1, "updated": 0}]},
        {**base, "faces": [{"original": 0, "updated": 0, "score": 1.5}]},
        {**base, "faces": [{"original": 0, "updated": 0, "change": "renamed"}]},
        {**base, "version": 2},  # version 2 carries its summary and unmatched lists
        {**base, "format": "other"},
    ):
        with pytest.raises(ValueError, match="schema"):
            validate(bad)


def test_version_1_files_still_read_and_newer_ones_are_refused():
    v1 = {
        "format": "brepmatch.matches",
        "version": 1,
        "method": "model",
        "threshold": 0.7,
        "faces": [{"original": 0, "updated": 1, "score": 0.9, "source": "model", "also": [2]}],
        "edges": [],
        "vertices": [],
    }
    got = from_json(v1)
    assert got.faces == [Match(0, 1, 0.9, "model", (2,))] and got.faces[0].change is None
    with pytest.raises(BadInputError, match="reads versions up to 4"):
        from_json({**v1, "version": 5})
    with pytest.raises(BadInputError, match="unknown change"):
        from_json({**v1, "faces": [{"original": 0, "updated": 1, "change": "renamed"}]})
    with pytest.raises(BadInputError, match="twice"):  # merged counts on the original side
        from_json({**v1, "faces": [{"original": 0, "updated": 1, "merged": [2]}, {"original": 2, "updated": 3}]})


def test_index_is_the_freecad_element_number_minus_one(example_parts):
    """Index N is FreeCAD's / OpenCASCADE's ``Face{N+1}``: the same TopExp map order."""
    from OCP.collections import IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher as ShapeMap
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp

    from brepmatch.transfer.refs import element_index, element_name

    part = example_parts[0]
    m = ShapeMap()
    TopExp.MapShapes_s(part.shape, TopAbs_FACE, m)
    for i, face in enumerate(part.index.faces):
        assert m.FindKey(i + 1).IsSame(face)  # TopExp's map is 1-based: Face{i+1}
        assert element_name("faces", i) == f"Face{i + 1}" and element_index(f"Face{i + 1}") == ("faces", i)
    with pytest.raises(ValueError):
        element_index("Face0")


def test_version_3_bodies_are_written_validated_and_read_back():
    import parts

    from brepmatch.loading.part import from_shape
    from brepmatch.matching.result import to_json, validate

    a, b = from_shape(parts.multi_solid()), from_shape(parts.multi_solid())
    found = match(a, b, "exact")
    data = to_json(found, a, b)
    validate(data)
    assert [row["change"] for row in data["bodies"]] == ["unchanged"] * 3
    assert [row["original"]["name"] for row in data["bodies"]] == ["solid 1", "solid 2", "solid 3"]
    back = from_json(data, counts=(a.counts(), b.counts()))
    assert [(r.original, r.updated, r.change) for r in back.bodies] == [
        (r.original, r.updated, r.change) for r in found.bodies
    ]
    with pytest.raises(ValueError, match="schema"):  # version 3 on carries its bodies
        validate({k: v for k, v in data.items() if k != "bodies"})
    with pytest.raises(ValueError, match="schema"):  # version 4 its features
        validate({k: v for k, v in data.items() if k != "features"})
    validate({k: v for k, v in data.items() if k != "features"} | {"version": 3})
    v2 = {k: v for k, v in data.items() if k != "bodies"} | {"version": 2}
    for kind in KINDS:
        v2[kind] = [{k: v for k, v in m.items() if k != "body"} for m in data[kind]]
    validate(v2)
    assert from_json(v2).bodies == [] and len(from_json(v2).faces) == len(found.faces)
    with pytest.raises(BadInputError, match="bad entry in 'bodies'"):
        from_json({**data, "bodies": [{"original": None, "updated": None, "change": "renamed", "summary": {}}]})
