"""The evaluation registry: every user-facing method plus the learned matcher's ablations
(same model, inference changed), for ``brepmatch evaluate --methods``.

Ablations, all seeded by exact matching alone unless they say otherwise (``model-exact``: the
default less its seeds of faces that overlap one face of the other part and no other):
``model-untranslated`` (no translated seeds either), and from there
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
``model-unclosed`` (the default with no such edges matched);
``model-vclosure`` (the default, then the free vertices two or more matched edges meet, paired
as :func:`~brepmatch.matching.closure.vertex_closure` says); ``model-vetV`` / ``model-vetEV`` (the
default less the vertex matches, or the edge and then the vertex matches, that their
surroundings contradict: :func:`~brepmatch.matching.closure.discordant`); ``model-vetX`` (as
``model-vetEV``, exact edge matches included);
``model-vetNN`` (the default, then adjacency's proposals vetted at NN / 100 as in
``model-verifiedNN``, the edges closed after both searches); ``model-patterns`` (the default,
then pattern members paired consistently: :mod:`brepmatch.matching.patterns`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Literal

from brepmatch.matching.closure import without_discordant
from brepmatch.matching.exact import exact_match
from brepmatch.matching.overlap import unique_face_overlaps
from brepmatch.matching.patterns import completed_patterns
from brepmatch.matching.result import Matches
from brepmatch.matching.seeds import merge_seeds, seed_subset, settled, with_translated
from brepmatch.methods import METHODS, THRESHOLDED, loaded_model
from brepmatch.vocabulary import KINDS

if TYPE_CHECKING:
    from brepmatch.inference.search import Closure
    from brepmatch.loading.part import Part

#: where the learned matcher's fixed seeds (or, verified, its proposals) come from
SeedSource = Literal["exact", "overlap", "overlap-unique", "adjacency"]


def _start(source: SeedSource, original: Part, updated: Part, delta: float | None) -> Matches:
    if source == "exact":
        return exact_match(original, updated, delta=delta)
    if source == "overlap-unique":
        return unique_face_overlaps(original, updated, delta=delta)
    return METHODS[source](original, updated, delta=delta)


def model_variant(
    iterate: bool = True,
    condition: bool = True,
    seed_fraction: float = 1.0,
    margin: float | None = None,
    shifted: bool = True,
    translated: bool = True,
    start: SeedSource = "exact",
    verify: float | None = None,
    propose: SeedSource = "adjacency",
    both_sides: bool = False,
    closure: Closure = "off",
    vet: Literal["off", "vertices", "edges-vertices", "all-edges-vertices"] = "off",
) -> Callable[..., Matches]:
    """The learned matcher with its inference changed (same model). ``start``: the method whose
    matches seed the search. ``verify``: after the search, ``propose``'s matches between
    entities still free are proposed, those the model then scores at least ``verify`` are kept,
    and the search goes on from them. ``closure``: when the search also matches the edge between
    two matched faces (:mod:`brepmatch.matching.closure`). ``vet``: the vertex (and edge, and
    with ``all-…`` exact edge) matches their surroundings contradict are dropped at the end
    (:func:`~brepmatch.matching.closure.without_discordant`). With ``start="overlap-unique",
    closure="end"`` and the rest as given, it is the default method (a test checks)."""

    def run(
        original: Part,
        updated: Part,
        *,
        seeds: Matches | None = None,
        threshold: float | None = None,
        delta: float | None = None,
    ) -> Matches:
        # loaded only when this method runs
        from brepmatch.inference.defaults import DEFAULT_MARGIN, DEFAULT_THRESHOLD
        from brepmatch.inference.search import model_match, verified

        base = merge_seeds(seeds, seed_subset(_start(start, original, updated, delta), seed_fraction))
        if translated:
            base = with_translated(original, updated, base, delta)
        t = DEFAULT_THRESHOLD if threshold is None else threshold
        if settled(original, updated, base):  # nothing left to score: the model is not loaded
            return Matches(list(base.faces), list(base.edges), list(base.vertices), method="model", threshold=t)
        net = loaded_model("model")
        m = DEFAULT_MARGIN if margin is None else margin
        opts: dict[str, Any] = dict(threshold=t, iterate=iterate, condition=condition, shifted=shifted, margin=m)
        opts.update(both_sides=both_sides, closure=closure)
        got = model_match(net, original, updated, base, **opts)
        if verify is not None:
            vetted = verified(net, original, updated, got, _start(propose, original, updated, delta), verify)
            if sum(len(vetted.of(k)) for k in KINDS) != sum(len(got.of(k)) for k in KINDS):
                got = model_match(net, original, updated, vetted, **opts)
        if vet == "off":
            return got
        return without_discordant(
            original, updated, got, edges=vet != "vertices", exact_edges=vet == "all-edges-vertices"
        )

    return run


def with_patterns(base: Callable[..., Matches]) -> Callable[..., Matches]:
    """``base``, then its matches made consistent over the patterns both parts hold
    (:func:`~brepmatch.matching.patterns.completed_patterns`)."""

    def run(original: Part, updated: Part, **kw: Any) -> Matches:
        return completed_patterns(original, updated, base(original, updated, **kw))

    return run


ABLATIONS: dict[str, Callable[..., Matches]] = {
    "model-patterns": with_patterns(METHODS["model"]),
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
