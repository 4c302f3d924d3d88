"""``brepmatch inspect FILE [--json]``: what index means what."""

from __future__ import annotations

import json
import sys
from collections import Counter
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import argparse
    from collections.abc import Iterable

    from brepmatch.cli.types import Subparsers


def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "inspect",
        help="list a part's entities with their indices and geometry",
        description="List every face, edge and vertex of a part with its index and "
        "geometry (JSON with --json, docs/formats.md; a readable table otherwise).",
    )
    p.add_argument("file", help="STEP, IGES, BREP or Parasolid (.x_t, .x_b) file")
    p.add_argument("--json", action="store_true", help="print every entity as JSON (docs/formats.md)")
    p.add_argument("--all", action="store_true", help="list every entity in the table (default: 20 per type)")
    p.add_argument(
        "--features",
        action="store_true",
        help="also list the holes (simple, counterbored, countersunk; through or blind), slots, bosses, "
        "pockets, fillet and chamfer chains, and the patterns they form (linear, grid, circular, "
        "mirrored), with their faces and sizes (docs/features.md)",
    )
    return p


def _fmt(xs: Iterable[float]) -> str:
    return "(" + ", ".join(f"{x:.4g}" for x in xs) + ")"


def table(d: dict[str, Any], limit: int | None) -> str:
    c = d["counts"]
    lines = [
        f"{d['path']}  [{d['format']}, {d['units']}, {d['solids']} solid(s)]",
        "  " + "  ".join(f"{k} {v}" for k, v in c.items()),
    ]
    for w in d["warnings"]:
        lines.append(f"  warning: {w}")
    surf = Counter(f["surface"] for f in d["faces"])
    curv = Counter(e["curve"] for e in d["edges"])
    conv = Counter(e["convexity"] for e in d["edges"])
    lines.append("  surfaces: " + ", ".join(f"{k} {v}" for k, v in surf.most_common()))
    lines.append("  curves:   " + ", ".join(f"{k} {v}" for k, v in curv.most_common()))
    lines.append("  edges:    " + ", ".join(f"{k} {v}" for k, v in conv.most_common()))
    bodies = d.get("bodies", [])
    if len(bodies) > 1 or any(b["instance"] for b in bodies):
        lines += ["", f"{'body':>6}  {'faces':>6} {'edges':>6} {'vertices':>8}  name (instance path)  at"]
        for k, b in enumerate(bodies):
            where = f"  ({'/'.join(b['instance'])})" if b["instance"] else ""
            at = _fmt(b["placement"][3:12:4])  # the placement's translation
            n = b["counts"]
            lines.append(f"{k:>6}  {n['faces']:>6} {n['edges']:>6} {n['vertices']:>8}  {b['name']}{where}  {at}")
    sections = [
        (
            "faces",
            f"{'face':>6}  {'surface':<10} {'area':>12}  centroid",
            lambda f: f"{f['index']:>6}  {f['surface']:<10} {f['area']:>12.4f}  {_fmt(f['centroid'])}",
        ),
        (
            "edges",
            f"{'edge':>6}  {'curve':<10} {'length':>12}  {'convexity':<10} vertices  centroid",
            lambda e: (
                f"{e['index']:>6}  {e['curve']:<10} {e['length']:>12.4f}  {e['convexity']:<10} "
                f"{e['vertices'][0]:>4} {e['vertices'][1]:>4}  {_fmt(e['centroid'])}"
            ),
        ),
        ("vertices", f"{'vertex':>6}  point", lambda v: f"{v['index']:>6}  {_fmt(v['point'])}"),
    ]
    for key, head, row in sections:
        items = d[key]
        lines += ["", head]
        shown = items if limit is None else items[:limit]
        lines += [row(x) for x in shown]
        if len(shown) < len(items):
            lines.append(f"{'':>6}  ... {len(items) - len(shown)} more (use --all)")
    return "\n".join(lines)


