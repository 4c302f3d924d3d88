"""How the pairs of one or more datasets differ: part size and counts, surface types, the share
of entities exact matching settles, how much of the part changed and how far and how much the
truly matched faces moved and changed. One column per dataset, so a generator can be set to
look like the data it should imitate (issue 16: our variations against the released pairs).

Faces that the truth leaves unjudged (``unlabelled``) are left out of every share.

    python benchmarks/dataset_profile.py data/xt-onshape:test data/complete:val [--limit N]
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass, field

import numpy as np

from brepmatch.evaluation.harness import dataset_pairs
from brepmatch.features import layout
from brepmatch.kernel.geometry import SURFACE_TYPES
from brepmatch.loading.part import load
from brepmatch.matching.exact import exact_match
from brepmatch.matching.result import KINDS, read_json

F = layout.FACE


@dataclass
class Profile:
    """Per-pair observations of one dataset split (lists, one entry per pair or per face)."""

    faces: list[int] = field(default_factory=list)
    diag: list[float] = field(default_factory=list)
    surface: np.ndarray = field(default_factory=lambda: np.zeros(len(SURFACE_TYPES)))
    exact: dict[str, list[float]] = field(default_factory=lambda: {k: [] for k in KINDS})
    no_partner: list[float] = field(default_factory=list)  # share of updated faces new in the pair
    lost: list[float] = field(default_factory=list)  # share of original faces without partner
    changed: list[float] = field(default_factory=list)  # share of true face pairs exact misses
    move: list[float] = field(default_factory=list)  # per changed true face pair: centroid shift / diag
    area: list[float] = field(default_factory=list)  # per changed true face pair: |log area ratio|
    same_area: list[float] = field(default_factory=list)  # per pair: share of changed true pairs with area within 1e-4
    split: list[float] = field(default_factory=list)  # per changed true pair: another updated face on its surface
    merged: list[float] = field(default_factory=list)  # per changed true pair: another original face on it


def same_surface(a, i: int, b, j: int, tol: float) -> bool:
    """Face i of part a and face j of part b lie on one surface (same type, axis and radii, and
    plane offset or axis line within ``tol`` mm): a piece of a split face, or a merged one."""
    fa, fb = a.features.face, b.features.face
    if a.features.surfaces.code[i] != b.features.surfaces.code[j]:
        return False
    ax, bx = fa[i, F["axis"]], fb[j, F["axis"]]
    if abs(abs(float(ax @ bx)) - 1) > 1e-6 or np.abs(fa[i, F["radius"]] - fb[j, F["radius"]]).max() > tol:
        return False
    d = fb[j, F["origin"]] - fa[i, F["origin"]]
    off = abs(float(d @ ax)) if a.features.surfaces.code[i] == 0 else float(np.linalg.norm(d - (d @ ax) * ax))
    return off <= tol


def observe(prof: Profile, pair_dir) -> None:
    """Add one pair's observations."""
    a, b = load(pair_dir / "original.step", isolate=False), load(pair_dir / "updated.step", isolate=False)
    truth, raw = read_json(pair_dir / "truth.json", counts=(a.counts(), b.counts()))
    skip_u = set(raw.get("unlabelled", {}).get("updated", {}).get("faces", ()))
    skip_o = set(raw.get("unlabelled", {}).get("original", {}).get("faces", ()))
    ex = exact_match(a, b)
    nb = b.counts()
    prof.faces.append(nb["faces"])
    d = b.size()
    prof.diag.append(d)
    prof.surface += np.bincount(b.features.surfaces.code, minlength=len(SURFACE_TYPES))
    for k in KINDS:
        prof.exact[k].append(len(ex.of(k)) / max(nb[k], 1))
    pairs = [(m.original, m.updated) for m in truth.faces]
    judged_u = nb["faces"] - len(skip_u)
    judged_o = a.counts()["faces"] - len(skip_o)
    prof.no_partner.append(1 - len(pairs) / max(judged_u, 1))
    prof.lost.append(1 - len(pairs) / max(judged_o, 1))
    settled = {(m.original, m.updated) for m in ex.faces}
    moved = [(o, u) for o, u in pairs if (o, u) not in settled]
    prof.changed.append(len(moved) / max(len(pairs), 1))
    ca, cb = a.features.face[:, F["centroid"]], b.features.face[:, F["centroid"]]
    aa, ab = a.features.face[:, F["area"]][:, 0], b.features.face[:, F["area"]][:, 0]
    same = 0
    for o, u in moved:
        prof.move.append(float(np.linalg.norm(cb[u] - ca[o])) / d)
        r = abs(np.log(max(ab[u], 1e-12) / max(aa[o], 1e-12)))
        prof.area.append(float(r))
        same += r < 1e-4
        tol = 1e-5 * d
        prof.split.append(any(same_surface(a, o, b, k, tol) for k in range(nb["faces"]) if k != u))
        prof.merged.append(any(same_surface(a, k, b, u, tol) for k in range(a.counts()["faces"]) if k != o))
    if moved:
        prof.same_area.append(same / len(moved))


