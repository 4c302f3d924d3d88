"""``brepmatch freecad-update`` on a real FreeCAD document, headless through ``freecadcmd``:
a sketch on a face and a fillet on edges of the imported example bracket, updated to the
edited bracket, recompute without errors and sit on the same geometry."""

from __future__ import annotations

import json
import shutil
import subprocess
import textwrap

import numpy as np
import pytest

from brepmatch.cli.main import main
from brepmatch.features import layout, surfaces
from brepmatch.loading.part import example_pair, load
from brepmatch.methods import match
from brepmatch.transfer.refs import element_name

FREECAD = shutil.which("freecadcmd") or shutil.which("FreeCADCmd")
pytestmark = pytest.mark.skipif(
    FREECAD is None, reason="FreeCAD's freecadcmd is not installed (scripts/setup.sh --test installs it with apt)"
)

BUILD = """
import FreeCAD, Part
doc = FreeCAD.newDocument("bracket")
part = doc.addObject("Part::Feature", "Bracket")
part.Shape = Part.read({old!r})
sketch = doc.addObject("Sketcher::SketchObject", "Sketch")
sketch.Support = (part, [{face!r}])
sketch.MapMode = "FlatFace"
fillet = doc.addObject("Part::Fillet", "Fillet")
fillet.Base = part
fillet.Edges = [(int(e[4:]), 0.5, 0.5) for e in {edges!r}]
hole = doc.addObject("Part::Chamfer", "HoleChamfer")
hole.Base = part
hole.Edges = [(int({hole!r}[4:]), 0.3, 0.3)]
doc.recompute()
doc.saveAs({doc!r})
"""

CHECK = """
import json, FreeCAD
doc = FreeCAD.openDocument({doc!r})
part, fillet, sketch, hole = (doc.getObject(n) for n in ("Bracket", "Fillet", "Sketch", "HoleChamfer"))
doc.recompute()
def mid(e):
    p = e.valueAt((e.FirstParameter + e.LastParameter) / 2)
    return [p.x, p.y, p.z]
face = sketch.Support[0][1][0]
out = {{
    "errors": [o.Name for o in doc.Objects if "Invalid" in o.State or "Error" in o.State],
    "fillet_valid": fillet.Shape.isValid(),
    "fillet_edges": [mid(part.Shape.Edges[i - 1]) for i, _, _ in fillet.Edges],
    "sketch_face": face,
    "sketch_centre": list(part.Shape.getElement(face).CenterOfMass),
    "sketch_placement": list(sketch.Placement.Base),
    "chamfer_valid": hole.Shape.isValid(),
    "rim_radius": part.Shape.Edges[hole.Edges[0][0] - 1].Curve.Radius,
    "rim_centre": list(part.Shape.Edges[hole.Edges[0][0] - 1].Curve.Center),
}}
json.dump(out, open({result!r}, "w"))
"""


def _freecad(script: str, tmp_path, name: str) -> None:
    path = tmp_path / f"{name}.py"
    path.write_text(textwrap.dedent(script))
    done = subprocess.run([FREECAD, str(path)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]


def _choices():
    """Elements to reference, chosen by exact matching (an oracle independent of the learned
    matcher): the largest planar face and two line edges that did not change, and a rim circle
    of the hole that moved."""
    old, new = (load(p) for p in example_pair())
    exact = match(old, new, "exact", align=False)
    same_faces, same_edges = exact.mapping("faces"), exact.mapping("edges")
    f, code = old.features.face, old.features.surfaces.code
    planar = [i for i in same_faces if code[i] == surfaces.PLANE]
    face = max(planar, key=lambda i: f[i, layout.FACE["area"]][0])
    lines = [i for i in same_edges if old.features.edges.curves.code[i] == surfaces.LINE]
    edges = sorted(lines, key=lambda i: -old.features.edge[i, layout.EDGE["length"]][0])[:2]
    ccode = old.features.edges.curves.code
    rims = [i for i in range(len(ccode)) if ccode[i] == surfaces.CIRCLE and i not in same_edges]
    return old, element_name("faces", face), [element_name("edges", e) for e in edges], element_name("edges", rims[0])


def test_update_repoints_sketch_fillet_and_attachment(tmp_path, capsys):
    old_part, face, edges, hole = _choices()
    old_path, new_path = example_pair()
    doc, out = tmp_path / "bracket.FCStd", tmp_path / "updated.FCStd"
    _freecad(BUILD.format(old=str(old_path), face=face, edges=edges, hole=hole, doc=str(doc)), tmp_path, "build")
    before = tmp_path / "before.json"
    _freecad(CHECK.format(doc=str(doc), result=str(before)), tmp_path, "check_before")

    report = tmp_path / "report.json"
    code = main(["freecad-update", str(doc), "Bracket", str(new_path), "-o", str(out), "--report", str(report)])
    printed = capsys.readouterr()
    assert code == 0, printed.err
    assert "4/4 references re-pointed" in printed.out

    after = tmp_path / "after.json"
    _freecad(CHECK.format(doc=str(out), result=str(after)), tmp_path, "check_after")
    a, b = json.loads(before.read_text()), json.loads(after.read_text())
    assert a["errors"] == [] and b["errors"] == [] and b["fillet_valid"]
    # the fillet sits on the same (unchanged) edges, the sketch on the same face, wherever
    # the new file numbers them
    assert np.allclose(b["fillet_edges"], a["fillet_edges"], atol=1e-6)
    assert b["sketch_centre"] == pytest.approx(a["sketch_centre"], abs=1e-6)
    assert b["sketch_placement"] == pytest.approx(a["sketch_placement"], abs=1e-6)
    # the chamfer follows the moved hole's rim: same radius, a new place
    assert b["chamfer_valid"] and b["rim_radius"] == pytest.approx(a["rim_radius"], abs=1e-6)
    assert b["rim_centre"] != pytest.approx(a["rim_centre"], abs=1e-3)
    rows = json.loads(report.read_text())["references"]
    assert {r["element"] for r in rows} == {face, hole, *edges} and all(r["now"] for r in rows)
    assert any(r["now"] != [r["element"]] for r in rows)  # the new file numbers them otherwise


def test_bad_object_is_one_line_and_exit_2(tmp_path, capsys):
    old_path, new_path = example_pair()
    doc = tmp_path / "bracket.FCStd"
    _freecad(BUILD.format(old=str(old_path), face="Face1", edges=["Edge1"], hole="Edge2", doc=str(doc)), tmp_path, "b")
    code = main(["freecad-update", str(doc), "NoSuchPart", str(new_path), "-o", str(tmp_path / "o.FCStd")])
    err = capsys.readouterr().err
    assert code == 2 and "no object named 'NoSuchPart'" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o.FCStd").exists()


def test_dropped_references_save_the_document_and_exit_3(tmp_path, capsys, step_file):
    import parts

    old_path, _ = example_pair()
    doc, out = tmp_path / "bracket.FCStd", tmp_path / "o.FCStd"
    _freecad(BUILD.format(old=str(old_path), face="Face1", edges=["Edge1"], hole="Edge2", doc=str(doc)), tmp_path, "b")
    other = step_file(parts.sphere(), "ball.step")  # nothing of the bracket is in it
    code = main(["freecad-update", str(doc), "Bracket", str(other), "-o", str(out)])
    printed = capsys.readouterr()
    assert code == 3, printed.err
    assert out.exists() and "not re-pointed (dropped)" in printed.err
