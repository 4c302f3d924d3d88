"""The matcher interface and the registry of methods (``brepmatch match --method NAME``).

A matcher takes two loaded parts, optional seed matches and a threshold, and returns
one-to-one :class:`~brepmatch.matching.result.Matches` with scores in [0, 1].
"""

from __future__ import annotations

from typing import Callable, Protocol

import numpy as np

from brepmatch.errors import BadInputError
from brepmatch.matching.alignment import Alignment
from brepmatch.matching.changes import with_changes
from brepmatch.matching.exact import exact_match
from brepmatch.matching.pieces import with_pieces
from brepmatch.matching.result import KINDS, Match, Matches
from brepmatch.vocabulary import DEFAULT_METHOD


class Matcher(Protocol):
    def __call__(
        self,
        original,
        updated,
        *,
        seeds: Matches | None = None,
        threshold: float | None = None,
        delta: float | None = None,
    ) -> Matches: ...


def merge_seeds(seeds: Matches | None, found: Matches) -> Matches:
    """Seeds first (kept as given, source ``seed``), then every found match that touches no
    seeded index. The result is one-to-one."""
    if seeds is None:
        return found
    out = Matches(method=found.method, threshold=found.threshold)
    for kind in KINDS:
        given = [Match(m.original, m.updated, 1.0, "seed", m.also) for m in seeds.of(kind)]
        used_a = {m.original for m in given}
        used_b = {m.updated for m in given}
        rest = [m for m in found.of(kind) if m.original not in used_a and m.updated not in used_b]
        setattr(out, kind, given + rest)
    return out


def _seeded_base(original, updated, seeds, delta) -> Matches:
    """Exact matches with the seeds put first (seeds win any conflict)."""
    return merge_seeds(seeds, exact_match(original, updated, delta=delta))


def _exact(original, updated, *, seeds=None, threshold=None, delta=None) -> Matches:
    return _seeded_base(original, updated, seeds, delta)


def _overlap(original, updated, *, seeds=None, threshold=None, delta=None) -> Matches:
    from brepmatch.matching.overlap import overlap_match

    return overlap_match(original, updated, delta=delta, base=_seeded_base(original, updated, seeds, delta))


def _adjacency(original, updated, *, seeds=None, threshold=None, delta=None) -> Matches:
    from brepmatch.matching.adjacency import adjacency_match

    return adjacency_match(original, updated, delta=delta, base=_seeded_base(original, updated, seeds, delta))


_MODELS: dict[str, object] = {}


def _loaded(kind: str):
    """The shipped model of ``kind`` (``BREPMATCH_MODEL`` / ``BREPMATCH_CLR_MODEL`` override)."""
    import os

    if kind not in _MODELS:
        from brepmatch.learning.weights import SHIPPED, load_model

        env = "BREPMATCH_MODEL" if kind == "model" else "BREPMATCH_CLR_MODEL"
        default = SHIPPED if kind == "model" else SHIPPED.with_name("clr.safetensors")
        _MODELS[kind] = load_model(os.environ.get(env) or default, kind=kind)[0]
    return _MODELS[kind]


def _seed_subset(base: Matches, fraction: float) -> Matches:
    """A fixed pseudo-random ``fraction`` of the exact matches of each type (for ablations)."""

    out = Matches(method=base.method, threshold=base.threshold)
    for kind in KINDS:
        ms = base.of(kind)
        keep = np.random.default_rng(0).permutation(len(ms))[: int(round(fraction * len(ms)))]
        setattr(out, kind, [ms[i] for i in sorted(keep)])
    return out


def with_translated(original, updated, base: Matches, delta: float | None = None) -> Matches:
    """``base`` plus the matches of rigidly moved regions (:mod:`brepmatch.matching.translated`)
    among the entities it leaves free: the learned matcher's seeds."""
    from brepmatch.matching.translated import translated_match

    return joined(base, translated_match(original, updated, base, delta=delta))


def joined(first: Matches, more: Matches) -> Matches:
    """``first``'s matches then ``more``'s (which must be disjoint from them), with ``first``'s
    method and threshold."""
    out = Matches(method=first.method, threshold=first.threshold)
    for kind in KINDS:
        setattr(out, kind, list(first.of(kind)) + list(more.of(kind)))
    return out


def model_seeds(original, updated, delta: float | None = None) -> Matches:
    """What ``--method model`` starts from without user seeds: the exact matches plus the
    translated matches of rigidly moved regions."""
    return with_translated(original, updated, exact_match(original, updated, delta=delta), delta)


def settled(original, updated, base: Matches) -> bool:
    """Whether ``base`` leaves nothing to match: for every entity type, every original or every
    updated entity is matched."""
    co, cu = original.counts(), updated.counts()
    return all(
        len(set(base.claimed(k, "original"))) >= co[k] or len(set(base.claimed(k, "updated"))) >= cu[k] for k in KINDS
    )