def _q(xs, qs=(0.5, 0.9)) -> str:
    if not len(xs):
        return "-"
    return " / ".join(f"{np.quantile(xs, q):.3g}" for q in qs)


def table(names: list[str], profs: list[Profile]) -> str:
    """Rows of figures, one column per dataset."""
    rows = [
        ("pairs", lambda p: f"{len(p.faces)}"),
        ("updated faces, median / 90 %", lambda p: _q(p.faces)),
        ("part diagonal mm, median / 90 %", lambda p: _q(p.diag)),
        *((f"exact settles {k}, mean", (lambda kind: lambda p: f"{np.mean(p.exact[kind]):.1%}")(k)) for k in KINDS),
        ("updated faces with no partner, mean", lambda p: f"{np.mean(p.no_partner):.1%}"),
        ("original faces lost, mean", lambda p: f"{np.mean(p.lost):.1%}"),
        ("true face pairs exact misses, mean", lambda p: f"{np.mean(p.changed):.1%}"),
        ("  of them area unchanged (1e-4), mean", lambda p: f"{np.mean(p.same_area):.1%}" if p.same_area else "-"),
        ("  centroid shift / diagonal, median / 90 %", lambda p: _q(p.move)),
        ("  |log area ratio|, median / 90 %", lambda p: _q(p.area)),
        ("  |log area ratio| > 1 (2.7-fold)", lambda p: f"{np.mean(np.asarray(p.area) > 1):.1%}" if p.area else "-"),
        ("  split (another updated piece on it)", lambda p: f"{np.mean(p.split):.1%}" if p.split else "-"),
        ("  merged (another original on it)", lambda p: f"{np.mean(p.merged):.1%}" if p.merged else "-"),
    ]
    top = np.argsort(-sum(p.surface / max(p.surface.sum(), 1) for p in profs))[:6]
    for t in top:
        rows.append(
            (
                f"faces {SURFACE_TYPES[t]}",
                (lambda code: lambda p: f"{p.surface[code] / max(p.surface.sum(), 1):.1%}")(t),
            )
        )
    w = max(len(r[0]) for r in rows) + 2
    out = [" " * w + "".join(f"{n:>24}" for n in names)]
    out += [f"{label:<{w}}" + "".join(f"{fn(p):>24}" for p in profs) for label, fn in rows]
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("datasets", nargs="+", help="DATASET:SPLIT (split defaults to test)")
    ap.add_argument("--limit", type=int, default=None, help="at most N pairs per dataset")
    ap.add_argument("--json", default=None, help="also write the raw observations here")
    args = ap.parse_args()
    from tqdm import tqdm

    names, profs = [], []
    for spec in args.datasets:
        path, _, split = spec.partition(":")
        prof = Profile()
        for d in tqdm(dataset_pairs(path, split or "test")[: args.limit], desc=spec, unit="pair"):
            observe(prof, d)
        names.append(spec.rstrip("/").split("/")[-1])
        profs.append(prof)
    print(table(names, profs))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({n: {"move": p.move, "area": p.area, "faces": p.faces} for n, p in zip(names, profs)}, fh)


if __name__ == "__main__":
    main()
