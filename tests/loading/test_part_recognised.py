"""A part's recognised features are found once and kept, equal to recognising its arrays."""

from __future__ import annotations

import parts

from brepmatch.loading.part import from_shape, placed
from brepmatch.recognition import recognise


def test_a_part_recognises_its_features_once_and_a_moved_copy_anew():
    part = from_shape(parts.box_with_holes())
    found = part.recognised()
    assert part.recognised() is found
    assert found.describe() == recognise(part.graph, part.features).describe() and len(found.holes) == 3
    moved = placed(part, [[1, 0, 0, 5.0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    assert moved.recognised() is not found
    shifted = [float(h.position[0]) - 5.0 for h in moved.recognised().holes]
    assert max(abs(x - float(h.position[0])) for x, h in zip(shifted, found.holes, strict=True)) <= 1e-9
