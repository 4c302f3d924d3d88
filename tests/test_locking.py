"""One writer per output folder: a second run on a folder another run holds exits 2 at once."""

from __future__ import annotations

import pytest

from brepmatch.cli.main import main
from brepmatch.errors import BadInputError
from brepmatch.locking import output_lock


def test_second_writer_is_refused_and_the_lock_is_dropped_after(tmp_path):
    with output_lock(tmp_path / "out", "generate"):
        with pytest.raises(BadInputError, match="brepmatch generate .* is writing here"):
            with output_lock(tmp_path / "out", "generate"):
                pass
    with output_lock(tmp_path / "out", "generate"):  # released when the block ended
        pass


@pytest.mark.parametrize(
    "argv",
    [
        ["generate", "--procedural", "1", "--out", "{out}"],
        ["evaluate", "{out}", "--methods", "exact", "--out", "{out}"],
        ["train", "{out}", "--out", "{out}.safetensors"],
    ],
)
def test_commands_refuse_a_folder_in_use(tmp_path, capsys, argv):
    out = tmp_path / "data"
    held = out.with_suffix(".training") if argv[0] == "train" else out
    with output_lock(held, "test"):
        code = main([a.replace("{out}", str(out)) for a in argv])
    err = capsys.readouterr().err
    assert code == 2 and "is writing here" in err
