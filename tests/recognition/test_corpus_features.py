"""Recognition on real corpus parts: what is found on a part is found again, with the same
entities and parameters, on the part turned and moved at random."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from brepmatch.kernel.placement import moved
from brepmatch.loading.part import from_shape, load
from brepmatch.matching.alignment import random_motion
from brepmatch.recognition import recognise

CORPUS = Path(__file__).resolve().parents[2].parent / "shared" / "corpus"
PARTS = (
    "VoronDesign+Voron-2/982115f87765_LRS_200-xx_2020_extrusion_x2.step",  # hole grids, counterbores
    "EtteGit+EnragedRabbitProject/ba2cd4801107_5-pin_microfit_skirt_insert_luchador.step",  # slots, pockets
)
pytestmark = pytest.mark.skipif(not CORPUS.is_dir(), reason="../shared/corpus is not here")


@pytest.fixture(scope="module")
def loaded():
    return [load(CORPUS / p) for p in PARTS]


def test_the_corpus_parts_hold_what_they_are_chosen_for(loaded):
    grid, slotted = (recognise(p.graph, p.features) for p in loaded)
    assert {(q.kind, q.counts) for q in grid.patterns} >= {("grid", (2, 2))}
    assert any(h.form == "counterbored" for h in grid.holes)
    assert len(slotted.slots) >= 2 and slotted.pockets


@given(st.integers(0, 2**32 - 1), st.integers(0, len(PARTS) - 1))
@settings(max_examples=6, deadline=None)
def test_the_same_features_are_found_on_a_corpus_part_turned(loaded, seed, which):
    part = loaded[which]
    m = random_motion(np.random.default_rng(seed), 300.0)
    a = recognise(part.graph, part.features)
    turned = from_shape(moved(part.shape, m))
    b = recognise(turned.graph, turned.features)
    tol = 1e-5 * part.size()
    for xs, ys in zip(a[:5], b[:5], strict=True):
        assert [x.faces for x in xs] == [y.faces for y in ys]
        for x, y in zip(xs, ys, strict=True):
            for key, v in x.describe().items():
                w = y.describe()[key]
                if key in ("axis", "direction"):
                    assert np.abs(m[:3, :3] @ np.array(v) - w).max() <= 1e-6
                elif key == "position":
                    assert np.abs(m[:3, :3] @ np.array(v) + m[:3, 3] - w).max() <= tol
                elif isinstance(v, float):
                    assert abs(v - w) <= tol
                else:
                    assert v == w
    assert [(p.kind, p.of, p.members, p.counts) for p in a.patterns] == [
        (p.kind, p.of, p.members, p.counts) for p in b.patterns
    ]
