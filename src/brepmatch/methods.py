"""The matcher interface, the registry of methods (``brepmatch match --method NAME``) and
:func:`match`, which runs one on a pair.

A matcher takes two loaded parts, optional seed matches and a threshold, and returns
one-to-one :class:`~brepmatch.matching.result.Matches` with scores in [0, 1]. The registry
sits above :mod:`brepmatch.matching` and :mod:`brepmatch.learning` (the learned matcher is one
of its methods), so neither of them imports the other's callers.
"""

from __future__ import annotations

from typing import Callable, Literal, Protocol, TYPE_CHECKING

from brepmatch.errors import BadInputError
from brepmatch.matching.alignment import Alignment
from brepmatch.matching.changes import with_changes
from brepmatch.matching.closure import without_discordant
from brepmatch.matching.exact import exact_match
from brepmatch.matching.overlap import overlap_match, unique_face_overlaps
from brepmatch.matching.pieces import with_pieces
from brepmatch.matching.prepare import aligned, with_regions
from brepmatch.matching.result import Matches
from brepmatch.matching.seeds import merge_seeds, seed_subset, seeded_base, settled, with_translated
from brepmatch.vocabulary import DEFAULT_METHOD, KINDS
import os

if TYPE_CHECKING:
    from brepmatch.inference.network import Network
    from brepmatch.inference.search import Closure
    from brepmatch.loading.part import Part

__all__ = ["DEFAULT_METHOD", "METHODS", "THRESHOLDED", "Matcher", "aligned", "match", "model_variant", "register"]


class Matcher(Protocol):
    def __call__(
        self,
        original: Part,
        updated: Part,
        *,
        seeds: Matches | None = None,
        threshold: float | None = None,
        delta: float | None = None,
    ) -> Matches: ...


def _exact(original: Part, updated: Part, *, seeds=None, threshold=None, delta=None) -> Matches:
    return seeded_base(original, updated, seeds, delta)


def _overlap(original: Part, updated: Part, *, seeds=None, threshold=None, delta=None) -> Matches:
    return overlap_match(original, updated, delta=delta, base=seeded_base(original, updated, seeds, delta))


def _adjacency(original: Part, updated: Part, *, seeds=None, threshold=None, delta=None) -> Matches:
    # loaded only when this method runs: the registry itself loads no method
    from brepmatch.matching.adjacency import adjacency_match

    return adjacency_match(original, updated, delta=delta, base=seeded_base(original, updated, seeds, delta))


_MODELS: dict[str, Network] = {}


def loaded_model(network: str) -> Network:
    """The shipped model of ``network`` (``"model"`` or ``"clr"``), loaded once as a NumPy
    :class:`~brepmatch.inference.network.Network` (no PyTorch); ``BREPMATCH_MODEL`` /
    ``BREPMATCH_CLR_MODEL`` name other files."""
    if network not in _MODELS:
        # loaded only when a learned method runs: the registry itself loads no method
        from brepmatch.inference.network import Network
        from brepmatch.inference.weights import SHIPPED

        env = "BREPMATCH_MODEL" if network == "model" else "BREPMATCH_CLR_MODEL"
        path = os.environ.get(env) or (SHIPPED if network == "model" else SHIPPED.with_name("clr.safetensors"))
        _MODELS[network] = Network.load(path, network=network)
    return _MODELS[network]


#: where the learned matcher's fixed seeds (or, verified, its proposals) come from
SeedSource = Literal["exact", "overlap", "overlap-unique", "adjacency"]


