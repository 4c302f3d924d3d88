"""Write docs/reference/cli.md from the command line's own argparse definitions:

    python scripts/cli_reference.py          # (re)write the page
    python scripts/cli_reference.py --check  # exit 1 when the page is not what the parser says

tests/docs/test_docs.py checks that the committed page is current.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "reference" / "cli.md"
#: the help texts are wrapped at this width, whatever the terminal
WIDTH = "100"

HEAD = """# Command line

Generated from the argparse definitions by `python scripts/cli_reference.py` (a test checks
that this page is current). Every command also takes `-q/--quiet` (print nothing but errors)
and `--strict` (refuse a file the reader reports losses or repairs for).

## Exit codes

| code | meaning |
| --- | --- |
| 0 | done (`diff`: no change of the `--fail-on` classes) |
| 1 | internal error, with one line naming it (`BREPMATCH_DEBUG=1` shows the traceback); `diff`: something changed |
| 2 | bad usage or input: one line on stderr naming the file and the problem, no output left; `diff`: any trouble |
| 3 | `freecad-update`: written, but an object failed to recompute or a reference was dropped (see its `--help`) |
| 130 | interrupted |
"""


def page() -> str:
    """The page's text, from the parser."""
    sys.path.insert(0, str(ROOT / "src"))
    from brepmatch.cli.main import build_parser

    before = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = WIDTH  # argparse wraps at the terminal's width
    try:
        parser = build_parser()
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        parts = [HEAD]
        for name, cmd in sub.choices.items():
            text = cmd.format_help().replace("usage: brepmatch", "brepmatch", 1).rstrip()
            parts.append(f"## `brepmatch {name}`\n\n```text\n{text}\n```\n")
    finally:
        if before is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = before
    return "\n".join(parts)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args()
    text = page()
    if args.check:
        sys.exit(0 if PAGE.read_text() == text else 1)
    PAGE.write_text(text)
    print(f"wrote {PAGE}")


if __name__ == "__main__":
    main()
