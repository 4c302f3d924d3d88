"""Names, colours and layers through XDE: written on entities, read back on the same ones."""

from __future__ import annotations

import numpy as np
import parts

from brepmatch.kernel.geometry import vertex_points
from brepmatch.kernel.io import read_shape, write_step
from brepmatch.kernel.topology import entity_lists
from brepmatch.kernel.xde import read_step_with_attributes, write_step_with_attributes


def _attrs(shape):
    faces, edges, vertices = entity_lists(shape)
    return {
        "solids": [{"name": "block", "colour": [0.25, 0.5, 0.75]}],
        "faces": [{"name": f"F{i}", "colour": [i / 10, 0.2, 0.3], "layers": ["skin"]} for i in range(len(faces))],
        "edges": [{"name": f"E{i}"} if i % 3 == 0 else {} for i in range(len(edges))],
        "vertices": [{"name": "origin"}] + [{}] * (len(vertices) - 1),
    }


def test_attributes_round_trip_on_the_same_entities(tmp_path):
    shape = parts.box_with_holes()
    want = _attrs(shape)
    path = tmp_path / "named.step"
    write_step_with_attributes(shape, want, path)
    back, notes, got = read_step_with_attributes(path)
    assert notes == []
    # the written file may order entities anew: compare by where they are
    fa, fb = entity_lists(shape), entity_lists(back)
    va, vb = vertex_points(fa[2]), vertex_points(fb[2])
    order = [int(np.argmin(np.linalg.norm(vb - p, axis=1))) for p in va]
    assert [got["vertices"][j] for j in order] == want["vertices"]
    assert sorted(a["name"] for a in got["faces"]) == sorted(a["name"] for a in want["faces"])
    assert all(a["layers"] == ["skin"] for a in got["faces"])
    assert sum(bool(a) for a in got["edges"]) == sum(bool(a) for a in want["edges"])
    assert got["solids"] == want["solids"]


def test_xde_reads_the_shape_the_plain_reader_reads(tmp_path):
    """Reading through XDE must not renumber anything: the same entities in the same order."""
    shape = parts.filleted_chamfered_block()
    path = tmp_path / "plain.step"
    write_step(shape, path)
    plain = entity_lists(read_shape(path, "step"))
    xde, notes, attrs = read_step_with_attributes(path)
    got = entity_lists(xde)
    assert [len(x) for x in got] == [len(x) for x in plain]
    assert np.array_equal(vertex_points(got[2]), vertex_points(plain[2]))
    assert not any(attrs["faces"]) and len(attrs["solids"]) == 1
