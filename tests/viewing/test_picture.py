"""The drawing never hides a change: every changed face shows in the main view or an inset."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import parts
import pytest

from brepmatch.loading.part import from_shape, placed
from brepmatch.matching.alignment import rotation_about
from brepmatch.pipeline import match_pair
from brepmatch.reporting.changes import difference
from brepmatch.viewing import picture

REVISIONS = Path(__file__).resolve().parents[2].parent / "shared" / "revisions"


def _drawn(a, b, most=picture.REPORT_INSETS):
    got = match_pair(a, b)
    diff = difference(got.original, got.updated, got.matches)
    return got, diff, picture.draw(got.original, got.updated, got.matches, diff, (700, 574), most_insets=most)


def test_two_dozen_tiny_pockets_are_all_shown():
    plate = parts.box(60.0, 40.0, 6.0)
    pitted = plate
    for k in range(24):
        pitted = parts.hole(pitted, 5.0 + 2.1 * k, 20.0 + (k % 3), 0.08, z0=5.9, h=1.0)
    got, diff, d = _drawn(from_shape(plate), from_shape(pitted))
    assert diff.counts("faces")["added"] == 48  # 24 walls and 24 floors, each a fraction of a mm²
    assert d.hidden("updated") == [] and d.hidden("original") == []
    assert len(d.insets) < 48  # clustered, not one close-up per face


def test_a_turned_part_is_drawn_in_the_originals_frame():
    a = from_shape(parts.box_with_holes())
    m = np.eye(4)
    m[:3, :3] = rotation_about(np.array([0.3, 0.2, 1.0]) / np.linalg.norm([0.3, 0.2, 1.0]), 70.0)
    m[:3, 3] = (40.0, -10.0, 3.0)
    got, diff, d = _drawn(a, placed(a, m))
    assert got.matches.alignment.applied and all(c == 0 for k, c in diff.counts("faces").items() if k != "unchanged")
    pair = picture.panels(got.original, got.updated, got.matches, diff, "changes")
    assert np.allclose(pair[0].lo, pair[1].lo, atol=1e-3) and np.allclose(pair[0].hi, pair[1].hi, atol=1e-3)
    assert np.allclose(d.images[0], d.images[1], atol=0.05)  # the same picture twice


def test_a_face_the_mesher_skips_is_drawn_from_its_sample_grid():
    part = from_shape(parts.box_with_holes())
    mesh = picture.tessellate(part.shape, part.size())
    keep = mesh.triangle_face != 3
    cut = picture.Mesh(
        mesh.positions,
        mesh.triangles[keep],
        mesh.triangle_face[keep],
        mesh.edge_points,
        mesh.edge_offsets,
        mesh.vertices,
    )
    filled = picture.with_grid_faces(cut, part)
    assert (filled.triangle_face == 3).sum() > 50 and (filled.triangle_face != 3).sum() == keep.sum()


@pytest.mark.skipif(not REVISIONS.is_dir(), reason="../shared/revisions is not here")
def test_every_change_of_the_revision_pairs_is_shown():
    missing = {}
    for pair in sorted(p for p in REVISIONS.iterdir() if (p / "old.step").exists()):
        _, _, d = _drawn(pair / "old.step", pair / "new.step")
        hidden = {side: d.hidden(side) for side in picture.SIDES if d.hidden(side)}
        if hidden:
            missing[pair.name] = hidden
    assert missing == {}


def test_the_viewer_and_the_pictures_share_one_colour_per_change_class():
    import re

    from brepmatch.viewing.colours import CLASS_COLOURS

    static = Path(picture.__file__).with_name("static")
    js = (static / "viewer.js").read_text()
    diff = dict(re.findall(r'(\w+): hex\("(#[0-9a-f]{6})"\)', js[js.index("const DIFF") :].split(";")[0]))
    assert diff == CLASS_COLOURS
    key = (static / "index.html").read_text()
    for change, colour in CLASS_COLOURS.items():
        assert f'background:{colour}"></span>{change}' in key
