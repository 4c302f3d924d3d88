"""``kernel.geometry.inside_face`` on periodic surfaces whose face range straddles the seam of
the parametrisation (a cylinder in u, a torus in u and v): the projection returns the parameter
one period away, the test must not be fooled by it."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from OCP.BRep import BRep_Tool
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
from OCP.BRepGProp import BRepGProp
from OCP.Geom import Geom_CylindricalSurface, Geom_ToroidalSurface
from OCP.gp import gp_Ax3, gp_Dir, gp_Pnt
from OCP.GProp import GProp_GProps

from brepmatch.kernel import ops
from brepmatch.kernel.geometry import common_area, inside_face
from brepmatch.kernel.topology import entity_lists

R = 5.0


def _strip(u0: float, u1: float):
    """A cylinder face (radius 5 mm about z, 0 ≤ z ≤ 10) over angles u0..u1 rad."""
    surface = Geom_CylindricalSurface(gp_Ax3(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), R)
    return BRepBuilderAPI_MakeFace(surface, u0, u1, 0.0, 10.0, 1e-7).Face()


def _at(u: float, z: float) -> np.ndarray:
    return np.array([[R * math.cos(u), R * math.sin(u), z]])


@settings(max_examples=40, deadline=None)
@given(u=st.floats(-0.95, 0.95), z=st.floats(0.5, 9.5))
def test_points_of_a_face_across_the_seam_are_inside(u, z):
    assert inside_face(_strip(-1.0, 1.0), _at(u, z), 1e-4).all()


@settings(max_examples=40, deadline=None)
@given(u=st.floats(1.1, 2 * math.pi - 1.1), z=st.floats(0.5, 9.5))
def test_points_elsewhere_on_the_cylinder_are_outside(u, z):
    assert not inside_face(_strip(-1.0, 1.0), _at(u, z), 1e-4).any()


def test_points_off_the_surface_are_outside():
    pts = _at(0.0, 5.0) * 1.01  # 0.05 mm outside the cylinder
    assert not inside_face(_strip(-1.0, 1.0), pts, 1e-3).any()
    assert inside_face(_strip(-1.0, 1.0), pts, 0.1).all()


def _torus_patch():
    """A torus face (radii 10 and 3 mm about z) over both angles -1..1 rad: across both seams."""
    surface = Geom_ToroidalSurface(gp_Ax3(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), 10.0, 3.0)
    return BRepBuilderAPI_MakeFace(surface, -1.0, 1.0, -1.0, 1.0, 1e-7).Face()


def _on_torus(u: float, v: float) -> np.ndarray:
    r = 10.0 + 3.0 * math.cos(v)
    return np.array([[r * math.cos(u), r * math.sin(u), 3.0 * math.sin(v)]])


@settings(max_examples=40, deadline=None)
@given(u=st.floats(-0.95, 0.95), v=st.floats(-0.95, 0.95))
def test_points_of_a_torus_patch_across_both_seams_are_inside(u, v):
    assert inside_face(_torus_patch(), _on_torus(u, v), 1e-4).all()


@settings(max_examples=40, deadline=None)
@given(u=st.floats(-0.95, 0.95), v=st.floats(1.1, 2 * math.pi - 1.1))
def test_points_of_the_torus_beyond_the_patch_are_outside(u, v):
    assert not inside_face(_torus_patch(), _on_torus(u, v), 1e-4).any()


def _top_face(origin, size):
    """The face of a box at its top, z = origin z + size z."""
    faces, _, _ = entity_lists(ops.box(origin, size))
    top = origin[2] + size[2]
    return next(f for f in faces if abs(_face_z(f) - top) < 1e-9)


def _face_z(face) -> float:
    props = GProp_GProps()
    BRepGProp.SurfaceProperties_s(face, props)
    return props.CentreOfMass().Z()


def _tolerances(face) -> list[float]:
    _, edges, vertices = entity_lists(face)
    return [BRep_Tool.Tolerance_s(e) for e in edges] + [BRep_Tool.Tolerance_s(v) for v in vertices]


@pytest.mark.parametrize("gap", [0.0, 5e-8, 2e-7])
def test_common_area_leaves_both_faces_as_they_were(gap):
    """A boolean may raise its arguments' tolerances (two faces 5e-8 mm apart: the second's edges
    went from 1e-7 to 1.5e-7 mm), and a second call on the same faces then answers differently:
    the overlap seeds of one pair changed between two runs of ``match`` on the same parts."""
    a = _top_face((0, 0, 0), (10, 10, 10))
    b = _top_face((3, 2.5, 0), (10, 5, 10 + gap))
    before = (_tolerances(a), _tolerances(b))
    first = common_area(a, b)
    assert (_tolerances(a), _tolerances(b)) == before
    assert common_area(a, b) == first and first == pytest.approx(35.0)


@pytest.mark.parametrize("gap", [1e-6, 1e-5, 1e-4])
def test_common_area_within_the_fuzzy_distance_counts_the_overlap(gap):
    a = _top_face((0, 0, 0), (10, 10, 10))
    b = _top_face((3, 2.5, 0), (10, 5, 10 + gap))
    assert common_area(a, b) == 0.0  # the kernel's confusion distance is 1e-7 mm
    assert common_area(a, b, fuzzy=1e-3) == pytest.approx(35.0, rel=1e-6)
