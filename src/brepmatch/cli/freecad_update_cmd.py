"""``brepmatch freecad-update DOC.FCStd OBJECT NEW.step -o OUT.FCStd``."""

from __future__ import annotations

import sys

from brepmatch.errors import BadInputError


def add_parser(sub):
    p = sub.add_parser(
        "freecad-update",
        help="replace an imported part in a FreeCAD document by a new file, re-pointing references",
        description="Replace the shape of OBJECT (an imported Part::Feature) in DOC.FCStd by NEW, "
        "re-point every reference to its faces, edges and vertices (sketch supports, fillets, "
        "PartDesign and FEM references) to the matched ones, recompute and save as OUT.FCStd. "
        "References brepmatch cannot re-point are dropped (never left naming another element) "
        "and listed. Needs FreeCAD's freecadcmd. Exit codes: 0 every reference re-pointed and every "
        "object recomputed; 3 the document was saved, but a reference was dropped or an object fails "
        "to recompute (listed on stderr and in --report); 2 bad input (nothing saved); 1 internal error.",
    )
    p.add_argument("document", help="FreeCAD document (.FCStd)")
    p.add_argument("object", help="the imported part: object name or label")
    p.add_argument("new", help="the new version of the part (STEP, IGES, BREP, .x_t, .x_b)")
    p.add_argument("-o", "--output", required=True, help="where to save the updated document (.FCStd)")
    p.add_argument("--method", default=None, help="matching method (default: the learned matcher)")
    p.add_argument("--report", metavar="R.json", help="write every reference's outcome here (JSON)")
    return p


def run(args) -> int:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.integrations.freecad_update import FreeCAD, update
    from brepmatch.matching.result import write_json_atomic

    if not args.output.endswith(".FCStd"):
        raise BadInputError(f"-o must name a .FCStd file, got {args.output}")
    freecad = FreeCAD(args.env.freecadcmd, args.env.freecad_timeout_s)
    done = update(args.document, args.object, args.new, args.output, args.method, args.limits, freecad)
    if args.report:
        write_json_atomic({"references": done.references, "errors": done.errors}, args.report)
    if not args.quiet:
        moved = sum(bool(r["now"]) for r in done.references)
        print(f"updated {args.object} in {args.document} to {args.new}; wrote {done.output}")
        print(f"  {moved}/{len(done.references)} references re-pointed")
        for r in done.not_repointed:
            sys.stderr.write(
                f"brepmatch: warning: {r['object']}.{r['property']} {r['element']}: {r['answer']}, "
                "not re-pointed (dropped)\n"
            )
        for e in done.errors:
            sys.stderr.write(f"brepmatch: warning: {e['object']} does not recompute ({', '.join(e['state'])})\n")
    return 3 if done.not_repointed or done.errors else 0
