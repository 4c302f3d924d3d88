"""The edge between two matched faces, by construction."""

from dataclasses import replace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from brepmatch.features.layout import EDGE, FACE, VERTEX
from brepmatch.kernel import ops
from brepmatch.loading.part import from_shape
from brepmatch.matching.closure import discordant, edge_closure, vertex_closure, without_discordant
from brepmatch.matching.result import Match, Matches


def _by_centroid(a, b, scale) -> list[Match]:
    """Faces of a box paired with a stretched box's: centroids scaled by the stretch coincide."""
    ca = a.features.face[:, FACE["centroid"]] * scale
    cb = b.features.face[:, FACE["centroid"]]
    return [Match(i, int(np.argmin(np.linalg.norm(cb - c, axis=1))), 0.9, "model") for i, c in enumerate(ca)]


@settings(max_examples=15, deadline=None)
@given(
    size=st.tuples(st.floats(5, 60), st.floats(5, 60), st.floats(5, 60)),
    stretch=st.tuples(st.floats(0.3, 3), st.floats(0.3, 3), st.floats(0.3, 3)),
)
def test_every_edge_of_a_stretched_box_follows_its_two_faces(size, stretch):
    a = from_shape(ops.box((0, 0, 0), size))
    new = tuple(s * k for s, k in zip(size, stretch))
    b = from_shape(ops.box((0, 0, 0), new))
    scale = np.array(stretch)
    closed = edge_closure(a, b, Matches(faces=_by_centroid(a, b, scale)))
    assert len(closed) == 12 and len({x for x, _, _ in closed}) == 12 and len({y for _, y, _ in closed}) == 12
    ea, eb = a.features.edge[:, EDGE["centroid"]] * scale, b.features.edge[:, EDGE["centroid"]]
    for i, j, s in closed:
        assert np.allclose(ea[i], eb[j], atol=1e-6 * max(new)) and s == 0.9


def test_matched_edges_stay_and_unmatched_faces_close_nothing():
    a = from_shape(ops.box((0, 0, 0), (30, 20, 10)))
    b = from_shape(ops.box((0, 0, 0), (40, 20, 10)))
    faces = _by_centroid(a, b, np.array([40 / 30, 1, 1]))
    full = edge_closure(a, b, Matches(faces=faces))
    taken = Match(full[0][0], full[0][1], 1.0, "exact")
    rest = edge_closure(a, b, Matches(faces=faces, edges=[taken]))
    assert sorted(rest) == sorted(full[1:])
    # one face unmatched: its four edges are not closed, the other eight are
    assert len(edge_closure(a, b, Matches(faces=faces[1:]))) == 8


def test_two_edges_between_the_same_faces_are_left_alone():
    """A notch across the middle of a box's top front edge splits it in two: both pieces lie
    between the top and the front face, so neither is closed; every other edge is."""
    a = from_shape(ops.box((0, 0, 0), (30, 20, 10)))
    shape, _ = ops.cut(a.shape, ops.box((12, -1, 6), (6, 6, 5)))
    b = from_shape(shape)
    ca, cb = a.features.face[:, FACE["centroid"]], b.features.face[:, FACE["centroid"]]
    na, nb = a.features.face[:, FACE["axis"]], b.features.face[:, FACE["axis"]]
    # each box face keeps its plane: pair faces whose planes (normal, offset) agree
    faces = []
    for i in range(len(ca)):
        same = [j for j in range(len(cb)) if abs(abs(na[i] @ nb[j]) - 1) < 1e-9 and abs(na[i] @ (cb[j] - ca[i])) < 1e-6]
        assert len(same) == 1
        faces.append(Match(i, same[0], 1.0, "overlap"))
    closed = edge_closure(a, b, Matches(faces=faces))
    assert len(closed) == 11
    mid = a.features.edge[:, EDGE["centroid"]]
    top_front = [e for e in range(len(mid)) if np.allclose(mid[e], (15, 0, 10))]
    assert len(top_front) == 1 and top_front[0] not in {i for i, _, _ in closed}


def _box_pair(stretch):
    a = from_shape(ops.box((0, 0, 0), (30, 20, 10)))
    b = from_shape(ops.box((0, 0, 0), tuple(s * k for s, k in zip((30, 20, 10), stretch))))
    faces = _by_centroid(a, b, np.array(stretch))
    edges = [Match(i, j, s, "closure") for i, j, s in edge_closure(a, b, Matches(faces=faces))]
    return a, b, faces, edges


