"""The matcher interface, the registry of methods (``brepmatch match --method NAME``) and
:func:`match`, which runs one on a pair.

A matcher takes two loaded parts, optional seed matches and a threshold, and returns
one-to-one :class:`~brepmatch.matching.result.Matches` with scores in [0, 1]. The registry
sits above :mod:`brepmatch.matching` and :mod:`brepmatch.learning` (the learned matcher is one
of its methods), so neither of them imports the other's callers.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING, Protocol

import numpy as np

from brepmatch.errors import BadInputError
from brepmatch.forked import fork_map
from brepmatch.loading.kernel_pass import PARALLEL_MIN_FACES
from brepmatch.loading.part import BodyView, body_part
from brepmatch.matching.alignment import Alignment
from brepmatch.matching.bodies import pair_bodies
from brepmatch.matching.changes import with_changes
from brepmatch.matching.feature_consistency import without_kind_crossings
from brepmatch.matching.overlap import overlap_match, unique_face_overlaps
from brepmatch.matching.patterns import completed_members
from brepmatch.matching.pieces import with_pieces
from brepmatch.matching.prepare import aligned, with_regions
from brepmatch.matching.registration import register as registered
from brepmatch.matching.result import BodyPair, Match, Matches
from brepmatch.matching.seeds import merge_seeds, seeded_base, settled, with_translated
from brepmatch.vocabulary import DEFAULT_METHOD, KINDS, BodyChange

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


def _exact(
    original: Part,
    updated: Part,
    *,
    seeds: Matches | None = None,
    threshold: float | None = None,
    delta: float | None = None,
) -> Matches:
    return seeded_base(original, updated, seeds, delta)


def _overlap(
    original: Part,
    updated: Part,
    *,
    seeds: Matches | None = None,
    threshold: float | None = None,
    delta: float | None = None,
) -> Matches:
    return overlap_match(original, updated, delta=delta, base=seeded_base(original, updated, seeds, delta))


def _adjacency(
    original: Part,
    updated: Part,
    *,
    seeds: Matches | None = None,
    threshold: float | None = None,
    delta: float | None = None,
) -> Matches:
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


def _model(
    original: Part,
    updated: Part,
    *,
    seeds: Matches | None = None,
    threshold: float | None = None,
    delta: float | None = None,
) -> Matches:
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


def _clr(
    original: Part,
    updated: Part,
    *,
    seeds: Matches | None = None,
    threshold: float | None = None,
    delta: float | None = None,
) -> Matches:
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
#: the baselines, measured as they are: their matches are not completed through features
BASELINES: frozenset[str] = frozenset({"exact", "overlap", "adjacency", "clr"})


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
    workers: int = 1,
) -> Matches:
    """Match two loaded parts with the named method, after putting the original where the
    updated part lies (``align``: see :func:`aligned`); faces and edges written in pieces or
    split by an edit are then added as ``also``, merged ones as ``merged``
    (:mod:`brepmatch.matching.pieces`), and each match says how it changed
    (:mod:`brepmatch.matching.changes`); pattern members the method left without partners are
    completed through the features they became (all methods but :data:`BASELINES`:
    :func:`~brepmatch.matching.patterns.completed_members`); a hole or slot changed in kind keeps no entity partner
    (:mod:`brepmatch.matching.feature_consistency`). A part of several bodies is matched body by body: the
    bodies are paired first (:func:`~brepmatch.matching.bodies.pair_bodies`), then each pair's
    entities: a body in place under the file's motion (found, or given as ``align``) under that
    motion, the others under their own, registered pair by pair (unless ``align`` is False).
    Indices refer to the parts as loaded; ``Matches.bodies`` holds the body correspondence.
    ``matcher`` runs instead of the registry's ``method`` (recorded under that name: an
    evaluation ablation). ``workers``: forked processes the body pairs are matched in (where
    there are several and they are large enough to pay for it); the same matches either way."""
    fn = matcher or METHODS.get(method)
    if fn is None:
        raise BadInputError(f"unknown method {method!r} (available: {', '.join(sorted(METHODS))})")
    complete = method not in BASELINES
    if len(original.bodies) > 1 or len(updated.bodies) > 1:
        result = _by_body(original, updated, fn, seeds, threshold, delta, align, workers, complete=complete)
        result = without_kind_crossings(original, updated, result)  # its bodies are modified already
    else:
        result = without_kind_crossings(
            original, updated, _one_body(original, updated, fn, seeds, threshold, delta, align, complete=complete)
        )
        result.bodies = [_settled_pair(0, 0, result, original.counts(), updated.counts())]
    result.method = method
    result.check_one_to_one()
    return result


def _one_body(
    original: Part,
    updated: Part,
    fn: Callable[..., Matches],
    seeds: Matches | None,
    threshold: float | None,
    delta: float | None,
    align: bool | Alignment,
    complete: bool = True,
) -> Matches:
    """The entity matching of one pair of single bodies (see :func:`match`); with ``complete``
    (all but the :data:`BASELINES`), pattern members completed through the features they became
    (:func:`~brepmatch.matching.patterns.completed_members`, on the parts as given: recognition
    is the loaded part's, roles are in each member's frame)."""
    given = (original, updated)
    original, updated, alignment = aligned(original, updated, align)
    seeds = with_regions(original, updated, alignment, seeds, delta)
    found = fn(original, updated, seeds=seeds, threshold=threshold, delta=delta)
    found.alignment = alignment  # the features' places compare under it
    result = with_pieces(original, updated, completed_members(*given, found) if complete else found, delta)
    result = with_changes(original, updated, result, alignment, delta)
    result.alignment = alignment
    return result


def _settled_pair(i: int, j: int, found: Matches, counts_a: dict[str, int], counts_b: dict[str, int]) -> BodyPair:
    """The row of a body pair once its entities are matched: ``unchanged`` or ``moved`` when
    every entity of both is matched and none modified, else ``modified``."""
    whole = all(not found.unmatched(k, "original", counts_a[k]) for k in KINDS) and all(
        not found.unmatched(k, "updated", counts_b[k]) for k in KINDS
    )
    changes = {m.change for k in KINDS for m in found.of(k)}
    moved = found.alignment is not None and found.alignment.applied
    if not whole or "modified" in changes:
        change: BodyChange = "modified"
    else:
        change = "moved" if moved or "moved" in changes else "unchanged"
    transform = found.alignment.matrix if moved and found.alignment is not None else np.eye(4)
    return BodyPair(i, j, change, transform=transform)


def _within(seeds: Matches | None, a: BodyView, b: BodyView) -> Matches | None:
    """The seeds that fall inside one body pair, in the body parts' indices."""
    if seeds is None:
        return None
    out = Matches(method=seeds.method)
    for kind in KINDS:
        ia = {int(w): n for n, w in enumerate(a.of(kind))}
        ib = {int(w): n for n, w in enumerate(b.of(kind))}
        setattr(
            out,
            kind,
            [
                Match(ia[m.original], ib[m.updated], m.score, m.source)
                for m in seeds.of(kind)
                if m.original in ia and m.updated in ib
            ],
        )
    return out


