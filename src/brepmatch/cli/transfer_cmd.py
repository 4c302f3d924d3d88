"""``brepmatch transfer OLD NEW [-o NEW_OUT.step] [--refs REFS.json [--answers A.json]]``."""

from __future__ import annotations

import json
import sys
from typing import TYPE_CHECKING, Any

from brepmatch.cli.pair_args import add_scale_argument, paired
from brepmatch.errors import BadInputError

if TYPE_CHECKING:
    import argparse

    from brepmatch.cli.types import Subparsers
    from brepmatch.loading.part import Part
    from brepmatch.matching.result import Matches


def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "transfer",
        help="carry the original's names, colours and references over to the updated part",
        description="Match NEW to OLD (or read --matches), then write NEW as STEP with the names, "
        "colours and layers of OLD's faces, edges and vertices on their matched entities (-o), "
        "and/or answer a list of references to OLD's entities (--refs): matched, split, merged, "
        "ambiguous or lost.",
    )
    p.add_argument("old", help="original part (its STEP names, colours and layers are carried)")
    p.add_argument("new", help="updated part")
    p.add_argument(
        "-o",
        "--output",
        metavar="NEW_OUT.step",
        help="write the updated part here: .step/.stp with the attributes carried; .brep: the shape "
        "exactly as matched (OpenCASCADE BREP, the element order the answers refer to)",
    )
    p.add_argument("--refs", metavar="REFS.json", help="references to answer (see docs/formats.md)")
    p.add_argument("--answers", metavar="A.json", help="write the answers here (default: stdout; '-': stdout)")
    p.add_argument("--matches", help="use this matches file instead of matching")
    p.add_argument("--method", default=None, help="matching method when no --matches is given")
    add_scale_argument(p)
    return p


def run(args: argparse.Namespace) -> int:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.loading.part import load
    from brepmatch.matching.result import check_writable

    if not args.output and not args.refs:
        raise BadInputError("nothing to do: give -o NEW_OUT.step, --refs REFS.json, or both")
    if args.output and not args.output.lower().endswith((".step", ".stp", ".brep")):
        raise BadInputError(f"-o must name a .step, .stp or .brep file, got {args.output}")
    for out in (args.output, args.answers if args.answers != "-" else None):
        if out:
            check_writable(out)  # before the work whose result goes there
    refs = None
    if args.refs:
        # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
        from brepmatch.transfer.refs import read_refs

        refs = read_refs(args.refs)
    old, new = load(args.old, limits=args.limits), load(args.new, limits=args.limits)
    if refs is not None:
        # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
        from brepmatch.transfer.refs import check_refs

        check_refs(refs, old)  # a bad reference is refused before the matching work
    matches = paired(args, old, new).matches
    if args.output and args.output.lower().endswith(".brep"):
        # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
        from brepmatch.transfer.write import write_brep_atomic

        write_brep_atomic(new.shape, args.output)
    elif args.output:
        # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
        from brepmatch.transfer.write import write_transferred

        done = write_transferred(old, new, matches, args.output)
        if not args.quiet:
            got = ", ".join(f"{n} {k}" for k, n in done.carried.items())
            sys.stderr.write(f"brepmatch: wrote {done.path}: attributes carried onto {got}\n")
    if refs is not None:
        _answer(args, refs, old, new, matches)
    return 0


def _answer(args: argparse.Namespace, refs: list[Any], old: Part, new: Part, matches: Matches) -> None:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.matching.result import write_json_atomic
    from brepmatch.transfer.refs import answers_document, resolve

    answers = resolve(refs, old, new, matches)
    data = answers_document(answers, old, new, matches.method)
    if args.answers and args.answers != "-":
        write_json_atomic(data, args.answers)
    else:
        sys.stdout.write(json.dumps(data, indent=1) + "\n")
    if not args.quiet:
        tally: dict[str, int] = {}
        for a in answers:
            tally[a.answer] = tally.get(a.answer, 0) + 1
        sys.stderr.write("brepmatch: references: " + ", ".join(f"{n} {k}" for k, n in tally.items()) + "\n")
