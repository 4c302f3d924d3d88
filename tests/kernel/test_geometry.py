"""``kernel.geometry.inside_face`` on periodic surfaces whose face range straddles the seam of
the parametrisation (a cylinder in u, a torus in u and v): the projection returns the parameter
one period away, the test must not be fooled by it."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
from OCP.Geom import Geom_CylindricalSurface, Geom_ToroidalSurface
from OCP.gp import gp_Ax3, gp_Dir, gp_Pnt

from brepmatch.kernel.geometry import inside_face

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