def _start(source: SeedSource, original: Part, updated: Part, delta: float | None) -> Matches:
    if source == "exact":
        return exact_match(original, updated, delta=delta)
    if source == "overlap-unique":
        return unique_face_overlaps(original, updated, delta=delta)
    return (_overlap if source == "overlap" else _adjacency)(original, updated, delta=delta)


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
):
    """The learned matcher; with other than the defaults, its ablations (same model, inference
    changed; :mod:`brepmatch.evaluation.ablations`). ``start``: the method whose matches seed
    the search (exact matching by default). ``verify``: after the search, ``propose``'s
    matches between entities still free are proposed, those the model then scores at least
    ``verify`` are kept, and the search goes on from them. ``closure``: when the search also matches
    the edge between two matched faces (:mod:`brepmatch.matching.closure`). ``vet``: the vertex
    (and edge, and with ``all-…`` exact edge) matches their surroundings contradict are dropped at the end
    (:func:`~brepmatch.matching.closure.without_discordant`)."""

    def run(original: Part, updated: Part, *, seeds=None, threshold=None, delta=None) -> Matches:
        # loaded only when this method runs: the registry itself loads no method
        from brepmatch.inference.defaults import DEFAULT_MARGIN, DEFAULT_THRESHOLD

        base = merge_seeds(seeds, seed_subset(_start(start, original, updated, delta), seed_fraction))
        if translated:
            base = with_translated(original, updated, base, delta)
        t = DEFAULT_THRESHOLD if threshold is None else threshold
        if settled(original, updated, base):  # nothing left to score: the model is not loaded
            return Matches(list(base.faces), list(base.edges), list(base.vertices), method="model", threshold=t)
        # loaded only when this method runs: the registry itself loads no method
        from brepmatch.inference.search import model_match, verified

        net = loaded_model("model")
        m = DEFAULT_MARGIN if margin is None else margin
        opts = dict(threshold=t, iterate=iterate, condition=condition, shifted=shifted, margin=m)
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


#: the default: exact matches plus the faces that overlap one face of the other part and no other
#: are fixed seeds (chosen on validation data in issue 16's fifth round), and when the search
#: stops the sole edge between two matched faces is matched (sixth round; docs/released-pairs.md)
_model = model_variant(start="overlap-unique", closure="end")


def _clr(original: Part, updated: Part, *, seeds=None, threshold=None, delta=None) -> Matches:
    # loaded only when this method runs: the registry itself loads no method
    from brepmatch.inference.clr import DEFAULT_THRESHOLD, clr_match

    model = loaded_model("clr")
    t = DEFAULT_THRESHOLD if threshold is None else threshold
    return clr_match(model, original, updated, seeded_base(original, updated, seeds, delta), threshold=t)


METHODS: dict[str, Callable[..., Matches]] = {
    "exact": _exact,
    "overlap": _overlap,
    "adjacency": _adjacency,
    "model": _model,
    "clr": _clr,
}
#: methods whose result depends on a score threshold (swept by ``evaluate``)
THRESHOLDED: set[str] = {"model", "clr"}


def register(name: str, fn: Callable[..., Matches]) -> None:
    """Add a method to the registry (later issues add overlap, adjacency, clr, model)."""
    METHODS[name] = fn


def match(
    original: Part,
    updated: Part,
    method: str = DEFAULT_METHOD,
    *,
    seeds: Matches | None = None,
    threshold: float | None = None,
    delta: float | None = None,
    align: bool | Alignment = True,
    matcher: Matcher | None = None,
) -> Matches:
    """Match two loaded parts with the named method, after putting the original where the
    updated part lies (``align``: see :func:`aligned`); faces and edges written in pieces or
    split by an edit are then added as ``also``, merged ones as ``merged``
    (:mod:`brepmatch.matching.pieces`), and each match says how it changed
    (:mod:`brepmatch.matching.changes`). Indices refer to the parts as loaded. ``matcher``
    runs instead of the registry's ``method`` (recorded under that name: an evaluation
    ablation)."""
    fn = matcher or METHODS.get(method)
    if fn is None:
        raise BadInputError(f"unknown method {method!r} (available: {', '.join(sorted(METHODS))})")
    original, updated, alignment = aligned(original, updated, align)
    seeds = with_regions(original, updated, alignment, seeds, delta)
    result = with_pieces(original, updated, fn(original, updated, seeds=seeds, threshold=threshold, delta=delta), delta)
    result = with_changes(original, updated, result, alignment, delta)
    result.method = method
    result.alignment = alignment
    result.check_one_to_one()
    return result
