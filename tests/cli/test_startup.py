"""The command line starts without the heavy libraries: help and argument errors need none."""

from __future__ import annotations

import subprocess
import sys

HEAVY = ("torch", "torch_geometric", "OCP", "numpy", "matplotlib")


def _loaded_after(code: str) -> list[str]:
    probe = f"import sys\n{code}\nsys.stderr.write('LOADED:' + ','.join(m for m in {HEAVY!r} if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    return [m for m in out.stderr.rpartition("LOADED:")[2].strip().split(",") if m]


def test_help_imports_no_heavy_library():
    for argv in (["--help"], ["match", "--help"], ["transfer", "--help"], ["render", "--help"]):
        code = f"from brepmatch.cli.main import main\ntry:\n    main({argv!r})\nexcept SystemExit:\n    pass"
        assert _loaded_after(code) == [], argv


def test_import_brepmatch_is_lazy_and_complete():
    assert _loaded_after("import brepmatch") == []
    import brepmatch

    for name in brepmatch.__all__:
        assert getattr(brepmatch, name) is not None
    assert set(brepmatch.__all__) <= set(dir(brepmatch))


def test_vocabulary_agrees_with_the_registries():
    from brepmatch.matching.methods import METHODS
    from brepmatch.vocabulary import DEFAULT_METHOD, METHOD_NAMES

    assert set(METHOD_NAMES) <= set(METHODS) and DEFAULT_METHOD in METHOD_NAMES
