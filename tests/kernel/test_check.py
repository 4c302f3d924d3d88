"""BRepCheck faults in words, and sewing as the XT builder's last repair."""

from __future__ import annotations

import numpy as np
import pytest
from OCP.BRep import BRep_Builder
from OCP.BRepBuilderAPI import BRepBuilderAPI_Copy
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox
from OCP.gp import gp_Pnt
from OCP.TopoDS import TopoDS_Shell, TopoDS_Solid, TopoDS_Vertex

from brepmatch.kernel import xt_build
from brepmatch.kernel import xt_records as R
from brepmatch.kernel.check import invalid_report
from brepmatch.kernel.topology import entity_lists
from brepmatch.loading.xt.model import XtEdge


def _faces(shape) -> list:
    return entity_lists(shape)[0]


def _solid_of(faces: list) -> TopoDS_Solid:
    b = BRep_Builder()
    shell, solid = TopoDS_Shell(), TopoDS_Solid()
    b.MakeShell(shell)
    for f in faces:
        b.Add(shell, f)
    b.MakeSolid(solid)
    b.Add(solid, shell)
    return solid


def test_a_valid_box_has_no_faults():
    assert invalid_report(BRepPrimAPI_MakeBox(1, 2, 3).Shape(), str) == []


def test_an_open_box_is_named_open():
    solid = _solid_of(_faces(BRepPrimAPI_MakeBox(1, 2, 3).Shape())[:5])
    report = invalid_report(solid, lambda s: "x")
    assert "shell: not closed" in report
    assert any("4 free edge(s)" in r for r in report)


def test_sewing_joins_faces_that_share_no_edges():
    box = BRepPrimAPI_MakeBox(10, 20, 30).Shape()
    loose = [BRepBuilderAPI_Copy(f).Shape() for f in _faces(box)]  # each face with its own edges
    out = xt_build.Built(shape=_solid_of(loose))
    out.faces = dict(enumerate(loose, start=1))
    assert not BRepCheck_Analyzer(out.shape).IsValid()
    xt_build._sewn(out, 1e-3)
    assert out.valid and BRepCheck_Analyzer(out.shape).IsValid()
    assert out.notes[-1].startswith("faces sewn at 0.001 mm")
    kept = _faces(out.shape)
    assert all(any(k.IsSame(f) for k in kept) for f in out.faces.values())  # tables follow the sewing


def test_sewing_that_cannot_close_leaves_the_build_as_it_was():
    box = BRepPrimAPI_MakeBox(10, 20, 30).Shape()
    loose = [BRepBuilderAPI_Copy(f).Shape() for f in _faces(box)[:5]]
    out = xt_build.Built(shape=_solid_of(loose))
    out.faces = dict(enumerate(loose, start=1))
    before = out.shape
    xt_build._sewn(out, 1e-3)
    assert not out.valid and out.shape is before and out.faces[1] is loose[0]


_Z, _X = np.array([0.0, 0, 1]), np.array([1.0, 0, 0])
EXACT = {
    "line": R.Line(point=np.zeros(3), direction=_X),
    "circle": R.Circle(centre=np.zeros(3), normal=_Z, x_axis=_X, radius=5.0),
    "trimmed line": R.Trimmed(basis=R.Line(point=np.zeros(3), direction=_X), parms=(0.0, 1.0)),
}


@pytest.mark.parametrize("name", sorted(EXACT))
def test_a_vertex_off_an_exact_curve_beyond_its_tolerance_is_refused(name):
    v = TopoDS_Vertex()
    BRep_Builder().MakeVertex(v, gp_Pnt(0, 0, 0), 1e-4)
    xe = XtEdge(7, EXACT[name], 1, 2)
    xt_build._check_exact(xe, [(v, 0.005)])  # within the slack: kept
    shown = name.split()[-1]
    with pytest.raises(xt_build.XtBuildError, match=f"edge 7: a vertex lies 0.5 mm off its {shown}"):
        xt_build._check_exact(xe, [(v, 0.5)])
    ours = R.Intersection(points=np.zeros((3, 3)), surfaces=[], start=None, end=None)
    xt_build._check_exact(XtEdge(7, ours, 1, 2), [(v, 0.5)])  # an approximation of ours: enlarged
