"""``brepmatch freecad-update --all`` on a FreeCAD document holding three imported bodies: a
bracket edited in place with a fillet on two of its edges, a pin moved on its own with a sketch
on its end face, and a block inside a placed container (as FreeCAD imports an assembly
instance). Each part gets its own body of the new assembly, and the references follow."""

from __future__ import annotations

import json
import shutil
import subprocess
import textwrap

import numpy as np
import parts
import pytest

from brepmatch.cli.main import main
from brepmatch.features import layout, surfaces
from brepmatch.kernel.xde import write_step_assembly
from brepmatch.loading.part import body_part, example_pair, load
from brepmatch.methods import match

FREECAD = shutil.which("freecadcmd") or shutil.which("FreeCADCmd")
pytestmark = pytest.mark.skipif(
    FREECAD is None, reason="FreeCAD's freecadcmd is not installed (scripts/setup.sh --test installs it with apt)"
)
PIN_MOVE = (10.0, 10.0, 5.0)
BLOCK_AT = (80.0, 0.0, 0.0)

BUILD = """
import FreeCAD, Part
doc = FreeCAD.newDocument("rig")
objs = {{}}
for solid in Part.read({old!r}).Solids:
    c = solid.BoundBox.Center
    label = "Block" if c.x > 60 else "Pin" if c.y > 40 else "Bracket"
    objs[label] = doc.addObject("Part::Feature", label)
    objs[label].Shape = solid
block = objs["Block"]
at = FreeCAD.Placement(FreeCAD.Vector(*{block_at!r}), FreeCAD.Rotation())
local = block.Shape.copy()
local.Placement = at.inverse().multiply(local.Placement)
block.Shape = local
container = doc.addObject("App::Part", "BlockInstance")
container.Placement = at
container.addObject(block)
def mid(e):
    p = e.valueAt((e.FirstParameter + e.LastParameter) / 2)
    return [p.x, p.y, p.z]
bracket, pin = objs["Bracket"], objs["Pin"]
names = [f"Edge{{i + 1}}" for i, e in enumerate(bracket.Shape.Edges)
         if any(sum((a - b) ** 2 for a, b in zip(mid(e), m)) < 1e-12 for m in {mids!r})]
fillet = doc.addObject("Part::Fillet", "Fillet")
fillet.Base = bracket
fillet.Edges = [(int(n[4:]), 0.5, 0.5) for n in names]
top = max(range(len(pin.Shape.Faces)), key=lambda i: pin.Shape.Faces[i].CenterOfMass.z)
sketch = doc.addObject("Sketcher::SketchObject", "Sketch")
sketch.Support = (pin, [f"Face{{top + 1}}"])
sketch.MapMode = "FlatFace"
doc.recompute()
doc.saveAs({doc!r})
"""

CHECK = """
import json, FreeCAD
doc = FreeCAD.openDocument({doc!r})
doc.recompute()
bracket, pin, fillet, sketch = (doc.getObject(n) for n in ("Bracket", "Pin", "Fillet", "Sketch"))
block = doc.getObjectsByLabel("Block")[0]
def mid(e):
    p = e.valueAt((e.FirstParameter + e.LastParameter) / 2)
    return [p.x, p.y, p.z]
g = block.Shape.copy()
g.Placement = block.getGlobalPlacement()
out = {{
    "errors": [o.Name for o in doc.Objects if "Invalid" in o.State or "Error" in o.State],
    "parts": sorted(o.Label for o in doc.Objects if o.TypeId == "Part::Feature"),
    "fillet_valid": fillet.Shape.isValid(),
    "fillet_edges": sorted(mid(bracket.Shape.Edges[i - 1]) for i, _, _ in fillet.Edges),
    "bracket_faces": len(bracket.Shape.Faces),
    "sketch_placement": list(sketch.Placement.Base),
    "block_box": [g.BoundBox.XMin, g.BoundBox.YMin, g.BoundBox.ZMin, g.BoundBox.XMax, g.BoundBox.YMax, g.BoundBox.ZMax],
    "block_in_container": [p.Name for p in block.InList],
}}
json.dump(out, open({result!r}, "w"))
"""


