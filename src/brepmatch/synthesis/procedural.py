"""Procedural source parts: plates, brackets and housings with holes, bosses, pockets and
fillets, drawn from a seed. For tests (no corpus needed) and for extra variety."""

from __future__ import annotations

import numpy as np

from brepmatch.kernel import ops

KINDS = ("plate", "bracket", "housing")


def _holes(shape, rng, x0, x1, y0, y1, z0, height, count, rmax):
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


def make_part(seed: int, kind: str | None = None):
    """A valid single solid (mm) for ``seed``; ``kind`` one of :data:`KINDS` (drawn if None)."""
    rng = np.random.default_rng(seed)
    kind = kind or str(rng.choice(KINDS))
    w, d = float(rng.uniform(30, 120)), float(rng.uniform(20, 80))
    t = float(rng.uniform(3, 12))
    if kind == "plate":
        shape = ops.box((0, 0, 0), (w, d, t))
        shape = _holes(shape, rng, 0, w, 0, d, 0, t, int(rng.integers(1, 5)), min(w, d) / 10)
        if rng.random() < 0.6:
            bw = float(rng.uniform(0.2, 0.4) * w)
            boss = ops.box((w / 2 - bw / 2, d / 2 - bw / 4, t), (bw, bw / 2, float(rng.uniform(2, 10))))
            shape, _ = ops.fuse(shape, boss)
    elif kind == "bracket":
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
    if not ops.is_valid(shape) or ops.solid_count(shape) != 1:
        raise ops.OpFailed(f"procedural {kind} {seed} is not one valid solid")
    return shape