def _lifted(found: Matches, a: BodyView, b: BodyView) -> dict[str, list[Match]]:
    """A body pair's matches in the whole parts' indices."""
    out = {}
    for kind in KINDS:
        oa, ob = a.of(kind), b.of(kind)
        out[str(kind)] = [
            replace(
                m,
                original=int(oa[m.original]),
                updated=int(ob[m.updated]),
                also=tuple(int(ob[x]) for x in m.also),
                merged=tuple(int(oa[x]) for x in m.merged),
            )
            for m in found.of(kind)
        ]
    return out


def _by_body(
    original: Part,
    updated: Part,
    fn: Callable[..., Matches],
    seeds: Matches | None,
    threshold: float | None,
    delta: float | None,
    align: bool | Alignment,
    workers: int = 1,
    complete: bool = True,
) -> Matches:
    """Match two parts of several bodies body by body (see :func:`match`)."""
    if isinstance(align, Alignment):
        whole = align
    else:
        whole = registered(original, updated) if align else Alignment.identity("off")
    rows = pair_bodies(original, updated, whole.matrix if whole.applied else None)
    paired = [row for row in rows if row.original is not None and row.updated is not None]

    def one(n: int) -> Matches:
        row = paired[n]
        a, b = body_part(original, row.original), body_part(updated, row.updated)  # type: ignore[arg-type]
        # a body in place under the file's motion follows it; the others are registered alone
        own: bool | Alignment = whole if row.transform is not None or align is False else True
        return _one_body(a.part, b.part, fn, _within(seeds, a, b), threshold, delta, own, complete=complete)

    big = sum(len(original.bodies[r.original].faces) for r in paired if r.original is not None) >= PARALLEL_MIN_FACES
    found_each = iter(fork_map(one, len(paired), workers if big else 1))
    out = Matches(alignment=whole)
    settled: list[BodyPair] = []
    for row in rows:
        if row.original is None or row.updated is None:
            settled.append(row)
            continue
        a, b = body_part(original, row.original), body_part(updated, row.updated)
        found = next(found_each)
        for kind, ms in _lifted(found, a, b).items():
            getattr(out, kind).extend(ms)
        settled.append(_settled_pair(row.original, row.updated, found, a.part.counts(), b.part.counts()))
        if out.threshold is None:
            out.threshold = found.threshold
    out.bodies = settled
    return out