def _model_variant(
    iterate: bool = True,
    condition: bool = True,
    seed_fraction: float = 1.0,
    margin: float | None = None,
    shifted: bool = True,
    translated: bool = True,
    adjacency: bool = False,
):
    """The learned matcher; with other than the defaults, its ablations (same model, inference
    changed). ``adjacency``: seeded with adjacency propagation's matches instead of the exact ones."""

    def run(original, updated, *, seeds=None, threshold=None, delta=None) -> Matches:
        from brepmatch.learning.defaults import DEFAULT_MARGIN, DEFAULT_THRESHOLD

        start = _adjacency(original, updated, delta=delta) if adjacency else exact_match(original, updated, delta=delta)
        base = merge_seeds(seeds, _seed_subset(start, seed_fraction))
        if translated:
            base = with_translated(original, updated, base, delta)
        t = DEFAULT_THRESHOLD if threshold is None else threshold
        if settled(original, updated, base):  # nothing left to score: no model, no PyTorch
            return Matches(list(base.faces), list(base.edges), list(base.vertices), method="model", threshold=t)
        from brepmatch.learning.infer import model_match

        return model_match(
            _loaded("model"),
            original,
            updated,
            base,
            threshold=t,
            iterate=iterate,
            condition=condition,
            shifted=shifted,
            margin=DEFAULT_MARGIN if margin is None else margin,
        )

    return run


_model = _model_variant()


def _clr(original, updated, *, seeds=None, threshold=None, delta=None) -> Matches:
    from brepmatch.learning.clr import DEFAULT_THRESHOLD, clr_match

    model = _loaded("clr")
    t = DEFAULT_THRESHOLD if threshold is None else threshold
    return clr_match(model, original, updated, _seeded_base(original, updated, seeds, delta), threshold=t)


METHODS: dict[str, Callable[..., Matches]] = {
    "exact": _exact,
    "overlap": _overlap,
    "adjacency": _adjacency,
    "model": _model,
    "clr": _clr,
}
#: ablations of the learned matcher, for ``evaluate``: seeded with exact matches only (no
#: translated ones), and from there: without the shift-predicted candidates (static candidates
#: only); without the ambiguity margin, and from there single-shot scoring, matches hidden from
#: the model, only 30 % / none of the exact matches as seeds
ABLATIONS: dict[str, Callable[..., Matches]] = {
    "model-untranslated": _model_variant(translated=False),
    "model-static": _model_variant(shifted=False, translated=False),
    "model-nomargin": _model_variant(margin=0.0, translated=False),
    "model-single": _model_variant(iterate=False, margin=0.0, translated=False),
    "model-nocond": _model_variant(condition=False, margin=0.0, translated=False),
    "model-seed30": _model_variant(seed_fraction=0.3, margin=0.0, translated=False),
    "model-seed0": _model_variant(seed_fraction=0.0, margin=0.0, translated=False),
    "model-adjacency": _model_variant(adjacency=True),
}
METHODS.update(ABLATIONS)
#: methods whose result depends on a score threshold (swept by ``evaluate``)
THRESHOLDED: set[str] = {"model", "clr", *ABLATIONS}


def register(name: str, fn: Callable[..., Matches]) -> None:
    """Add a method to the registry (later issues add overlap, adjacency, clr, model)."""
    METHODS[name] = fn


def aligned(original, updated, align: bool | Alignment = True):
    """(original, updated as matched, alignment). The alignment's motion carries the original
    onto the updated part (registered when ``align`` is True, :mod:`brepmatch.matching.registration`;
    given as an :class:`Alignment`; none when False). Its inverse is put on the updated part,
    so the pair is matched in the original's frame: every method compares positions alike
    either way, and the learned matcher sees parts as they were designed, as in training."""
    from brepmatch.loading.part import placed
    from brepmatch.matching.registration import register

    if isinstance(align, Alignment):
        alignment = align
    else:
        alignment = register(original, updated) if align else Alignment.identity("off")
    if alignment.applied:
        updated = placed(updated, np.linalg.inv(alignment.matrix))
    return original, updated, alignment


def with_regions(
    original, updated, alignment: Alignment, seeds: Matches | None, delta: float | None = None
) -> Matches | None:
    """``seeds`` plus the matches of the regions the registration found moved rigidly apart
    from its motion (``alignment.regions``), each under its translation relative to the motion
    (in the original's frame), among what exact matching and the earlier regions leave free."""
    if not alignment.regions:
        return seeds
    from brepmatch.matching.exact import Tolerances
    from brepmatch.matching.translated import confirmed_under

    tol = Tolerances.for_pair(original, updated, delta)
    r, t = alignment.matrix[:3, :3], alignment.matrix[:3, 3]
    settled = merge_seeds(seeds, exact_match(original, updated, delta=delta))
    found = Matches(method="translated")
    for region in alignment.regions:
        more = confirmed_under(original, updated, joined(settled, found), r.T @ (region.matrix[:3, 3] - t), tol)
        found = joined(found, more)
    return joined(seeds, found) if seeds is not None else found


def match(
    original,
    updated,
    method: str = DEFAULT_METHOD,
    *,
    seeds: Matches | None = None,
    threshold: float | None = None,
    delta: float | None = None,
    align: bool | Alignment = True,
) -> Matches:
    """Match two loaded parts with the named method, after putting the original where the
    updated part lies (``align``: see :func:`aligned`); faces and edges written in pieces or
    split by an edit are then added as ``also``, merged ones as ``merged``
    (:mod:`brepmatch.matching.pieces`), and each match says how it changed
    (:mod:`brepmatch.matching.changes`). Indices refer to the parts as loaded."""
    try:
        fn = METHODS[method]
    except KeyError:
        raise BadInputError(f"unknown method {method!r} (available: {', '.join(sorted(METHODS))})") from None
    original, updated, alignment = aligned(original, updated, align)
    seeds = with_regions(original, updated, alignment, seeds, delta)
    result = with_pieces(original, updated, fn(original, updated, seeds=seeds, threshold=threshold, delta=delta), delta)
    result = with_changes(original, updated, result, alignment, delta)
    result.method = method
    result.alignment = alignment
    result.check_one_to_one()
    return result