def _at(x: float, y: float = 0.0, z: float = 0.0) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def _freecad(script: str, tmp_path, name: str) -> dict | None:
    path, result = tmp_path / f"{name}.py", tmp_path / f"{name}.json"
    path.write_text(textwrap.dedent(script).replace("RESULT", str(result)))
    done = subprocess.run([FREECAD, str(path)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(result.read_text()) if result.exists() else None


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    """The old and new assemblies, and the midpoints of two bracket edges the edit keeps."""
    tmp = tmp_path_factory.mktemp("rig")
    v1, v2 = (load(p).shape for p in example_pair())
    old, new = tmp / "old.step", tmp / "new.step"
    for path, bracket, pin_at in ((old, v1, _at(0, 60)), (new, v2, _at(PIN_MOVE[0], 60 + PIN_MOVE[1], PIN_MOVE[2]))):
        write_step_assembly(
            "Rig",
            [("Bracket", bracket), ("Pin", parts.cylinder()), ("Block", parts.box())],
            [(0, "bracket", _at(0)), (1, "pin", pin_at), (2, "block", _at(*BLOCK_AT))],
            path,
        )
    a = load(old)
    k = next(i for i, b in enumerate(a.bodies) if b.name == "Bracket")
    bracket = body_part(a, k).part
    kept = match(load(example_pair()[0]), load(example_pair()[1]), "exact", align=False).mapping("edges")
    lines = [i for i in kept if bracket.features.edges.curves.code[i] == surfaces.LINE]
    lines = sorted(lines, key=lambda i: -bracket.features.edge[i, layout.EDGE["length"]][0])[:2]
    mids = [bracket.features.edges.mid[i].tolist() for i in lines]
    return tmp, old, new, mids


def test_every_imported_body_follows_its_own_body(rig, capsys):
    tmp, old, new, mids = rig
    doc, out, report = tmp / "rig.FCStd", tmp / "updated.FCStd", tmp / "report.json"
    _freecad(BUILD.format(old=str(old), block_at=BLOCK_AT, mids=mids, doc=str(doc)), tmp, "build")
    before = _freecad(CHECK.format(doc=str(doc), result=str(tmp / "before.json")), tmp, "before")
    assert before["errors"] == [] and len(before["fillet_edges"]) == 2

    code = main(["freecad-update", str(doc), "--all", str(new), "-o", str(out), "--report", str(report)])
    printed = capsys.readouterr()
    assert code == 0, printed.err
    assert "3/3 references re-pointed" in printed.out
    assert "Pin: updated (moved" in printed.out and "Block: updated (unchanged" in printed.out

    after = _freecad(CHECK.format(doc=str(out), result=str(tmp / "after.json")), tmp, "after")
    assert after["errors"] == [] and after["fillet_valid"]
    assert after["parts"] == ["Block", "Bracket", "Pin"]  # nothing added: every body has its part
    assert np.allclose(after["fillet_edges"], before["fillet_edges"], atol=1e-6)  # the kept edges
    assert after["bracket_faces"] != before["bracket_faces"]  # the bracket is the edited one
    moved = np.array(before["sketch_placement"]) + PIN_MOVE
    assert after["sketch_placement"] == pytest.approx(moved.tolist(), abs=1e-6)  # with the pin
    assert after["block_box"] == pytest.approx(before["block_box"], abs=1e-6)  # where it was
    assert after["block_in_container"] == ["BlockInstance"]
    rows = json.loads(report.read_text())
    assert {o["label"]: o["now"] for o in rows["objects"]} == {
        "Bracket": "updated",
        "Pin": "updated",
        "Block": "updated",
    }


def test_a_part_missing_from_the_new_file_is_left_and_exit_3(rig, tmp_path, capsys, step_file):
    tmp, old, _, mids = rig
    doc, out = tmp_path / "rig.FCStd", tmp_path / "o.FCStd"
    _freecad(BUILD.format(old=str(old), block_at=BLOCK_AT, mids=mids, doc=str(doc)), tmp_path, "build")
    only_pin = step_file(parts.cylinder(), "pin.step")  # the pin, unmoved: bracket and block are gone
    code = main(["freecad-update", str(doc), "Bracket", "Pin", str(only_pin), "-o", str(out)])
    printed = capsys.readouterr()
    assert code == 3, printed.err
    assert "Bracket left as it was: its body is not in the new file" in printed.err
    assert out.exists()


def test_objects_or_all_not_both(rig, capsys):
    tmp, _, new, _ = rig
    code = main(["freecad-update", str(tmp / "x.FCStd"), "Pin", str(new), "--all", "-o", str(tmp / "o.FCStd")])
    assert code == 2 and "not both" in capsys.readouterr().err
    code = main(["freecad-update", str(tmp / "x.FCStd"), str(new), "-o", str(tmp / "o.FCStd")])
    assert code == 2 and "not both" in capsys.readouterr().err
