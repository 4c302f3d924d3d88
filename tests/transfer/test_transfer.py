"""Names and colours carried from the original's STEP onto the updated part's."""

from __future__ import annotations

from pathlib import Path

import parts
import pytest

from brepmatch.features import layout
from brepmatch.kernel.io import write_step
from brepmatch.kernel.topology import entity_lists
from brepmatch.kernel.xde import write_step_with_attributes
from brepmatch.loading.part import load
from brepmatch.methods import match
from brepmatch.transfer.write import write_transferred

CORPUS = Path(__file__).resolve().parents[2] / ".." / "shared" / "corpus"


def _named(shape, path: Path) -> Path:
    """``shape`` written with a name and a colour on every face, and names on some edges."""
    faces, edges, _ = entity_lists(shape)
    attrs = {
        "solids": [{"name": "the part", "colour": [0.1, 0.2, 0.3]}],
        "faces": [{"name": f"face {i}", "colour": [round(i / len(faces), 4), 0.5, 0.25]} for i in range(len(faces))],
        "edges": [{"name": f"edge {i}"} if i % 2 == 0 else {} for i in range(len(edges))],
    }
    write_step_with_attributes(shape, attrs, path)
    return path


def _written_faces(path: Path, updated) -> dict[int, dict]:
    """The attributes of the written file's faces, keyed by the updated part's face index
    (the written file is matched exactly against the updated part: its order may differ)."""
    back = load(path)
    same = match(updated, back, "exact", align=False)
    assert len(same.faces) == updated.counts()["faces"] == back.counts()["faces"]
    return {m.original: back.attributes["faces"][m.updated] for m in same.faces}


def _check_round_trip(original_path: Path, updated_path: Path, out: Path, method: str = "model"):
    original, updated = load(original_path), load(updated_path)
    matches = match(original, updated, method)
    done = write_transferred(original, updated, matches, out)
    got = _written_faces(out, updated)
    given = original.attributes["faces"]
    claimed = set()
    for m in matches.faces:
        area = lambda o: original.features.face[o, layout.FACE["area"]][0]  # noqa: E731
        want = given[max((m.original, *m.merged), key=area)]
        for u in (m.updated, *m.also):
            assert got[u] == want, (m, got[u])
            claimed.add(u)
    unmatched = set(range(updated.counts()["faces"])) - claimed
    assert all(not got[u] for u in unmatched)  # a new face carries none of the original's
    assert done.carried["faces"] == len(claimed)
    assert load(out).attributes["solids"][0]["colour"] == [0.1, 0.2, 0.3]  # the updated had none
    return matches, unmatched


def test_names_and_colours_follow_the_matched_faces(tmp_path, example_parts):
    from brepmatch.loading.part import example_pair

    old, new = example_pair()
    original = _named(load(old).shape, tmp_path / "old.step")
    matches, unmatched = _check_round_trip(original, new, tmp_path / "out.step")
    assert unmatched  # the example's fillet is new


def test_split_faces_inherit_and_merged_faces_take_the_larger(tmp_path):
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox
    from OCP.gp import gp_Pnt

    block = parts.box(60.0, 40.0, 20.0)
    slotted = BRepAlgoAPI_Cut(block, BRepPrimAPI_MakeBox(gp_Pnt(25, -1, 15), 10.0, 42.0, 10.0).Shape()).Shape()
    plain_block, plain_slotted = tmp_path / "block.step", tmp_path / "slotted.step"
    write_step(block, plain_block)
    write_step(slotted, plain_slotted)
    matches, _ = _check_round_trip(_named(block, tmp_path / "nb.step"), plain_slotted, tmp_path / "split.step")
    assert any(m.also for m in matches.faces)
    matches, _ = _check_round_trip(_named(slotted, tmp_path / "ns.step"), plain_block, tmp_path / "merge.step", "exact")
    assert any(m.merged for m in matches.faces)


@pytest.mark.skipif(not CORPUS.is_dir(), reason="../shared/corpus is not beside the checkout")
def test_round_trip_on_a_corpus_part_edited(tmp_path):
    """A real part with a name and colour on every face, edited (a pocket through one face)."""
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox
    from OCP.gp import gp_Pnt

    source = sorted(CORPUS.rglob("*vslot_mount_pc4-m10.step"))[0]
    part = load(source)
    b = part.features.bbox()
    centre = (b[:3] + b[3:]) / 2
    cutter = BRepPrimAPI_MakeBox(gp_Pnt(centre[0] - 2, b[1] - 1, centre[2] - 2), 4.0, 1.0 + 3.0, 4.0).Shape()
    edited = BRepAlgoAPI_Cut(part.shape, cutter).Shape()
    write_step(edited, tmp_path / "edited.step")
    assert load(tmp_path / "edited.step").counts()["faces"] > part.counts()["faces"]
    _check_round_trip(_named(part.shape, tmp_path / "named.step"), tmp_path / "edited.step", tmp_path / "out.step")


XT = Path(__file__).resolve().parents[2] / ".." / "shared" / "xt" / "onshape-variations"


@pytest.mark.skipif(not XT.is_dir(), reason="../shared/xt is not beside the checkout")
def test_parasolid_colours_carry_into_step(tmp_path):
    from brepmatch.transfer.attributes import portable

    path = next(p for p in sorted(XT.rglob("*.x_t")) if b"TYSA_COLOUR" in p.read_bytes())
    part = load(path)
    coloured = [i for i, a in enumerate(part.attributes["faces"]) if "SDL/TYSA_COLOUR" in a]
    assert coloured
    out = tmp_path / "from_xt.step"
    write_transferred(part, part, match(part, part, "exact"), out)
    got = _written_faces(out, part)
    for i in coloured:
        assert got[i]["colour"] == pytest.approx(portable(part.attributes["faces"][i])["colour"], abs=1e-6)
