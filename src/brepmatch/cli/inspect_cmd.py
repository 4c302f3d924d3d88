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
        help="also list the holes (simple, counterbored, countersunk; through or blind) and the patterns "
        "they form (linear, grid, circular), with their faces and sizes",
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
    """The holes and patterns of ``inspect --json --features``'s form, as text (mm, degrees)."""
    holes, patterns = d["holes"], d["patterns"]
    lines = ["", f"{'hole':>6}  {'form':<12} {'through':<7} {'diameter':>10} {'depth':>10}  opening  faces"]
    shown = holes if limit is None else holes[:limit]
    for k, h in enumerate(shown):
        lines.append(
            f"{k:>6}  {h['form']:<12} {'yes' if h['through'] else 'blind':<7} {h['diameter']:>10.4g} "
            f"{h['depth']:>10.4g}  {_fmt(h['position'])}  {_ids(h['faces'])}"
        )
    if len(shown) < len(holes):
        lines.append(f"{'':>6}  ... {len(holes) - len(shown)} more (use --all)")
    if not holes:
        lines.append(f"{'':>6}  no hole")
    lines += ["", f"{'pattern':>7}  {'kind':<9} {'count':>7} {'pitch':>16}  holes"]
    for k, p in enumerate(patterns):
        unit = "°" if p["kind"] == "circular" else " mm"
        count = " x ".join(map(str, p["counts"]))
        pitch = " x ".join(f"{x:.4g}" for x in p["pitches"]) + unit
        lines.append(f"{k:>7}  {p['kind']:<9} {count:>7} {pitch:>16}  {_ids(p['members'], 12)}")
    if not patterns:
        lines.append(f"{'':>7}  no pattern of holes")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.loading.part import describe_file

    d = describe_file(args.file, limits=args.limits, holes=args.features)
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
