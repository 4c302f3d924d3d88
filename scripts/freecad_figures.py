"""Before/after screenshots of ``brepmatch freecad-update`` for the README.

    python scripts/freecad_figures.py [--out docs/figures]

Builds a FreeCAD document with the example bracket imported, a 2 mm fillet on its two top
edges and a sketch (a rectangle) on its largest face, updates it to the edited bracket (the
hole moved, a fillet added) with ``brepmatch freecad-update``, and screenshots both documents
in FreeCAD's GUI under ``xvfb-run``. Needs ``freecadcmd``, ``freecad`` and ``xvfb-run``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

from brepmatch.cli.main import main as brepmatch
from brepmatch.features import layout, surfaces
from brepmatch.loading.part import example_pair, load
from brepmatch.methods import match
from brepmatch.transfer.refs import element_name

BUILD = """
import FreeCAD, Part
doc = FreeCAD.newDocument("bracket")
part = doc.addObject("Part::Feature", "Bracket")
part.Shape = Part.read({old!r})
fillet = doc.addObject("Part::Fillet", "Fillet")
fillet.Base = part
fillet.Edges = [(int(e[4:]), 2.0, 2.0) for e in {edges!r}]
sketch = doc.addObject("Sketcher::SketchObject", "Sketch")
sketch.Support = (part, [{face!r}])
sketch.MapMode = "FlatFace"
V = FreeCAD.Vector
c = sketch.getGlobalPlacement().inverse().multVec(part.Shape.getElement({face!r}).CenterOfMass)
pts = [c + V(-8, -5, 0), c + V(8, -5, 0), c + V(8, 5, 0), c + V(-8, 5, 0)]
for a, b in zip(pts, pts[1:] + pts[:1]):
    sketch.addGeometry(Part.LineSegment(a, b))
doc.recompute()
doc.saveAs({doc!r})
"""

SHOT = """
import os, FreeCAD, FreeCADGui
from PySide import QtCore
doc = FreeCAD.openDocument({doc!r})
def shoot():
    gdoc = FreeCADGui.getDocument(doc.Name)
    for o in doc.Objects:
        gdoc.getObject(o.Name).Visibility = o.Name in ("Fillet", "Sketch")
    gdoc.getObject("Fillet").ShapeColor = (0.55, 0.7, 0.9)
    gdoc.getObject("Sketch").LineColor = (0.85, 0.1, 0.1)
    gdoc.getObject("Sketch").LineWidth = 4.0
    FreeCADGui.updateGui()
    view = gdoc.activeView()
    view.viewIsometric()
    view.fitAll()
    FreeCADGui.updateGui()
    view.saveImage({png!r}, 700, 500, "White")
    os._exit(0)
QtCore.QTimer.singleShot(1500, shoot)
"""


def _elements() -> tuple[str, list[str]]:
    """The largest unchanged planar face of the vertical plate that faces the isometric view
    (+x), and the two highest unchanged line edges (by exact matching, so the figure shows
    references whose right answer is plain)."""
    old, new = (load(p) for p in example_pair())
    same = match(old, new, "exact", align=False)
    f, e = old.features.face, old.features.edge
    faces = [i for i in same.mapping("faces") if old.features.surfaces.code[i] == surfaces.PLANE]
    faces = [i for i in faces if abs(f[i, layout.FACE["axis"]][0]) > 0.9]
    face = max(faces, key=lambda i: (f[i, layout.FACE["centroid"]][0], f[i, layout.FACE["area"]][0]))
    lines = [i for i in same.mapping("edges") if old.features.edges.curves.code[i] == surfaces.LINE]
    top = sorted(lines, key=lambda i: (-e[i, layout.EDGE["centroid"]][2], -e[i, layout.EDGE["length"]][0]))[:2]
    return element_name("faces", face), [element_name("edges", i) for i in top]


def _run(cmd: list[str], tmp: Path, name: str, script: str) -> None:
    path = tmp / f"{name}.py"
    path.write_text(textwrap.dedent(script))
    env = {**os.environ, "QTWEBENGINE_CHROMIUM_FLAGS": "--no-sandbox"}
    subprocess.run([*cmd, str(path)], check=True, capture_output=True, timeout=300, env=env)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/figures")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    face, edges = _elements()
    old, new = example_pair()
    gui = ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", "freecad"]
    with tempfile.TemporaryDirectory() as t:
        tmp = Path(t)
        doc, updated = tmp / "bracket.FCStd", tmp / "updated.FCStd"
        _run(["freecadcmd"], tmp, "build", BUILD.format(old=str(old), edges=edges, face=face, doc=str(doc)))
        report = tmp / "report.json"
        if brepmatch(["freecad-update", str(doc), "Bracket", str(new), "-o", str(updated), "--report", str(report)]):
            sys.exit("freecad-update failed")
        for r in json.loads(report.read_text())["references"]:
            print(f"  {r['object']}.{r['property']}: {r['element']} -> {', '.join(r['now']) or '-'} ({r['answer']})")
        for d, png in ((doc, out / "freecad_before.png"), (updated, out / "freecad_after.png")):
            _run(gui, tmp, f"shot_{png.stem}", SHOT.format(doc=str(d), png=str(png.resolve())))
            print(f"wrote {png}")


if __name__ == "__main__":
    main()
