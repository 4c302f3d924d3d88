"""Running the command line in-process for the CLI tests."""

from __future__ import annotations

from brepmatch.cli.main import main


def run(capsys, *argv: str) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of ``brepmatch ARGV``."""
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err
