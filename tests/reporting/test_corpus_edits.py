"""Design-level edits made on real corpus parts read as what they are in the change list."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from brepmatch.kernel import ops
from brepmatch.kernel.history import History
from brepmatch.loading.part import from_shape, load
from brepmatch.pipeline import match_pair
from brepmatch.reporting.changes import difference
from brepmatch.synthesis import edits

CORPUS = Path(__file__).resolve().parents[2].parent / "shared" / "corpus" / "DraftShift+StealthChanger"
pytestmark = pytest.mark.skipif(not CORPUS.is_dir(), reason="../shared/corpus is not here")


def _changes(part, shape):
    new = from_shape(shape)
    return difference(part, new, match_pair(part, new).matches)


def _row(diff, original: int):
    (row,) = [e for e in diff.of("faces") if e.original == original]
    return row


def test_a_hole_moved_5_mm_reads_its_cylinder_moved_along_x():
    part = load(CORPUS / "526d38b96559_orbiter-v2-ebb36-carrier.step")
    f = int(edits._holes(part)[0])
    base, axis, radius, _ = edits._hole_params(part, f)
    x = np.eye(3)[int(np.argmin(np.abs(axis)))]  # a world axis across the hole's
    assert abs(axis @ x) < 1e-9
    shape = edits._replace_hole(part.shape, part, History(part.index), f, base + 5.0 * x, radius)
    hole = _row(_changes(part, shape), f)
    assert hole.change == "moved" and hole.details == ("moved 5.0 mm along +X",) and hole.type == "cylinder"


def test_a_fillet_radius_change_reads_radius_a_to_b():
    part = load(CORPUS / "09b43eee4d6c_pcb_mount_minimum.step")
    s = part.features.surfaces
    assert s.code[16] == 1 and abs(s.radii[16, 0] - 0.5) < 1e-9  # a 0.5 mm fillet
    diff = _changes(part, ops.offset_faces(part.shape, [part.index.faces[16]], [0.5])[0])
    fillet = _row(diff, 16)
    assert fillet.change == "modified" and fillet.details[0] == "radius 0.5 → 1.0 mm"
    assert fillet.details[1].startswith("area 5.673 → 11.346 mm²")


def test_a_face_pushed_out_reads_moved_and_its_neighbours_grow():
    part = load(CORPUS / "09b43eee4d6c_pcb_mount_minimum.step")
    diff = _changes(part, ops.offset_faces(part.shape, [part.index.faces[8]], [1.0])[0])
    assert _row(diff, 8).details == ("moved 1.0 mm along +Y",)
    grown = [e for e in diff.of("faces") if e.change == "modified"]
    assert len(grown) == 4
    for e in grown:  # each neighbour gained a 1 mm strip along its edge with face 8
        assert e.details[0].startswith("area ") and " mm² (+" in e.details[0]
