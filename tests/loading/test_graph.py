import numpy as np
import parts
import pytest
from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut
from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox
from OCP.gp import gp_Pnt

from brepmatch.loading.graph import CONCAVE, CONVEX, SMOOTH
from brepmatch.loading.part import from_shape, load

SHAPES = {
    "box": parts.box,
    "holes": parts.box_with_holes,
    "fillet_chamfer": parts.filleted_chamfered_block,
    "cylinder": parts.cylinder,
    "sphere": parts.sphere,
    "multi": parts.multi_solid,
}


@pytest.mark.parametrize("name", SHAPES)
def test_graph_invariants(name):
    g = from_shape(SHAPES[name]()).graph
    c = np.arange(g.n_coedges)
    assert (g.coedge_prev[g.coedge_next] == c).all()
    assert (g.coedge_loop[g.coedge_next] == g.coedge_loop).all()
    pole = g.edge_degenerate[g.coedge_edge]
    manifold = g.coedge_mate >= 0
    assert (manifold == ~pole).all()  # closed solids: every edge but a pole used twice
    m = g.coedge_mate[manifold]
    assert (g.coedge_mate[m] == c[manifold]).all()
    assert (g.coedge_edge[m] == g.coedge_edge[manifold]).all()
    # loops in a solid run so that each edge is used once in each direction
    assert (g.coedge_reversed[m] != g.coedge_reversed[manifold]).all()
    # adjacency is symmetric
    fwd = {tuple(r) for r in g.face_adjacency.tolist()}
    assert fwd == {(b, a, e) for a, b, e in fwd}
    assert (np.bincount(g.loop_face, minlength=g.n_faces) >= 1).all()
    assert g.loop_outer.sum() == g.n_faces
    # coedges run head to tail around each loop
    v = g.edge_vertices
    head = np.where(g.coedge_reversed, v[g.coedge_edge, 0], v[g.coedge_edge, 1])
    tail = np.where(g.coedge_reversed, v[g.coedge_edge, 1], v[g.coedge_edge, 0])
    assert (head == tail[g.coedge_next]).all()


def test_box_counts_and_convexity():
    g = from_shape(parts.box()).graph
    assert g.counts() == {"faces": 6, "loops": 6, "coedges": 24, "edges": 12, "vertices": 8}
    assert (g.edge_convexity == CONVEX).all()
    assert len(g.face_adjacency) == 24


def test_pocket_is_concave():
    s = BRepAlgoAPI_Cut(parts.box(10, 10, 10), BRepPrimAPI_MakeBox(gp_Pnt(3, 3, 5), 4, 4, 10).Shape()).Shape()
    g = from_shape(s).graph
    assert np.bincount(g.edge_convexity, minlength=3).tolist() == [16, 8, 0]


def test_fillet_edges_are_smooth():
    g = from_shape(parts.filleted_chamfered_block()).graph
    assert (g.edge_convexity == SMOOTH).sum() == 2  # the fillet's two tangent edges
    assert (g.edge_convexity == CONCAVE).sum() == 0


def test_cylinder_seam_and_sphere_poles():
    g = from_shape(parts.cylinder()).graph
    assert g.edge_seam.sum() == 1
    assert g.counts()["faces"] == 3
    s = from_shape(parts.sphere())
    assert s.graph.edge_degenerate.sum() == 2
    assert s.graph.edge_seam.sum() == 1
    assert np.isfinite(s.features.edge).all()


def test_index_order_is_deterministic(step_file):
    p = step_file(parts.box_with_holes())
    a, b = load(p), load(p)
    for name in ("coedge_edge", "edge_vertices", "face_adjacency", "edge_convexity"):
        assert (getattr(a.graph, name) == getattr(b.graph, name)).all()


def test_step_round_trip_keeps_entity_multiset(step_file):
    s = parts.filleted_chamfered_block()
    mem, disk = from_shape(s), load(step_file(s))
    assert mem.counts() == disk.counts()
    from brepmatch.features.layout import EDGE, FACE

    for m, _width in ((lambda p: p.features.face[:, FACE["surface"]], 11),):
        assert (m(mem).sum(axis=0) == m(disk).sum(axis=0)).all()
    np.testing.assert_allclose(
        np.sort(mem.features.face[:, FACE["area"]][:, 0]), np.sort(disk.features.face[:, FACE["area"]][:, 0]), rtol=1e-9
    )
    np.testing.assert_allclose(
        np.sort(mem.features.edge[:, EDGE["length"]][:, 0]),
        np.sort(disk.features.edge[:, EDGE["length"]][:, 0]),
        rtol=1e-9,
    )
    assert sorted(mem.graph.edge_convexity.tolist()) == sorted(disk.graph.edge_convexity.tolist())
