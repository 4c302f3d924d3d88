"""The evaluation's parametrised learned matcher reproduces the product's default exactly when
given the default's settings, so every ablation differs from the default only where it says."""

from __future__ import annotations

from brepmatch.evaluation.ablations import EVALUATED, model_variant
from brepmatch.methods import METHODS, match
from brepmatch.vocabulary import KINDS


def _pairs(m):
    return {k: [(x.original, x.updated, round(x.score, 9), x.source) for x in m.of(k)] for k in KINDS}


def test_the_default_is_the_variant_with_its_settings(example_parts):
    old, new = example_parts
    default = match(old, new, "model")
    reference = match(old, new, "model", matcher=model_variant(start="overlap-unique", closure="end"))
    assert any(m.source == "model" for k in KINDS for m in default.of(k))  # its search ran: compared too
    assert _pairs(default) == _pairs(reference)


def test_an_ablation_is_not_the_default(example_parts):
    old, new = example_parts
    default = match(old, new, "model")
    single = match(old, new, "model", matcher=EVALUATED["model-seed0"])
    assert _pairs(default) != _pairs(single)
    assert set(METHODS) < set(EVALUATED)
