"""Transfer onto an assembly: the updated file's product tree, product and instance names come
back as they were, and the original's face names are carried body by body."""

from __future__ import annotations

import numpy as np
import parts
from OCP.BRepBuilderAPI import BRepBuilderAPI_Transform

from brepmatch.kernel.ops import compound
from brepmatch.kernel.placement import rigid_trsf
from brepmatch.kernel.topology import entity_lists
from brepmatch.kernel.xde import write_step_assembly, write_step_with_attributes
from brepmatch.loading.part import load
from brepmatch.methods import match
from brepmatch.transfer.write import write_transferred


def _at(x: float, y: float = 0.0, z: float = 0.0) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def test_an_assembly_keeps_its_tree_and_takes_the_names_per_body(tmp_path):
    bracket, block = parts.box_with_holes(), parts.filleted_chamfered_block()
    # the original: a plain two-solid file, every face named (the block's geometry where it lies)
    old_shape = compound(bracket, BRepBuilderAPI_Transform(block, rigid_trsf(_at(80)), True).Shape())
    faces = entity_lists(old_shape).faces
    old_path = tmp_path / "old.step"
    write_step_with_attributes(old_shape, {"faces": [{"name": f"f{i}"} for i in range(len(faces))]}, old_path)
    # the updated: an assembly, the block moved on its own, a pin added
    new_path = tmp_path / "new.step"
    write_step_assembly(
        "Rig",
        [("Bracket", bracket), ("Block", block), ("Pin", parts.cylinder())],
        [(0, "bracket", _at(0)), (1, "block", _at(80, 10, 5)), (2, "pin", _at(0, 60))],
        new_path,
    )
    old, new = load(old_path), load(new_path)
    found = match(old, new)
    assert [r.change for r in found.bodies] == ["unchanged", "moved", "added"]
    out = tmp_path / "out.step"
    done = write_transferred(old, new, found, out)
    assert done.carried["faces"] == old.counts()["faces"]
    back = load(out)
    assert [(b.name, b.instance) for b in back.bodies] == [(b.name, b.instance) for b in new.bodies]
    assert all(np.allclose(x.placement, y.placement) for x, y in zip(back.bodies, new.bodies))
    same = match(new, back, "exact", align=False)
    assert len(same.faces) == new.counts()["faces"]
    names = {m.original: back.attributes["faces"][m.updated].get("name") for m in same.faces}
    for m in found.faces:  # every matched face carries its original's name; the pin's none
        assert names[m.updated] == f"f{m.original}"
    pin = set(new.bodies[2].faces.tolist())
    assert all(names[i] is None for i in pin)


def test_references_name_a_body_and_an_element_in_its_own_numbering(tmp_path):
    import pytest

    from brepmatch.errors import BadInputError
    from brepmatch.transfer.refs import resolve

    bracket, block = parts.box_with_holes(), parts.filleted_chamfered_block()
    paths = []
    for k, block_at in enumerate((_at(80), _at(80, 10, 5))):
        path = tmp_path / f"rig{k}.step"
        write_step_assembly(
            "Rig", [("Bracket", bracket), ("Block", block)], [(0, "bracket", _at(0)), (1, "block", block_at)], path
        )
        paths.append(path)
    old, new = load(paths[0]), load(paths[1])
    found = match(old, new)
    answers = resolve([{"body": "Rig/block", "element": "Face1"}, {"body": 0, "element": "Edge2"}], old, new, found)
    block_answer, bracket_answer = (a.to_json() for a in answers)
    # the block's first face, in the whole file's numbering after the bracket's faces
    assert block_answer["original"] == int(old.bodies[1].faces[0]) and block_answer["answer"] == "matched"
    assert block_answer["updated_body"]["instance"] == ["Rig", "block"]
    assert block_answer["updated_body_element"] == "Face1"  # the same part, only moved
    assert bracket_answer["updated_body"]["name"] == "Bracket" and bracket_answer["updated_body_element"] == "Edge2"
    for bad in ({"body": "Rig/nothing", "element": "Face1"}, {"body": 7, "element": "Face1"}):
        with pytest.raises(BadInputError, match="names no body"):
            resolve([bad], old, new, found)
    with pytest.raises(BadInputError, match="names no entity"):
        resolve([{"body": "Rig/block", "element": f"Face{len(old.bodies[1].faces) + 1}"}], old, new, found)
