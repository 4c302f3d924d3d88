"""``brepmatch annotate PART -o OUT.step --name Face13="datum A" --colour Face13=#e5322d``."""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import argparse

    from brepmatch.cli.types import Subparsers


def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "annotate",
        help="write a part as STEP with names and colours put on its faces, edges or vertices",
        description=(
            "Write PART as AP214 STEP with its own names, colours and layers, and those given here on top: "
            "the way to name a face ('datum A') for 'diff --only-named' or 'transfer' when the CAD system "
            "at hand writes none. ENTITY is FaceN / EdgeN / VertexN (FreeCAD's names, from 1) or face:N / "
            "edge:N / vertex:N (the indices 'inspect' and 'diff' print, from 0). A product tree is kept. "
            "Exit codes: 0 written, 2 bad input, 1 internal error."
        ),
    )
    p.add_argument("part", help="the part (STEP, IGES, BREP or Parasolid)")
    p.add_argument("-o", "--output", required=True, help="STEP file to write")
    p.add_argument("--name", action="append", default=[], metavar="ENTITY=TEXT", help="name an entity (repeatable)")
    p.add_argument(
        "--colour", action="append", default=[], metavar="ENTITY=#RRGGBB", help="colour an entity (repeatable)"
    )
    return p


def _pairs(items: list[str], what: str) -> list[tuple[str, str]]:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.errors import BadInputError

    out = []
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip() or not value:
            raise BadInputError(f"--{what} takes ENTITY=VALUE, got {item!r}")
        out.append((key.strip(), value))
    return out


def run(args: argparse.Namespace) -> int:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.errors import BadInputError
    from brepmatch.loading.part import load
    from brepmatch.matching.result import check_writable
    from brepmatch.transfer.annotate import annotated, colour, entity
    from brepmatch.transfer.write import write_with_attributes

    if not args.output.lower().endswith((".step", ".stp")):
        raise BadInputError(f"-o must name a .step file, got {args.output!r}")
    names, colours = _pairs(args.name, "name"), _pairs(args.colour, "colour")
    if not names and not colours:
        raise BadInputError("nothing to put on the part: give --name or --colour")
    check_writable(args.output)
    part = load(args.part, limits=args.limits)
    attrs = annotated(part, {entity(k, part): v for k, v in names}, {entity(k, part): colour(v) for k, v in colours})
    write_with_attributes(part, attrs, args.output)
    if not args.quiet:
        for w in part.warnings:
            sys.stderr.write(f"brepmatch: warning: {part.path}: {w}\n")
        print(f"wrote {args.output}: {len(names)} names, {len(colours)} colours put on {part.path}")
    return 0
