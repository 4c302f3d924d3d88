"""Small procedural parts built with the kernel, for tests (no corpus needed)."""

from __future__ import annotations

import numpy as np
from OCP.BOPAlgo import BOPAlgo_Builder
from OCP.BRep import BRep_Builder
from OCP.BRepAdaptor import BRepAdaptor_Curve
from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut
from OCP.BRepFilletAPI import BRepFilletAPI_MakeChamfer, BRepFilletAPI_MakeFillet
from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox, BRepPrimAPI_MakeCone, BRepPrimAPI_MakeCylinder, BRepPrimAPI_MakeSphere
from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS, TopoDS_Compound

from brepmatch.loading.part import from_shape
from brepmatch.synthesis.variation import truth


def box(x=30.0, y=20.0, z=10.0):
    return BRepPrimAPI_MakeBox(x, y, z).Shape()


def cylinder(r=5.0, h=12.0):
    return BRepPrimAPI_MakeCylinder(r, h).Shape()


def sphere(r=5.0):
    return BRepPrimAPI_MakeSphere(r).Shape()


def hole(shape, x, y, r, z0=-1.0, h=100.0):
    tool = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(x, y, z0), gp_Dir(0, 0, 1)), r, h).Shape()
    return BRepAlgoAPI_Cut(shape, tool).Shape()


def box_with_holes():
    s = box(40.0, 30.0, 8.0)
    for x, y, r in ((10.0, 10.0, 3.0), (30.0, 10.0, 2.0), (20.0, 22.0, 4.0)):
        s = hole(s, x, y, r)
    return s


def edges_of(shape):
    out = []
    ex = TopExp_Explorer(shape, TopAbs_EDGE)
    while ex.More():
        e = TopoDS.Edge(ex.Current())
        if not any(e.IsSame(o) for o in out):
            out.append(e)
        ex.Next()
    return out


def faces_of(shape):
    out = []
    ex = TopExp_Explorer(shape, TopAbs_FACE)
    while ex.More():
        out.append(TopoDS.Face(ex.Current()))
        ex.Next()
    return out


def edge_at(shape, x, y, z, tol=1e-6):
    """The edge whose midpoint is (x, y, z)."""
    for e in edges_of(shape):
        c = BRepAdaptor_Curve(e)
        p = c.Value(0.5 * (c.FirstParameter() + c.LastParameter()))
        if abs(p.X() - x) < tol and abs(p.Y() - y) < tol and abs(p.Z() - z) < tol:
            return e
    raise LookupError((x, y, z))


def filleted_chamfered_block():
    s = box(30.0, 20.0, 10.0)
    mk = BRepFilletAPI_MakeFillet(s)
    mk.Add(2.0, edge_at(s, 15.0, 0.0, 10.0))
    s = mk.Shape()
    ch = BRepFilletAPI_MakeChamfer(s)
    ch.Add(1.5, edge_at(s, 30.0, 20.0, 5.0))
    return ch.Shape()


def multi_solid():
    comp = TopoDS_Compound()
    b = BRep_Builder()
    b.MakeCompound(comp)
    b.Add(comp, box(10.0, 10.0, 10.0))
    b.Add(comp, BRepPrimAPI_MakeBox(gp_Pnt(20.0, 0.0, 0.0), 5.0, 5.0, 5.0).Shape())
    b.Add(comp, BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(40.0, 0.0, 0.0), gp_Dir(0, 0, 1)), 3.0, 6.0).Shape())
    return comp


def solids_sharing_a_face():
    """Two 10 mm cubes side by side as one non-manifold compound: two solids, one face between them."""
    builder = BOPAlgo_Builder()
    builder.AddArgument(BRepPrimAPI_MakeBox(10, 10, 10).Shape())
    builder.AddArgument(BRepPrimAPI_MakeBox(gp_Pnt(10, 0, 0), 10, 10, 10).Shape())
    builder.Perform()
    return builder.Shape()


def stepped_plate(places, r=2.0):
    """A 90 x 60 plate 8 mm thick, 4 mm from x = 60 on, with through holes of radius ``r`` at
    ``places`` (x, y)."""
    s = BRepAlgoAPI_Cut(box(90.0, 60.0, 8.0), BRepPrimAPI_MakeBox(gp_Pnt(60.0, -1.0, 4.0), 40.0, 62.0, 10.0).Shape())
    s = s.Shape()
    for x, y in places:
        s = hole(s, x, y, r)
    return s


