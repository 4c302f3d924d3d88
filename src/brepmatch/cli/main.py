"""``brepmatch``: one entry point, sub-commands. Exit 0 ok, 2 bad usage or input, 1 internal error."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Mapping
from dataclasses import replace
from typing import NoReturn

from brepmatch import __version__
from brepmatch.cli import (
    annotate_cmd,
    diff_cmd,
    evaluate_cmd,
    freecad_update_cmd,
    generate_bodies_cmd,
    generate_cmd,
    import_xt_cmd,
    inspect_cmd,
    match_cmd,
    render_cmd,
    report_cmd,
    serve_cmd,
    train_cmd,
    transfer_cmd,
    view_cmd,
)
from brepmatch.errors import BadInputError
from brepmatch.settings import from_environment
from brepmatch.threads import configure

COMMANDS = (
    inspect_cmd,
    match_cmd,
    diff_cmd,
    transfer_cmd,
    annotate_cmd,
    freecad_update_cmd,
    generate_cmd,
    generate_bodies_cmd,
    train_cmd,
    evaluate_cmd,
    view_cmd,
    render_cmd,
    report_cmd,
    serve_cmd,
    import_xt_cmd,
)

#: the commands that run the learned matcher or train it: the ones ``--threads`` changes
RUN_A_MODEL = (
    match_cmd,
    diff_cmd,
    transfer_cmd,
    freecad_update_cmd,
    train_cmd,
    evaluate_cmd,
    view_cmd,
    render_cmd,
    report_cmd,
    serve_cmd,
)


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, exit 2
        sys.stderr.write(f"brepmatch: error: {message} (see '{self.prog} --help')\n")
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="brepmatch", description="Match the faces, edges and vertices of an updated CAD part to the original's."
    )
    parser.add_argument("--version", action="version", version=f"brepmatch {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for cmd in COMMANDS:
        p = cmd.add_parser(sub)
        p.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
        if cmd in RUN_A_MODEL:
            p.add_argument(
                "--threads",
                type=int,
                metavar="N",
                help="threads for the learned matcher (default: half the CPUs this process may use; BREPMATCH_THREADS)",
            )
        p.add_argument(
            "--strict",
            action="store_true",
            help="refuse a file the reader reports losses or repairs for (default: warn)",
        )
        p.set_defaults(run=cmd.run)
    return parser


def main(argv: list[str] | None = None, environ: Mapping[str, str] | None = None) -> int:
    """Run one command line; returns its exit code. ``environ`` (default: ``os.environ``) is read
    here, once (:func:`~brepmatch.settings.from_environment`), and what it sets is passed down."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        env = from_environment(environ)
    except BadInputError as exc:
        sys.stderr.write(f"brepmatch: error: {exc}\n")
        return 2
    if getattr(args, "threads", None) is not None and args.threads < 1:
        sys.stderr.write("brepmatch: error: --threads must be at least 1\n")
        return 2
    configure(getattr(args, "threads", None) or env.threads)
    if env.model or env.clr_model or "brepmatch.methods" in sys.modules:
        # loaded only when other weights are asked for (or an earlier run in this process chose
        # some): start-up loads no numerical library
        from brepmatch.methods import use_weights

        use_weights(env.model, env.clr_model)
    args.env = env
    args.limits = replace(env.limits, strict=env.limits.strict or bool(getattr(args, "strict", False)))
    return _run(args, env.debug)


def _run(args: argparse.Namespace, debug: bool) -> int:
    """Run the chosen command, turning errors into the exit codes of the contract."""
    try:
        return int(args.run(args) or 0)
    except BadInputError as exc:
        sys.stderr.write(f"brepmatch: error: {exc}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("brepmatch: interrupted\n")
        return 130
    except BrokenPipeError:
        return 0
    except Exception as exc:  # noqa: BLE001 - the one place internal errors are reported
        if debug:
            raise
        sys.stderr.write(
            f"brepmatch: internal error: {type(exc).__name__}: {exc} (set BREPMATCH_DEBUG=1 for the traceback)\n"
        )
        return int(getattr(args, "internal_error_code", 1))  # diff: 1 means "changed"


def entry() -> None:
    """The ``brepmatch`` command: :func:`main`, then a quick exit.

    Unloading the CAD kernel's libraries at interpreter exit takes about 0.35 s (their static
    destructors; ``benchmarks/speed.py``), a fifth of a small match. Once the command has
    returned, every file it wrote is complete (outputs are written to a temporary name and
    renamed) and its worker processes are joined, so the process flushes its streams and
    leaves without that teardown. Where the kernel was never loaded it exits normally.
    """
    code = main()
    if "OCP" not in sys.modules:
        sys.exit(code)
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe: nothing more to say
            pass
    os._exit(code)


if __name__ == "__main__":
    entry()
