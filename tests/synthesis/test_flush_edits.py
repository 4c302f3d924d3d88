"""The ``flush`` edit ("up to face"), by construction on a stepped block: a 40 x 20 x 10 mm
block whose half x > 20 is cut 5 mm down from the top. Every flush makes it a box again."""

import numpy as np
import parts
import pytest

from brepmatch.features.layout import FACE
from brepmatch.kernel import ops
from brepmatch.kernel.history import History
from brepmatch.loading.part import from_shape
from brepmatch.synthesis import edits as ed
from brepmatch.synthesis.variation import plan


def _stepped():
    shape, _ = ops.cut(parts.box(40.0, 20.0, 10.0), ops.box(np.array([20.0, -1.0, 5.0]), np.array([30.0, 22.0, 10.0])))
    return from_shape(shape)


def _face(part, centroid) -> int:
    c = part.features.face[:, FACE["centroid"]]
    i = int(np.argmin(np.linalg.norm(c - np.asarray(centroid), axis=1)))
    assert np.allclose(c[i], centroid, atol=1e-6)
    return i


STEPPED = {  # the faces a flush can take, by centroid
    "upper top": (10.0, 10.0, 10.0),
    "lower top": (30.0, 10.0, 5.0),
    "step wall": (20.0, 10.0, 7.5),
    "end wall": (40.0, 10.0, 2.5),
}


def test_parallel_planes_are_the_two_tops_and_the_two_walls_facing_x():
    src = _stepped()
    f = {k: _face(src, c) for k, c in STEPPED.items()}
    got = sorted(ed.parallel_planes(src, ed._planar_faces(src)))
    want = sorted(
        [
            (f["upper top"], f["lower top"], -5.0),
            (f["lower top"], f["upper top"], 5.0),
            (f["step wall"], f["end wall"], 20.0),
            (f["end wall"], f["step wall"], -20.0),
        ]
    )
    assert [(a, b) for a, b, _ in got] == [(a, b) for a, b, _ in want]
    assert np.allclose([d for *_, d in got], [d for *_, d in want])


def _untouched(part) -> list[int]:
    """The bottom, the x = 0 wall and the front and back faces (the last two by their planes)."""
    c = part.features.face[:, FACE["centroid"]]
    bottom = _face(part, (20.0, 10.0, 0.0))
    x0 = int(np.flatnonzero(np.isclose(c[:, 0], 0.0))[0])
    front = int(np.flatnonzero(np.isclose(c[:, 1], 0.0))[0])
    back = int(np.flatnonzero(np.isclose(c[:, 1], 20.0))[0])
    return [bottom, x0, front, back]


@pytest.mark.parametrize(
    "moved, to, volume",
    [
        ("upper top", "lower top", 40 * 20 * 5),
        ("lower top", "upper top", 40 * 20 * 10),
        ("end wall", "step wall", 20 * 20 * 10),
        ("step wall", "end wall", 40 * 20 * 10),
    ],
)
def test_a_flush_makes_a_box_merging_the_two_faces_and_losing_the_step(moved, to, volume):
    """The moved face sweeps to the other's plane: the result is a box (6 faces) of the expected
    volume; the face on that plane is the two faces merged, so exactly one of them keeps a
    partner, that face, and its truth row lists the other as merged into it; the four faces
    the step does not reach keep theirs; the faces between the two planes vanish (6 truth rows
    in all, one-to-one)."""
    src = _stepped()
    f, g = _face(src, STEPPED[moved]), _face(src, STEPPED[to])
    d = next(d for a, b, d in ed.parallel_planes(src, ed._planar_faces(src)) if (a, b) == (f, g))
    hist = History(src.index)
    n = ed._unit_normal(src, f)
    shape = ed._swept(src.shape, src, hist, [f], n * d, d > 0)
    up, t = parts.history_truth(src, hist, shape)
    assert up.counts()["faces"] == 6 and np.isclose(ops.volume(shape), volume)
    level = src.features.face[g, FACE["centroid"]] @ n
    on_plane = [i for i in range(6) if np.isclose(up.features.face[i, FACE["centroid"]] @ n, level)]
    on_plane = [i for i in on_plane if ed._unit_normal(up, i) @ n > 1 - 1e-9]
    assert len(on_plane) == 1
    owners = [o for o in (f, g) if o in t["faces"]]
    assert len(owners) == 1 and t["faces"][owners[0]]["updated"] == on_plane[0]
    assert t["faces"][owners[0]]["merged"] == [({f, g} - set(owners)).pop()]  # the other is named, not lost
    assert all(o in t["faces"] for o in _untouched(src))
    assert len(t["faces"]) == 6 and len({r["updated"] for r in t["faces"].values()}) == 6


def test_flush_edit_draws_a_pair_and_keeps_one_valid_solid():
    src = _stepped()
    seen = set()
    for seed in range(8):
        hist = History(src.index)
        shape, p = ed.flush(src.shape, src, np.random.default_rng(seed), hist)
        assert ops.solid_count(shape) == 1 and ops.is_valid(shape)
        assert (p["faces"][0], p["to"]) in {(a, b) for a, b, _ in ed.parallel_planes(src, ed._planar_faces(src))}
        seen.add((p["faces"][0], p["to"]))
    assert len(seen) >= 3


def test_flush_refuses_a_part_without_parallel_faces():
    src = from_shape(parts.sphere())
    with pytest.raises(ed.EditFailed):
        ed.flush(src.shape, src, np.random.default_rng(0), History(src.index))


def test_the_flush_recipe_plans_grow_then_flush_then_sketches():
    rng = np.random.default_rng(0)
    for _ in range(20):
        fam = plan("flush", rng)
        g, f = fam.count("grow"), fam.count("flush")
        assert 1 <= g <= 3 and 1 <= f <= 2 and fam[: g + f] == ["grow"] * g + ["flush"] * f
        assert set(fam[g + f :]) <= {"across"}
