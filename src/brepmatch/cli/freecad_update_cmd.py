"""``brepmatch freecad-update DOC.FCStd (OBJECT ... | --all) NEW.step -o OUT.FCStd``."""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING, Any

from brepmatch.errors import BadInputError

if TYPE_CHECKING:
    import argparse

    from brepmatch.cli.types import Subparsers


def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "freecad-update",
        help="replace imported parts in a FreeCAD document by a new file, re-pointing references",
        description="Replace the shapes of the named imported parts (Part::Feature objects; --all: "
        "every one, as FreeCAD imports a STEP assembly one object per body) in DOC.FCStd by their "
        "bodies in NEW, matched body by body; re-point every reference to their faces, edges and "
        "vertices (sketch supports, fillets, PartDesign and FEM references) to the matched ones, "
        "recompute and save as OUT.FCStd. With --all, bodies of NEW that no part pairs with are added "
        "as parts of their own; a part whose body is not in NEW (or is ambiguous) is left as it was. "
        "References brepmatch cannot re-point are dropped (never left naming another element) "
        "and listed. Needs FreeCAD's freecadcmd. Exit codes: 0 every reference re-pointed and every "
        "object recomputed; 3 the document was saved, but a reference was dropped, a part was left "
        "as it was or an object fails to recompute (listed on stderr and in --report); 2 bad input "
        "(nothing saved); 1 internal error.",
    )
    p.add_argument("document", help="FreeCAD document (.FCStd)")
    p.add_argument("objects", nargs="*", metavar="OBJECT", help="an imported part to update: object name or label")
    p.add_argument("new", help="the new version of the parts (STEP, IGES, BREP, .x_t, .x_b)")
    p.add_argument("--all", action="store_true", help="update every imported part of the document (no OBJECT)")
    p.add_argument("-o", "--output", required=True, help="where to save the updated document (.FCStd)")
    p.add_argument("--method", default=None, help="matching method (default: the learned matcher)")
    p.add_argument("--report", metavar="R.json", help="write every reference's outcome here (JSON)")
    return p


def run(args: argparse.Namespace) -> int:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.integrations.freecad_update import FreeCAD, update
    from brepmatch.matching.result import write_json_atomic

    if not args.output.endswith(".FCStd"):
        raise BadInputError(f"-o must name a .FCStd file, got {args.output}")
    if bool(args.objects) == args.all:
        raise BadInputError("name the parts to update, or give --all (not both)")
    freecad = FreeCAD(args.env.freecadcmd, args.env.freecad_timeout_s)
    done = update(
        args.document, None if args.all else args.objects, args.new, args.output, args.method, args.limits, freecad
    )
    if args.report:
        write_json_atomic({"objects": done.objects, "references": done.references, "errors": done.errors}, args.report)
    if not args.quiet:
        moved = sum(bool(r["now"]) for r in done.references)
        which = "every imported part" if args.all else ", ".join(args.objects)
        print(f"updated {which} in {args.document} to {args.new}; wrote {done.output}")
        for o in done.objects:
            print(f"  {_object_line(o)}")
        print(f"  {moved}/{len(done.references)} references re-pointed")
        for o in done.left:
            sys.stderr.write(f"brepmatch: warning: {o['label']} left as it was: its body is {o['why']}\n")
        for r in done.not_repointed:
            sys.stderr.write(
                f"brepmatch: warning: {r['object']}.{r['property']} {r['element']}: {r['answer']}, "
                "not re-pointed (dropped)\n"
            )
        for e in done.errors:
            sys.stderr.write(f"brepmatch: warning: {e['object']} does not recompute ({', '.join(e['state'])})\n")
    return 3 if done.not_repointed or done.errors or done.left else 0


def _object_line(o: dict[str, Any]) -> str:
    """One part's outcome: ``Bracket: updated (moved to Rig/left bracket)``."""
    if o["now"] == "added":
        return f"{o['label']}: added (new in this file, as {o['object']})"
    changes = ", ".join(f"{c['change']}" + (f" to {c['updated']}" if c["updated"] else "") for c in o["bodies"])
    return f"{o['label']}: {o['now']} ({changes})"
