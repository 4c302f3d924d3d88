"""The core install matches without the extras, and a command that needs a missing extra says
which one in one line (exit 2)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from brepmatch.cli.main import main
from brepmatch.errors import BadInputError
from brepmatch.extras import EXTRAS, need
from brepmatch.loading.part import example_pair

EXTRA_MODULES = [m for _, modules in EXTRAS.values() for m in modules]


def test_match_inspect_and_transfer_load_no_extra(tmp_path):
    old, new = example_pair()
    code = (
        "import sys\nfrom brepmatch.cli.main import main\n"
        f"assert main(['match', {str(old)!r}, {str(new)!r}, '--quiet', '-o', {str(tmp_path / 'm.json')!r}]) == 0\n"
        f"assert main(['inspect', {str(old)!r}, '--quiet']) == 0\n"
        f"assert main(['transfer', {str(old)!r}, {str(new)!r}, '-o', {str(tmp_path / 'n.step')!r}, '--quiet']) == 0\n"
        f"print('EXTRAS:' + ','.join(m for m in {EXTRA_MODULES!r} if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.rpartition("EXTRAS:")[2].strip() == ""


@pytest.mark.parametrize("extra", sorted(EXTRAS))
def test_a_missing_extra_is_named(extra, monkeypatch):
    monkeypatch.setitem(sys.modules, EXTRAS[extra][1][0], None)  # as if not installed
    with pytest.raises(BadInputError, match=rf"pip install 'brepmatch\[{extra}\]'"):
        need(extra, "this")


def test_the_command_line_names_the_extra_in_one_line(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "dask", None)
    old, new = example_pair()
    (tmp_path / "pairs.csv").write_text(f"original,updated\n{old},{new}\n")
    code = main(["match", "--pairs", str(tmp_path / "pairs.csv"), "-o", str(tmp_path / "out"), "--workers", "2", "-q"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "pip install 'brepmatch[cluster]'" in err
