"""The matcher interface, the registry of methods (``brepmatch match --method NAME``) and
:func:`match`, which runs one on a pair.

A matcher takes two loaded parts, optional seed matches and a threshold, and returns
one-to-one :class:`~brepmatch.matching.result.Matches` with scores in [0, 1]. The registry
sits above :mod:`brepmatch.matching` and :mod:`brepmatch.learning` (the learned matcher is one
of its methods), so neither of them imports the other's callers.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable, Protocol

from brepmatch.errors import BadInputError
from brepmatch.matching.alignment import Alignment
from brepmatch.matching.changes import with_changes
from brepmatch.matching.overlap import overlap_match, unique_face_overlaps
from brepmatch.matching.pieces import with_pieces
from brepmatch.matching.prepare import aligned, with_regions
from brepmatch.matching.result import Matches
from brepmatch.matching.seeds import merge_seeds, seeded_base, settled, with_translated
from brepmatch.vocabulary import DEFAULT_METHOD

if TYPE_CHECKING:
    from brepmatch.inference.network import Network
    from brepmatch.loading.part import Part

__all__ = ["DEFAULT_METHOD", "METHODS", "THRESHOLDED", "Matcher", "aligned", "match", "register", "use_weights"]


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


#: the learned matchers' weights files; None: the ones shipped in the package
_WEIGHTS: dict[str, str | None] = {"model": None, "clr": None}
_MODELS: dict[tuple[str, str | None], Network] = {}


def use_weights(model: str | None = None, clr: str | None = None) -> None:
    """Which weights files the learned matcher (``model``) and the contrastive baseline
    (``clr``) load in this process from now on; None: the shipped ones. Front ends call it
    once, with what the user chose (``BREPMATCH_MODEL``, ``BREPMATCH_CLR_MODEL``)."""
    _WEIGHTS.update(model=model, clr=clr)


def loaded_model(network: str) -> Network:
    """The model of ``network`` (``"model"`` or ``"clr"``) from the file :func:`use_weights`
    chose, loaded once per file as a NumPy :class:`~brepmatch.inference.network.Network` (no
    PyTorch)."""
    key = (network, _WEIGHTS[network])
    if key not in _MODELS:
        # loaded only when a learned method runs: the registry itself loads no method
        from brepmatch.inference.network import Network
        from brepmatch.inference.weights import SHIPPED

        path = key[1] or (SHIPPED if network == "model" else SHIPPED.with_name("clr.safetensors"))
        _MODELS[key] = Network.load(path, network=network)
    return _MODELS[key]


def _model(original: Part, updated: Part, *, seeds=None, threshold=None, delta=None) -> Matches:
    """The default: the learned matcher's search, seeded.

    1. Fixed seeds: the user's, then exact matches and the faces that overlap one face of the
       other part and no other (:func:`~brepmatch.matching.overlap.unique_face_overlaps`), then
       the matches of regions that moved rigidly (:func:`~brepmatch.matching.seeds.with_translated`).
    2. Nothing left free: done, without loading the model.
    3. Else the model grows the seeds one-to-one, down to ``threshold`` (default 0.7), leaving
       pairs with a close rival unmatched (:func:`~brepmatch.inference.search.model_match`);
       when it stops, the sole edge between two matched faces is matched too.
    """
    # loaded only when this method runs: the registry itself loads no method
    from brepmatch.inference.defaults import DEFAULT_MARGIN, DEFAULT_THRESHOLD

    base = merge_seeds(seeds, unique_face_overlaps(original, updated, delta=delta))
    base = with_translated(original, updated, base, delta)
    t = DEFAULT_THRESHOLD if threshold is None else threshold
    if settled(original, updated, base):
        return Matches(list(base.faces), list(base.edges), list(base.vertices), method="model", threshold=t)
    # loaded only when this method runs: the registry itself loads no method
    from brepmatch.inference.search import model_match

    return model_match(
        loaded_model("model"), original, updated, base, threshold=t, margin=DEFAULT_MARGIN, closure="end"
    )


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
    """Add a method to the registry under ``name`` (for plug-ins; ``match --method NAME`` runs it)."""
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
