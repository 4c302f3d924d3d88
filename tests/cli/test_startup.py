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
    from brepmatch.methods import METHODS
    from brepmatch.vocabulary import DEFAULT_METHOD, METHOD_NAMES

    assert set(METHOD_NAMES) <= set(METHODS) and DEFAULT_METHOD in METHOD_NAMES


def test_a_file_matched_against_itself_never_loads_the_model(tmp_path):
    """Exact matching settles everything: the learned matcher (and PyTorch) stay unloaded,
    and the answer is the one the model path gives."""
    from brepmatch.loading.part import example_pair

    old, _ = example_pair()
    code = (
        "from brepmatch.cli.main import main\n"
        f"assert main(['match', {str(old)!r}, {str(old)!r}, '--quiet', '-o', {str(tmp_path / 'm.json')!r}]) == 0"
    )
    assert "torch" not in _loaded_after(code)
    import json

    from brepmatch.inference.search import model_match
    from brepmatch.loading.part import load
    from brepmatch.matching.exact import exact_match
    from brepmatch.methods import loaded_model, match

    p = load(old)
    got = json.loads((tmp_path / "m.json").read_text())
    assert got["method"] == "model" and got["summary"]["faces"]["matched"] == p.counts()["faces"]
    want = model_match(loaded_model("model"), p, p, exact_match(p, p))
    assert [(m.original, m.updated) for m in match(p, p).faces] == [(m.original, m.updated) for m in want.faces]
