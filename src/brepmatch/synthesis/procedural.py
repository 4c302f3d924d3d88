"""Procedural source parts drawn from a seed, for tests (no corpus needed) and for variety.

:data:`SHAPES` (plates, brackets and housings with holes and bosses) are what ``generate
--procedural`` draws by default. :data:`ALL_SHAPES` add shapes that the corpus of printer parts
lacks and the released Onshape models have (``generate --shapes``): ``shaft`` (turned: steps,
chamfers as cones, fillets as tori, a bore), ``flange`` (a disc with a hub, a bolt circle, a
filleted hub root, a chamfered rim) and ``rounded`` (a plate, bracket or housing with some edges
filleted or chamfered: cylinders, planes and tangent chains). :data:`THIN_SHAPES` are stock far
longer than thick, as many released models are (their largest box extent is over 12 times the
smallest for a quarter of them, ours under 11 for nine in ten): ``sheet`` (a plate 1.5-6 mm
thick, holes, a slot from one edge, sometimes a flange) and ``bar`` (square, flat or round bar,
cross holes, chamfered or rounded ends); ``--shapes thin`` draws them, ``all`` stays as it was."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from brepmatch.features import layout, surfaces
from brepmatch.kernel import ops
from brepmatch.loading.graph import CONCAVE, CONVEX
from brepmatch.loading.part import from_shape

if TYPE_CHECKING:
    from brepmatch.kernel.types import Shape

SHAPES = ("plate", "bracket", "housing")
#: every shape :func:`make_part` builds (``generate --shapes``)
ALL_SHAPES = SHAPES + ("shaft", "flange", "rounded")
#: stock 5 to 150 times as long as thick (kept out of ``all`` so its datasets regenerate as before)
THIN_SHAPES = ("sheet", "bar")
#: every name ``generate --shapes`` takes
KNOWN_SHAPES = ALL_SHAPES + THIN_SHAPES


def _holes(
    shape: Shape,
    rng: np.random.Generator,
    x0: float,
    x1: float,
    y0: float,
    y1: float,
    z0: float,
    height: float,
    count: int,
    rmax: float,
) -> Any:
    for _ in range(count):
        r = float(rng.uniform(0.3, 1.0) * rmax)
        if x1 - x0 <= 4 * r or y1 - y0 <= 4 * r:
            continue  # no room for this hole (a narrow housing floor)
        x = float(rng.uniform(x0 + 2 * r, x1 - 2 * r))
        y = float(rng.uniform(y0 + 2 * r, y1 - 2 * r))
        try:
            shape, _ = ops.cut(shape, ops.cylinder((x, y, z0 - 1.0), (0, 0, 1), r, height + 2.0))
        except ops.OpFailed:
            continue
    return shape


def _round_some(
    shape: Shape,
    rng: np.random.Generator,
    curve: int,
    convexity: int,
    count: int,
    share: tuple[float, float],
    chamfer: bool,
) -> Any:
    """Fillet (or chamfer) up to ``count`` edges of one curve type and convexity, the size a
    ``share`` of the shortest adjacent edge length; the shape unchanged if the kernel fails."""
    part = from_shape(shape)
    code, conv = part.features.edges.curves.code, part.graph.edge_convexity
    cands = np.flatnonzero((code == curve) & (conv == convexity) & ~part.graph.edge_degenerate)
    if len(cands) == 0:
        return shape
    picked = rng.choice(cands, size=min(count, len(cands)), replace=False)
    length = part.features.edge[:, layout.EDGE["length"]][:, 0]
    size = float(rng.uniform(*share) * length[cands].min())
    if curve == surfaces.CIRCLE:  # a circle's length is 2πr: keep the rounding below the radius
        size = min(size, 0.3 * float(length[cands].min()) / (2 * np.pi))
    try:
        new, _ = (ops.chamfer if chamfer else ops.fillet)(shape, [part.index.edges[int(e)] for e in picked], size)
    except ops.OpFailed:
        return shape
    return new if ops.is_valid(new) and ops.solid_count(new) == 1 else shape


def _shaft(rng: np.random.Generator) -> Any:
    """Coaxial cylinders along z (2-5 steps), a bore, chamfered ends, filleted step roots."""
    shape, z = None, 0.0
    radii = rng.uniform(4, 25, size=int(rng.integers(2, 6)))
    for r in radii:
        length = float(rng.uniform(5, 40))
        seg = ops.cylinder((0, 0, z), (0, 0, 1), float(r), length)
        shape = seg if shape is None else ops.fuse(shape, seg)[0]
        z += length
    shape, _ = ops.unify(shape)
    if rng.random() < 0.5:
        shape, _ = ops.cut(shape, ops.cylinder((0, 0, -1.0), (0, 0, 1), float(0.4 * radii.min()), z + 2.0))
    shape = _round_some(shape, rng, surfaces.CIRCLE, CONCAVE, int(rng.integers(1, 4)), (0.1, 0.3), chamfer=False)
    return _round_some(shape, rng, surfaces.CIRCLE, CONVEX, int(rng.integers(1, 3)), (0.05, 0.2), chamfer=True)


def _flange(rng: np.random.Generator) -> Any:
    """A disc with a hub, a bore, a bolt circle, a filleted hub root and a chamfered rim."""
    big, t = float(rng.uniform(20, 60)), float(rng.uniform(4, 12))
    hub, h = float(rng.uniform(0.3, 0.6) * big), float(rng.uniform(5, 30))
    shape, _ = ops.fuse(ops.cylinder((0, 0, 0), (0, 0, 1), big, t), ops.cylinder((0, 0, t), (0, 0, 1), hub, h))
    shape, _ = ops.unify(shape)
    shape = _round_some(shape, rng, surfaces.CIRCLE, CONCAVE, 1, (0.02, 0.06), chamfer=False)
    shape = _round_some(shape, rng, surfaces.CIRCLE, CONVEX, 1, (0.01, 0.03), chamfer=True)
    shape, _ = ops.cut(shape, ops.cylinder((0, 0, -1.0), (0, 0, 1), float(0.5 * hub), t + h + 2.0))
    n, at = int(rng.integers(3, 9)), 0.5 * (big + hub)
    hole = float(min(0.3 * (big - hub), 2 * np.pi * at / n / 3))
    for k in range(n):
        a = 2 * np.pi * k / n
        shape, _ = ops.cut(shape, ops.cylinder((at * np.cos(a), at * np.sin(a), -1.0), (0, 0, 1), hole, t + 2.0))
    return ops.unify(shape)[0]


def _log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(np.exp(rng.uniform(np.log(lo), np.log(hi))))


def _sheet(rng: np.random.Generator) -> Any:
    """A plate 1.5-6 mm thick and 40-450 mm long: holes, often a slot cut in from one long edge,
    sometimes a flange standing along the other (an angle)."""
    w, t = _log_uniform(rng, 40, 450), float(rng.uniform(1.5, 6))
    d = max(float(rng.uniform(0.12, 0.6)) * w, 15.0)
    shape = ops.box((0, 0, 0), (w, d, t))
    if rng.random() < 0.35:
        shape, _ = ops.fuse(shape, ops.box((0, d - t, 0), (w, t, float(rng.uniform(0.1, 0.4)) * d)))
    if rng.random() < 0.5:
        sw, sl = float(rng.uniform(0.04, 0.12)) * w, float(rng.uniform(0.2, 0.5)) * d
        x = float(rng.uniform(0.1, 0.9 - 0.12)) * w
        shape, _ = ops.cut(shape, ops.box((x, -1.0, -1.0), (sw, sl + 1.0, t + 2.0)))
    return _holes(shape, rng, 0, w, 0, d - t, 0, t, int(rng.integers(1, 7)), min(w, d) / 10)


def _bar(rng: np.random.Generator) -> Any:
    """Bar stock 60-400 mm long along x with a 4-15 mm section (square, flat or round): up to
    three cross holes, the ends of a square or flat bar often chamfered or rounded."""
    length, a = _log_uniform(rng, 60, 400), float(rng.uniform(4, 15))
    n = int(rng.integers(0, 4))
    if rng.random() < 0.35:
        shape = ops.cylinder((0, 0, 0), (1, 0, 0), a / 2, length)
        for x in rng.uniform(0.1, 0.9, size=n) * length:
            hole = ops.cylinder((float(x), 0, -a), (0, 0, 1), float(rng.uniform(0.1, 0.3)) * a, 2 * a)
            shape, _ = ops.cut(shape, hole)
        return shape
    b = a * float(rng.uniform(0.3, 1.0))
    shape = _holes(ops.box((0, 0, 0), (length, a, b)), rng, 0, length, 0, a, 0, b, n, a / 4)
    if rng.random() < 0.6:
        chamfer = bool(rng.random() < 0.5)
        shape = _round_some(shape, rng, surfaces.LINE, CONVEX, int(rng.integers(1, 5)), (0.05, 0.25), chamfer)
    return shape


def make_part(seed: int, which: str | None = None, among: tuple[str, ...] = SHAPES) -> Any:
    """A valid single solid (mm) for ``seed``; ``which`` one of :data:`KNOWN_SHAPES` (drawn from
    ``among`` if None; the default draw is what it always was)."""
    rng = np.random.default_rng(seed)
    which = which or str(rng.choice(among))
    if which in ("shaft", "flange"):
        return _checked((_shaft if which == "shaft" else _flange)(rng), which, seed)
    if which in THIN_SHAPES:
        return _checked(ops.unify((_sheet if which == "sheet" else _bar)(rng))[0], which, seed)
    if which == "rounded":
        shape = make_part(seed, str(rng.choice(SHAPES)))
        chamfer = bool(rng.random() < 0.4)
        shape = _round_some(shape, rng, surfaces.LINE, CONVEX, int(rng.integers(1, 5)), (0.05, 0.25), chamfer)
        return _checked(shape, which, seed)
    w, d = float(rng.uniform(30, 120)), float(rng.uniform(20, 80))
    t = float(rng.uniform(3, 12))
    if which == "plate":
        shape = ops.box((0, 0, 0), (w, d, t))
        shape = _holes(shape, rng, 0, w, 0, d, 0, t, int(rng.integers(1, 5)), min(w, d) / 10)
        if rng.random() < 0.6:
            bw = float(rng.uniform(0.2, 0.4) * w)
            boss = ops.box((w / 2 - bw / 2, d / 2 - bw / 4, t), (bw, bw / 2, float(rng.uniform(2, 10))))
            shape, _ = ops.fuse(shape, boss)
    elif which == "bracket":
        h = float(rng.uniform(20, 80))
        shape, _ = ops.fuse(ops.box((0, 0, 0), (w, d, t)), ops.box((0, 0, 0), (t, d, h)))
        shape = _holes(shape, rng, t, w, 0, d, 0, t, int(rng.integers(1, 4)), min(w - t, d) / 8)
        if rng.random() < 0.7:
            r = float(rng.uniform(0.1, 0.3) * min(w, d) / 4)
            slot = ops.cylinder((-1.0, d / 2, t + (h - t) / 2), (1, 0, 0), r, t + 2)
            shape, _ = ops.cut(shape, slot)
    else:
        h = float(rng.uniform(20, 60))
        outer = ops.box((0, 0, 0), (w, d, h))
        inner = ops.box((t, t, t), (w - 2 * t, d - 2 * t, h))
        shape, _ = ops.cut(outer, inner)
        shape = _holes(shape, rng, t, w - t, t, d - t, 0, t, int(rng.integers(1, 4)), min(w, d) / 10)
    shape, _ = ops.unify(shape)
    return _checked(shape, which, seed)


def _checked(shape: Shape, which: str, seed: int) -> Shape:
    if not ops.is_valid(shape) or ops.solid_count(shape) != 1:
        raise ops.OpFailed(f"procedural {which} {seed} is not one valid solid")
    return shape
