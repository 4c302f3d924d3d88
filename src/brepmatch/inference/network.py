"""The trained network in NumPy: encoder, conditioner and scorers assembled from a model
file's weights and config, with the calls the iterative search makes."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from brepmatch.inference.arrays import PairArrays
from brepmatch.inference.conditioner import (
    Conditioner,
    ConditionState,
    Embeddings,
    Encoding,
    PerKind,
    incidence_edges,
    offsets,
)
from brepmatch.inference.encoder import encode_part
from brepmatch.inference.ops import sigmoid
from brepmatch.inference.scorer import (
    Scorer,
    Shifts,
    neighbour_shifts,
    pair_features,
    same_kind_neighbours,
    shift_features,
)
from brepmatch.inference.weights import Config, Params, read_weights
from brepmatch.vocabulary import KINDS, Kind

Neighbours = dict[Kind, tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class Network:
    """A trained model for inference. ``conditions``: the model reads the current matches
    (the match-conditioned GAT); ``uses_shift``: its scorers read the neighbour shifts."""

    params: Params
    config: Config
    conditioner: Conditioner
    scorer: Scorer

    @classmethod
    def of(cls, params: Params, config: Config) -> Network:
        h = int(config["hidden"])
        cond = Conditioner.of(params, int(config.get("gat_layers", 4)), int(config.get("heads", 8)))
        return cls(params, dict(config), cond, Scorer.of(params, h))

    @classmethod
    def load(cls, path: str | Path | None = None, network: str | None = None) -> Network:
        """The network of a model file (the shipped one by default); see :func:`read_weights`."""
        params, config, _ = read_weights(path, network)
        return cls.of(params, config)

    @property
    def conditions(self) -> bool:
        return bool(self.config.get("condition", True))

    @property
    def uses_shift(self) -> bool:
        return bool(self.config.get("shift"))

    def encode(self, pair: PairArrays) -> Encoding:
        """Both parts' embeddings and the joint graph's incidence edges."""
        layers = int(self.config.get("face_layers", 2))
        ha, hb = encode_part(self.params, pair.a, layers), encode_part(self.params, pair.b, layers)
        off = offsets(pair.a, pair.b)
        ea, ta = incidence_edges(pair.a, off, "a")
        eb, tb = incidence_edges(pair.b, off, "b")
        return Encoding(ha, hb, off, np.concatenate([ea, eb], axis=1), np.concatenate([ta, tb]))

    def condition_state(self, enc: Encoding, matches: PerKind) -> ConditionState | None:
        """The conditioner's state on ``matches`` (None when the model does not condition)."""
        return ConditionState(self.conditioner, enc, matches) if self.conditions else None

    @staticmethod
    def neighbours(pair: PairArrays) -> Neighbours:
        """Per kind, the same-kind neighbour pairs of each part (for :meth:`shifts`)."""
        return {k: (same_kind_neighbours(pair.a, k), same_kind_neighbours(pair.b, k)) for k in KINDS}

    def shifts(self, pair: PairArrays, nbrs: Neighbours, matches: PerKind) -> Shifts | None:
        """Neighbour-shift inputs for :meth:`probability` (None when the model does not use them)."""
        if not self.uses_shift:
            return None
        return neighbour_shifts(pair, nbrs, matches if self.conditions else {})

    def static(self, kind: Kind, pair: PairArrays, i: np.ndarray, j: np.ndarray) -> np.ndarray:
        """The match-independent part of the scores of candidates (i, j)."""
        return self.scorer.static(kind, pair_features(kind, pair.a, pair.b, i, j))

    def probability(
        self,
        kind: Kind,
        za: Embeddings,
        zb: Embeddings,
        pair: PairArrays,
        i: np.ndarray,
        j: np.ndarray,
        shifts: Shifts | None,
        static: np.ndarray,
    ) -> np.ndarray:
        """Probabilities (k,) that candidates (i, j) of ``kind`` are the same entity."""
        dyn = None
        if self.uses_shift:
            sh = shifts if shifts is not None else neighbour_shifts(pair, self.neighbours(pair), {})
            dyn = shift_features(kind, pair, sh, i, j)
        return sigmoid(self.scorer.logits(kind, za[kind], zb[kind], i, j, static, dyn))