def placed_solids():
    """A filleted block, two placed instances of one holed box (one shape, two locations) and
    a sphere, in one compound."""
    from OCP.gp import gp_Ax1, gp_Trsf, gp_Vec  # only this part places shapes
    from OCP.TopLoc import TopLoc_Location

    comp = TopoDS_Compound()
    b = BRep_Builder()
    b.MakeCompound(comp)
    b.Add(comp, filleted_chamfered_block())
    holed = box_with_holes()
    for x, turn in ((60.0, 0.0), (120.0, 0.7)):
        t = gp_Trsf()
        t.SetRotation(gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), turn)
        t.SetTranslationPart(gp_Vec(x, 5.0, 2.0))
        b.Add(comp, holed.Moved(TopLoc_Location(t)))
    b.Add(comp, BRepPrimAPI_MakeSphere(gp_Pnt(0.0, 80.0, 0.0), 4.0).Shape())
    return comp


def freeform_beside_a_far_box():
    """A cylinder stretched by 2e-4 along x (free-form, 1 µm off a circular one: recognised
    as a cylinder only within a tolerance far above its own size's) and a box 500 mm away."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_GTransform  # only this part stretches a shape
    from OCP.gp import gp_GTrsf, gp_Mat, gp_XYZ

    g = gp_GTrsf()
    g.SetVectorialPart(gp_Mat(1.0002, 0, 0, 0, 1, 0, 0, 0, 1))
    g.SetTranslationPart(gp_XYZ(0, 0, 0))
    stretched = BRepBuilderAPI_GTransform(cylinder(), g, True).Shape()
    comp = TopoDS_Compound()
    b = BRep_Builder()
    b.MakeCompound(comp)
    b.Add(comp, stretched)
    b.Add(comp, BRepPrimAPI_MakeBox(gp_Pnt(500.0, 0.0, 0.0), 10.0, 10.0, 10.0).Shape())
    return comp


def single_face_sheet():
    return faces_of(box(10.0, 10.0, 10.0))[0]


def slotted_block():
    """A 60 × 20 × 20 block with a 20 mm wide, 15 mm deep slot across its top: two coplanar
    top faces, one on either side of the slot."""
    slot = BRepPrimAPI_MakeBox(gp_Pnt(20.0, -1.0, 5.0), 20.0, 22.0, 30.0).Shape()
    return BRepAlgoAPI_Cut(box(60.0, 20.0, 20.0), slot).Shape()


def slot_cut_pair():
    """A 60 × 40 × 20 block, and the block with a 10 mm slot across its top: the top face and
    its two long top edges are each cut in two; the front and back faces are notched."""
    block = box(60.0, 40.0, 20.0)
    slot = BRepPrimAPI_MakeBox(gp_Pnt(25, -1, 15), 10.0, 42.0, 10.0).Shape()
    return block, BRepAlgoAPI_Cut(block, slot).Shape()


def top_faces(part, z: float = 20.0) -> list[int]:
    """Indices of a loaded part's planar faces at height ``z`` facing up."""
    from brepmatch.features import layout

    f = part.features.face
    up = f[:, layout.FACE["axis"]][:, 2] > 0.99
    return [i for i in range(len(f)) if up[i] and abs(f[i, layout.FACE["centroid"]][2] - z) < 1e-6]


def history_truth(src, hist, shape):
    """(updated part, {kind: {original: truth row}}) of ``shape`` made from part ``src`` with
    history ``hist``, both parts indexed as built (no STEP round trip)."""
    kinds = ("faces", "edges", "vertices")
    up = from_shape(shape)
    ident = {k: np.arange(src.counts()[k]) for k in kinds}
    identu = {k: np.arange(up.counts()[k]) for k in kinds}
    rows = truth(src, up, hist, ident, identu)
    return up, {k: {r["original"]: r for r in rows[k]} for k in kinds}


def _tool_cylinder(x, y, z0, r, h):
    return BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(x, y, z0), gp_Dir(0, 0, 1)), r, h).Shape()


def counterbored(shape, x, y, r, big, depth, top):
    """A through hole of radius ``r`` with a counterbore of radius ``big``, ``depth`` deep from
    the face at z = ``top``."""
    s = hole(shape, x, y, r)
    return BRepAlgoAPI_Cut(s, _tool_cylinder(x, y, top - depth, big, depth + 1.0)).Shape()


def countersunk(shape, x, y, r, big, top):
    """A through hole of radius ``r`` with a 90-degree countersink of radius ``big`` at z = ``top``."""
    s = hole(shape, x, y, r)
    h = big - r
    cone = BRepPrimAPI_MakeCone(gp_Ax2(gp_Pnt(x, y, top - h), gp_Dir(0, 0, 1)), r, big + 1.0, h + 1.0).Shape()
    return BRepAlgoAPI_Cut(s, cone).Shape()