def test_every_corner_of_a_stretched_box_follows_its_edges():
    stretch = (1.5, 0.7, 2.0)
    a, b, faces, edges = _box_pair(stretch)
    closed = vertex_closure(a, b, Matches(faces=faces, edges=edges))
    assert len(closed) == 8 and len({x for x, _, _ in closed}) == 8 and len({y for _, y, _ in closed}) == 8
    pa, pb = a.features.vertex[:, VERTEX["point"]] * np.array(stretch), b.features.vertex[:, VERTEX["point"]]
    for i, j, s in closed:
        assert np.allclose(pa[i], pb[j], atol=1e-6) and s == 0.9


def test_a_corner_with_one_matched_edge_or_a_disagreeing_face_is_left_alone():
    a, b, faces, edges = _box_pair((1.5, 0.7, 2.0))
    full = vertex_closure(a, b, Matches(faces=faces, edges=edges))
    i, j, _ = full[0]
    at = {int(e) for v, e in b.graph.vertex_edges().tolist() if v == j}
    keep = [m for m in edges if m.updated not in at or m.updated == min(at)]
    assert all(x != i for x, _, _ in vertex_closure(a, b, Matches(faces=faces, edges=keep)))
    # a face around the corner matched to a face elsewhere: the corner is not closed
    around = {int(f) for e in at for f in b.graph.edge_faces()[e]}
    far = next(m for m in faces if m.updated not in around)
    near = next(m for m in faces if m.updated in around)
    swapped = [m for m in faces if m not in (far, near)]
    swapped += [Match(near.original, far.updated, 0.9), Match(far.original, near.updated, 0.9)]
    assert all(x != i for x, _, _ in vertex_closure(a, b, Matches(faces=swapped, edges=edges)))
    # a vertex already matched stays as it is and is claimed by nothing else
    taken = Matches(faces=faces, edges=edges, vertices=[Match(i, j, 1.0, "exact")])
    assert sorted(vertex_closure(a, b, taken)) == sorted(full[1:])


def _corners(a, b, faces, edges):
    return [Match(i, j, s, "model") for i, j, s in vertex_closure(a, b, Matches(faces=faces, edges=edges))]


@settings(max_examples=10, deadline=None)
@given(stretch=st.tuples(st.floats(0.3, 3), st.floats(0.3, 3), st.floats(0.3, 3)))
def test_a_stretched_box_s_own_matches_agree_with_their_surroundings(stretch):
    a, b, faces, edges = _box_pair(stretch)
    found = Matches(faces=faces, edges=edges, vertices=_corners(a, b, faces, edges))
    assert discordant(a, b, found, "vertices") == [] and discordant(a, b, found, "edges") == []
    assert without_discordant(a, b, found, edges=True) == found


def test_a_corner_matched_to_the_wrong_corner_is_named_and_dropped_but_an_exact_one_is_not():
    a, b, faces, edges = _box_pair((1.5, 0.7, 2.0))
    corners = _corners(a, b, faces, edges)
    (x, y) = corners[0], corners[1]
    swapped = corners[2:] + [Match(x.original, y.updated, 0.9, "model"), Match(y.original, x.updated, 0.9, "model")]
    found = Matches(faces=faces, edges=edges, vertices=swapped)
    assert sorted(discordant(a, b, found, "vertices")) == [len(swapped) - 2, len(swapped) - 1]
    assert without_discordant(a, b, found).vertices == corners[2:]
    exact = Matches(faces=faces, edges=edges, vertices=[replace(m, source="exact") for m in swapped])
    assert discordant(a, b, exact, "vertices") == []


def test_an_edge_whose_faces_went_elsewhere_is_named_and_its_corners_follow_it_out():
    a, b, faces, edges = _box_pair((1.5, 0.7, 2.0))
    corners = _corners(a, b, faces, edges)
    e, fb = edges[0], b.graph.edge_faces()
    # edge e's original paired with an updated edge between two other faces
    far = next(m for m in edges if not {int(x) for x in fb[m.updated]} & {int(x) for x in fb[e.updated]})
    wrong = [m for m in edges if m not in (e, far)] + [Match(e.original, far.updated, 0.9, "model")]
    found = Matches(faces=faces, edges=wrong, vertices=corners)
    assert discordant(a, b, found, "edges") == [len(wrong) - 1]
    kept = without_discordant(a, b, found, edges=True)
    assert kept.edges == wrong[:-1] and kept.vertices == corners
    # left in, the wrong edge contradicts the corners at both ends of either of its edges
    ends_a = {int(v) for v in a.graph.edge_vertices[e.original]}
    ends_b = {int(v) for v in b.graph.edge_vertices[far.updated]}
    dropped = [m for m in corners if m not in without_discordant(a, b, found).vertices]
    assert len(dropped) == 4 and all(m.original in ends_a or m.updated in ends_b for m in dropped)