def _ids(xs: list[int], most: int = 8) -> str:
    return " ".join(map(str, xs[:most])) + (f" +{len(xs) - most}" if len(xs) > most else "")


def features_table(d: dict[str, Any], limit: int | None) -> str:
    """The features of ``inspect --json --features``'s form, as text (mm, degrees)."""
    rows: list[tuple[str, str]] = []
    for h in d["holes"]:
        steps = " then ".join(f"Ø{dia:.4g} x {t:.4g}" for dia, t in h["steps"])
        rows.append(
            ("hole", f"{h['form']}, {'through' if h['through'] else 'blind'}, {steps}  at {_fmt(h['position'])}")
        )
    for x in d["slots"]:
        size = f"{x['width']:.4g} wide, {x['length']:.4g} long, {x['depth']:.4g} deep"
        rows.append(("slot", f"{'through' if x['through'] else 'blind'}, {size}  at {_fmt(x['position'])}"))
    for x in d["bosses"]:
        rows.append(("boss", f"Ø{x['diameter']:.4g}, {x['height']:.4g} high  at {_fmt(x['position'])}"))
    for x in d["pockets"]:
        corner = f", corners r{x['corner_radius']:.4g}" if x["corner_radius"] else ""
        size = f"{x['length']:.4g} x {x['width']:.4g}, {x['depth']:.4g} deep{corner}"
        rows.append(("pocket", f"{size}  at {_fmt(x['position'])}"))
    for x in d["fillets"]:
        rows.append((x["kind"], f"r{x['radius']:.4g}, {x['length']:.4g} long, {len(x['faces'])} face(s)"))
    for x in d["chamfers"]:
        size = " x ".join(f"{v:.4g}" for v in x["distances"])
        rows.append(("chamfer", f"{size}, {x['length']:.4g} long, {len(x['faces'])} face(s)"))
    counts: dict[str, int] = {}
    lines = ["", f"{'feature':>12}  what, size (mm)  faces"]
    feats = [("hole", "holes"), ("slot", "slots"), ("boss", "bosses"), ("pocket", "pockets")]
    faces_of = (
        [f["faces"] for _, key in feats for f in d[key]]
        + [f["faces"] for f in d["fillets"]]
        + [f["faces"] for f in d["chamfers"]]
    )
    shown = rows if limit is None else rows[:limit]
    for (kind, text), faces in zip(shown, faces_of, strict=False):
        k = counts[kind] = counts.get(kind, -1) + 1
        lines.append(f"{kind + ' ' + str(k):>12}  {text}  faces {_ids(faces)}")
    if len(shown) < len(rows):
        lines.append(f"{'':>12}  ... {len(rows) - len(shown)} more (use --all)")
    if not rows:
        lines.append(f"{'':>12}  no hole, slot, boss, pocket, fillet or chamfer")
    lines += ["", f"{'pattern':>12}  {'kind':<9} {'of':<7} {'count':>7} {'pitch':>16}  members"]
    for k, p in enumerate(d["patterns"]):
        unit = "°" if p["kind"] == "circular" else " mm"
        count = " x ".join(map(str, p["counts"]))
        pitch = " x ".join(f"{x:.4g}" for x in p["pitches"]) + unit
        lines.append(f"{k:>12}  {p['kind']:<9} {p['of']:<7} {count:>7} {pitch:>16}  {_ids(p['members'], 12)}")
    if not d["patterns"]:
        lines.append(f"{'':>12}  no pattern")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.loading.part import describe_file

    d = describe_file(args.file, limits=args.limits, features=args.features)
    if args.json:
        json.dump(d, sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        print(table(d, None if args.all else 20))
        if args.features:
            print(features_table(d, None if args.all else 20))
    if not args.quiet and not args.json:
        for w in d["warnings"]:
            sys.stderr.write(f"brepmatch: warning: {args.file}: {w}\n")
    return 0