def blind(shape, x, y, r, depth, top, point=False):
    """A blind hole of radius ``r``, ``depth`` deep from z = ``top``: flat-bottomed, or with a
    90-degree drill point below that depth when ``point``."""
    s = BRepAlgoAPI_Cut(shape, _tool_cylinder(x, y, top - depth, r, depth + 1.0)).Shape()
    if point:
        cone = BRepPrimAPI_MakeCone(gp_Ax2(gp_Pnt(x, y, top - depth), gp_Dir(0, 0, -1)), r, 0.0, r).Shape()
        s = BRepAlgoAPI_Cut(s, cone).Shape()
    return s


def flange(holes=6, pitch_deg=None, ring=20.0, r=2.0):
    """A disc (radius 30, 6 thick) with a central bore (radius 8) and ``holes`` holes of radius
    ``r`` on a circle of radius ``ring``, ``pitch_deg`` apart (default: a full ring)."""
    s = hole(BRepPrimAPI_MakeCylinder(30.0, 6.0).Shape(), 0.0, 0.0, 8.0)
    step = np.radians(pitch_deg if pitch_deg is not None else 360.0 / holes)
    for k in range(holes):
        s = hole(s, ring * np.cos(k * step), ring * np.sin(k * step), r)
    return s


def stadium_slot(shape, x0, x1, y, r, z0=-1.0, h=100.0, along_y=False):
    """``shape`` with a through slot of width 2 ``r`` from x0 to x1 along y = ``y``, its ends
    half cylinders (a milled slot); ``along_y``: the slot runs from y = x0 to x1 along x = ``y``."""
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Fuse  # only this part needs it

    if along_y:
        tool = BRepPrimAPI_MakeBox(gp_Pnt(y - r, x0, z0), 2 * r, x1 - x0, h).Shape()
        ends = [(y, x0), (y, x1)]
    else:
        tool = BRepPrimAPI_MakeBox(gp_Pnt(x0, y - r, z0), x1 - x0, 2 * r, h).Shape()
        ends = [(x0, y), (x1, y)]
    for x, yy in ends:
        tool = BRepAlgoAPI_Fuse(tool, _tool_cylinder(x, yy, z0, r, h)).Shape()
    return BRepAlgoAPI_Cut(shape, tool).Shape()


def inner_fillet_block():
    """An L-shaped block (a 30 x 20 x 20 box less its upper front quarter) with a 3 mm fillet on
    the inside corner: a concave, internal cylinder that is no hole."""
    corner = BRepPrimAPI_MakeBox(gp_Pnt(-1, -1, 10), 32.0, 11.0, 11.0).Shape()
    s = BRepAlgoAPI_Cut(box(30.0, 20.0, 20.0), corner).Shape()
    fillet = BRepFilletAPI_MakeFillet(s)
    fillet.Add(3.0, edge_at(s, 15.0, 10.0, 10.0))
    return fillet.Shape()


def blind_stadium_slot(shape, x0, x1, y, r, depth, top):
    """``shape`` with a slot like :func:`stadium_slot`, ``depth`` deep from z = ``top``."""
    return stadium_slot(shape, x0, x1, y, r, z0=top - depth, h=depth + 1.0)


def bossed_plate():
    """A 60 x 40 x 5 plate with a boss of radius 4, 6 high, on its top at (15, 20), and one of
    radius 5, 8 high, with a through hole of radius 2, at (40, 20)."""
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Fuse  # only this part needs it

    s = box(60.0, 40.0, 5.0)
    for x, r, h in ((15.0, 4.0, 6.0), (40.0, 5.0, 8.0)):
        s = BRepAlgoAPI_Fuse(s, _tool_cylinder(x, 20.0, 5.0, r, h)).Shape()
    return hole(s, 40.0, 20.0, 2.0)


def pocketed_plate(corner=2.0):
    """A 60 x 40 x 10 plate with a 30 x 20 pocket 4 deep in its top (x 15..45, y 10..30), its
    four corners filleted with radius ``corner`` (none for 0)."""
    s = BRepAlgoAPI_Cut(box(60.0, 40.0, 10.0), BRepPrimAPI_MakeBox(gp_Pnt(15, 10, 6), 30.0, 20.0, 5.0).Shape()).Shape()
    if corner:
        mk = BRepFilletAPI_MakeFillet(s)
        for x, y in ((15.0, 10.0), (45.0, 10.0), (15.0, 30.0), (45.0, 30.0)):
            mk.Add(corner, edge_at(s, x, y, 8.0))
        s = mk.Shape()
    return s


def fuse_bosses(shape, places, r, h, z):
    """``shape`` with a boss of radius ``r`` and height ``h`` standing at each (x, y) of ``places``
    on its face at z = ``z``."""
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Fuse  # only this part needs it

    for x, y in places:
        shape = BRepAlgoAPI_Fuse(shape, _tool_cylinder(x, y, z, r, h)).Shape()
    return shape
