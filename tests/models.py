"""Small models and a variation pair for the learning and inference tests."""

from __future__ import annotations

import numpy as np
import parts
import torch

from brepmatch.learning.inputs import input_dims, pair_tensors
from brepmatch.learning.model import MatchModel
from brepmatch.learning.train import DEFAULT_CONFIG
from brepmatch.loading.part import from_shape
from brepmatch.matching.result import Match, Matches
from brepmatch.synthesis.variation import make_variation, truth

KINDS = ("faces", "edges", "vertices")


def small_model(**over) -> MatchModel:
    """A randomly initialised model (seed 0) with 32 hidden units."""
    torch.manual_seed(0)
    return MatchModel({**DEFAULT_CONFIG, "dims": input_dims(), "hidden": 32, **over}).eval()


def variation_pair():
    """(original, updated, truth Matches, PairTensors) of a 'complete' variation of a box with holes."""
    src = from_shape(parts.box_with_holes())
    var = make_variation(src, "complete", np.random.default_rng(3))
    up = from_shape(var.shape)
    ident = {k: np.arange(src.counts()[k]) for k in KINDS}
    identu = {k: np.arange(up.counts()[k]) for k in KINDS}
    rows = truth(src, up, var.history, ident, identu)
    t = Matches(**{k: [Match(r["original"], r["updated"]) for r in rows[k]] for k in KINDS})
    return src, up, t, pair_tensors(src, up, t)
