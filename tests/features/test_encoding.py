"""Features depend on geometry, not on how it is written: B-spline conversions and IGES trips."""

from __future__ import annotations

import numpy as np
import parts
import pytest
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge
from OCP.BRepPrimAPI import BRepPrimAPI_MakeCone
from OCP.gp import gp_Ax2, gp_Circ, gp_Dir, gp_Pnt
from OCP.TopoDS import TopoDS

from brepmatch.features import layout
from brepmatch.kernel.geometry import CURVE_TYPES, SURFACE_TYPES, curve_data, well_determined
from brepmatch.kernel.placement import iges_round_trip, nurbs_converted
from brepmatch.kernel.topology import entity_lists
from brepmatch.loading.part import from_shape
from brepmatch.matching.exact import exact_match

KINDS = ("faces", "edges", "vertices")


SHAPES = {
    "fillets": parts.filleted_chamfered_block,
    "holes": parts.box_with_holes,
    "slots": parts.slotted_block,
    "sphere": parts.sphere,
    "cone": lambda: BRepPrimAPI_MakeCone(5.0, 2.0, 8.0).Shape(),
}
#: columns a B-spline conversion leaves alone (areas and moments are integrated over the
#: parameter-space boundary, which the conversion approximates; see matching.exact)
FACE_COLUMNS = ("surface", "axis", "origin", "radius", "angle", "reversed", "perimeter", "loops", "coedges")
EDGE_COLUMNS = tuple(c.name for c in layout.EDGE.columns)


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_nurbs_conversion_keeps_the_features(name):
    shape = SHAPES[name]()
    p = from_shape(shape)
    converted, image = nurbs_converted(shape)
    q = from_shape(converted)
    assert all(image(f).IsSame(g) for f, g in zip(p.index.faces, q.index.faces))  # same order
    assert (q.features.surfaces.native == SURFACE_TYPES.index("bspline")).all()
    assert (q.features.surfaces.code == p.features.surfaces.code).all()
    assert (q.features.edges.curves.code == p.features.edges.curves.code).all()
    described = q.describe()
    assert all(f["written_as"] == "bspline" for f in described["faces"])
    assert not any("written_as" in f for f in p.describe()["faces"])
    size = p.size()
    for col in FACE_COLUMNS:
        s = layout.FACE[col]
        assert np.allclose(p.features.face[:, s], q.features.face[:, s], atol=1e-7 * size), col
    # curved faces' boxes take their inside grid samples, at other parameters once converted:
    # equal up to the sag over one grid cell
    bbox = layout.FACE["bbox"]
    assert np.allclose(p.features.face[:, bbox], q.features.face[:, bbox], atol=0.01 * size)
    for col in EDGE_COLUMNS:
        s = layout.EDGE[col]
        assert np.allclose(p.features.edge[:, s], q.features.edge[:, s], atol=1e-7 * size), col


@pytest.mark.parametrize("name", sorted(SHAPES) + ["torus"])
def test_nurbs_converted_part_matches_itself_exactly(name):
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeTorus

    shape = BRepPrimAPI_MakeTorus(10.0, 3.0).Shape() if name == "torus" else SHAPES[name]()
    p = from_shape(shape)
    q = from_shape(nurbs_converted(shape)[0])
    got = exact_match(p, q)
    for kind in KINDS:
        assert got.mapping(kind) == {i: i for i in range(p.counts()[kind])}, kind


def test_iges_round_trip_matches_exactly_and_finds_the_ellipse():
    """A slanted cut makes an elliptic edge; IGES writes it as a B-spline, read back as an ellipse."""
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox

    tool = BRepPrimAPI_MakeBox(gp_Ax2(gp_Pnt(-20, -20, 6), gp_Dir(0.3, 0, 1)), 60, 60, 30).Shape()
    shape = BRepAlgoAPI_Cut(parts.cylinder(5.0, 12.0), tool).Shape()
    p = from_shape(shape)
    q = from_shape(iges_round_trip(shape))
    ellipse = CURVE_TYPES.index("ellipse")
    assert (p.features.edges.curves.code == ellipse).sum() == 1
    assert (q.features.edges.curves.code == ellipse).sum() == 1
    got = exact_match(p, q)
    for kind in KINDS:
        assert len(got.of(kind)) == p.counts()[kind] == q.counts()[kind], kind


@pytest.mark.parametrize(("radius", "length", "kept"), [(5.0, 7.85, True), (0.5, 0.785, True), (1e5, 5.0, False)])
def test_a_recognised_arc_is_kept_only_where_it_bends_enough_to_fix_its_radius(radius, length, kept):
    """A B-spline arc is described as its circle only when the arc leaves its chord by ten
    tolerances or more: a 5 mm piece of a 100 m circle fits many circles equally well, whose
    centres would differ between two encodings of the same edge."""
    circle = gp_Circ(gp_Ax2(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), radius)
    converted, _ = nurbs_converted(BRepBuilderAPI_MakeEdge(circle, 0.0, length / radius).Edge())
    edge = TopoDS.Edge(entity_lists(converted)[1][0])
    got = curve_data([edge], np.array([False]), tol=1e-3)
    assert CURVE_TYPES[int(got.native[0])] == "bspline"
    assert (CURVE_TYPES[int(got.code[0])] == "circle") == kept
    assert well_determined(length, radius, 1e-3) == kept
    if kept:
        assert abs(got.radii[0, 0] - radius) < 1e-6 * max(radius, 1.0)
