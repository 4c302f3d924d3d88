"""Entity matches that follow the feature changes: no slot entity keeps a partner in the hole it
was drilled as, so every member of the pattern reads alike; nothing else is touched."""

from __future__ import annotations

import parts

from brepmatch.loading.part import from_shape
from brepmatch.matching.feature_changes import feature_changes
from brepmatch.matching.feature_consistency import without_kind_crossings
from brepmatch.methods import match


def _row(drilled: bool):
    s = parts.box(80.0, 30.0, 8.0)
    for k in range(4):
        x = 12.0 + 17.0 * k
        s = (
            parts.counterbored(s, x, 15.0, 2.0, 3.5, 3.0, 8.0)
            if drilled
            else parts.stadium_slot(s, x - 3.0, x + 3.0, 15.0, 2.0)
        )
    return from_shape(s)


def test_no_slot_entity_keeps_a_partner_in_the_hole_it_became():
    a, b = _row(False), _row(True)
    m = match(a, b)
    ra, rb = a.recognised(), b.recognised()
    for kind in ("faces", "edges", "vertices"):
        slot = {e for x in ra.slots for e in getattr(x, kind)}
        hole = {e for x in rb.holes for e in getattr(x, kind)}
        assert not [x for x in m.of(kind) if x.original in slot and x.updated in hole]
    rows = [r.to_json() for r in feature_changes(a, b, m)]
    (pattern,) = [r for r in rows if r["kind"] == "pattern"]
    assert pattern["change"] == "adapted" and pattern["members"] == [0, 1, 2, 3]
    # the plate's own faces keep theirs
    assert len(m.faces) >= 6


def test_matches_without_a_change_in_kind_are_left_as_they_are():
    a, b = _row(False), _row(False)
    m = match(a, b)
    assert without_kind_crossings(a, b, m) is m and len(m.faces) == a.counts()["faces"]
