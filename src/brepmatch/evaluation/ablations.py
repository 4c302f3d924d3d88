"""The evaluation registry: every user-facing method plus the learned matcher's ablations
(same model, inference changed), for ``brepmatch evaluate --methods``.

Ablations, all seeded by exact matching alone unless they say otherwise (``model-exact``: the
default before issue 16's fifth round, which also fixes the faces that overlap one face of the
other part and no other): ``model-untranslated`` (no translated seeds either), and from there
``model-static`` (without the shift-predicted candidates), ``model-nomargin`` (without the
ambiguity margin), and without the margin ``model-single`` (single-shot scoring),
``model-nocond`` (matches hidden from the model), ``model-seed30`` / ``model-seed0`` (only 30 % /
none of the exact matches as seeds); ``model-adjacency`` / ``model-overlap`` (seeded with
adjacency propagation's / every overlap matching match); ``model-verifiedNN`` (after the
search, adjacency's matches between entities still free that the model scores at least NN / 100
are kept, and the search goes on); ``model-overlap-verified70`` (both); ``model-both-sides``
(seeded as the default, the static candidates also from each original's nearest updated
entities); ``model-closure`` (as the default, but the sole edge between two matched faces is matched after
every round of the search, not once when it stops: :mod:`brepmatch.matching.closure`);
``model-unclosed`` (the default of issue 16's fifth round: no such edges are matched);
``model-vclosure`` (the default, then the free vertices two or more matched edges meet, paired
as :func:`~brepmatch.matching.closure.vertex_closure` says); ``model-vetV`` / ``model-vetEV`` (the
default less the vertex matches, or the edge and then the vertex matches, that their
surroundings contradict: :func:`~brepmatch.matching.closure.discordant`); ``model-vetX`` (as
``model-vetEV``, exact edge matches included);
``model-vetNN`` (the default, then adjacency's proposals vetted at NN / 100 as in
``model-verifiedNN``, the edges closed after both searches).
"""

from __future__ import annotations

from typing import Callable

from brepmatch.matching.result import Matches
from brepmatch.methods import METHODS, THRESHOLDED, model_variant

ABLATIONS: dict[str, Callable[..., Matches]] = {
    "model-untranslated": model_variant(translated=False),
    "model-static": model_variant(shifted=False, translated=False),
    "model-nomargin": model_variant(margin=0.0, translated=False),
    "model-single": model_variant(iterate=False, margin=0.0, translated=False),
    "model-nocond": model_variant(condition=False, margin=0.0, translated=False),
    "model-seed30": model_variant(seed_fraction=0.3, margin=0.0, translated=False),
    "model-seed0": model_variant(seed_fraction=0.0, margin=0.0, translated=False),
    "model-adjacency": model_variant(start="adjacency"),
    "model-overlap": model_variant(start="overlap"),
    "model-exact": model_variant(start="exact"),
    "model-both-sides": model_variant(start="overlap-unique", both_sides=True),
    "model-closure": model_variant(start="overlap-unique", closure="rounds"),
    "model-vclosure": model_variant(start="overlap-unique", closure="end-vertices"),
    "model-unclosed": model_variant(start="overlap-unique"),
    "model-vetV": model_variant(start="overlap-unique", closure="end", vet="vertices"),
    "model-vetEV": model_variant(start="overlap-unique", closure="end", vet="edges-vertices"),
    "model-vetX": model_variant(start="overlap-unique", closure="end", vet="all-edges-vertices"),
    "model-overlap-verified70": model_variant(start="overlap", verify=0.7),
    "model-vet50": model_variant(start="overlap-unique", closure="end", verify=0.5),
    "model-vet30": model_variant(start="overlap-unique", closure="end", verify=0.3),
    "model-vet10": model_variant(start="overlap-unique", closure="end", verify=0.1),
    "model-verified70": model_variant(verify=0.7),
    "model-verified50": model_variant(verify=0.5),
    "model-verified30": model_variant(verify=0.3),
    "model-verified10": model_variant(verify=0.1),
    "model-verified05": model_variant(verify=0.05),
}
#: what ``evaluate`` can run: the user-facing methods, then the ablations
EVALUATED: dict[str, Callable[..., Matches]] = {**METHODS, **ABLATIONS}
#: of those, the ones whose result depends on a score threshold (swept by ``evaluate``)
EVALUATED_THRESHOLDED: set[str] = THRESHOLDED | set(ABLATIONS)
