"""Rebuild the bundled example pair: an L-bracket, then the same bracket with one hole moved and
the inside corner filleted. Run: python examples/make_example_pair.py (writes into the package)."""

from __future__ import annotations

from pathlib import Path

from OCP.BRepAdaptor import BRepAdaptor_Curve
from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut, BRepAlgoAPI_Fuse
from OCP.BRepFilletAPI import BRepFilletAPI_MakeFillet
from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox, BRepPrimAPI_MakeCylinder
from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt
from OCP.TopAbs import TopAbs_EDGE
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS

from brepmatch.kernel.io import write_step

OUT = Path(__file__).resolve().parent.parent / "src" / "brepmatch" / "examples"


def bracket(hole_x: float, fillet: bool):
    base = BRepPrimAPI_MakeBox(60.0, 40.0, 5.0).Shape()
    wall = BRepPrimAPI_MakeBox(gp_Pnt(0, 0, 0), 5.0, 40.0, 40.0).Shape()
    body = BRepAlgoAPI_Fuse(base, wall).Shape()
    from OCP.ShapeUpgrade import ShapeUpgrade_UnifySameDomain

    unify = ShapeUpgrade_UnifySameDomain(body, True, True, True)
    unify.Build()
    body = unify.Shape()
    if fillet:
        mk = BRepFilletAPI_MakeFillet(body)
        ex = TopExp_Explorer(body, TopAbs_EDGE)
        while ex.More():
            e = TopoDS.Edge(ex.Current())
            c = BRepAdaptor_Curve(e)
            p = c.Value(0.5 * (c.FirstParameter() + c.LastParameter()))
            if abs(p.X() - 5.0) < 1e-6 and abs(p.Z() - 5.0) < 1e-6:  # inside corner, along y
                mk.Add(4.0, e)
            ex.Next()
        body = mk.Shape()
    for x, y in ((hole_x, 12.0), (40.0, 28.0)):
        hole = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(x, y, -1.0), gp_Dir(0, 0, 1)), 3.0, 7.0).Shape()
        body = BRepAlgoAPI_Cut(body, hole).Shape()
    slot = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(-1.0, 20.0, 25.0), gp_Dir(1, 0, 0)), 4.0, 7.0).Shape()
    return BRepAlgoAPI_Cut(body, slot).Shape()


if __name__ == "__main__":
    OUT.mkdir(parents=True, exist_ok=True)
    write_step(bracket(40.0, fillet=False), OUT / "bracket_v1.step")
    write_step(bracket(46.0, fillet=True), OUT / "bracket_v2.step")
    print(f"wrote {OUT / 'bracket_v1.step'} and {OUT / 'bracket_v2.step'}")
