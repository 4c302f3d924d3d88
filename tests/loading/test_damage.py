"""Damaged files are refused or loaded with a warning that says what the reader lost, never
loaded quietly as another part."""

from __future__ import annotations

import json
import re

import parts
import pytest

from brepmatch.cli.main import main
from brepmatch.errors import BadInputError
from brepmatch.loading.part import load


def _damaged(step_file, how: str):
    path = step_file(parts.box_with_holes())
    lines = path.read_text().splitlines()
    points = [i for i, line in enumerate(lines) if "CARTESIAN_POINT" in line]
    if how == "cut":  # lines cut in half: the parser fails on them and drops what refers to them
        for i in points[::7]:
            lines[i] = lines[i][: len(lines[i]) // 2]
    else:  # a coordinate of every 3-d point garbled into a huge number
        for i in points:
            if lines[i].count(",") == 3:
                lines[i] = re.sub(r"\(([-0-9.E+]+),", "(1.E+99,", lines[i], count=1)
    path.write_text("\n".join(lines) + "\n")
    return path


def test_clean_file_loads_without_warnings(step_file):
    assert load(step_file(parts.box_with_holes())).warnings == []


def test_parse_failures_are_counted_in_a_warning(step_file, tmp_path, capsys):
    path = _damaged(step_file, "cut")
    try:
        part = load(path)
    except BadInputError:
        return  # refused outright is fine too
    assert any("failures parsing the file" in w for w in part.warnings)
    out = tmp_path / "m.json"
    assert main(["match", str(path), str(path), "--method", "exact", "-o", str(out)]) == 0
    assert "failures parsing" in capsys.readouterr().err
    assert any("failures parsing" in w for w in json.loads(out.read_text())["original"]["warnings"])
    strict = tmp_path / "s.json"
    assert main(["match", str(path), str(path), "--method", "exact", "-o", str(strict), "--strict"]) == 2
    assert "refused under --strict" in capsys.readouterr().err and not strict.exists()


def test_huge_coordinate_is_refused(step_file, capsys):
    path = _damaged(step_file, "huge")
    with pytest.raises(BadInputError, match="not finite|over the .* limit"):
        load(path)
    assert main(["inspect", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err


def _with_unset_names(step_file):
    """A clean file as many exporters write it: ``$`` where a name or description is required."""
    path = step_file(parts.box_with_holes())
    text = path.read_text()
    text, n = re.subn(r"PRODUCT_DEFINITION_SHAPE\('[^']*','[^']*',", "PRODUCT_DEFINITION_SHAPE('',$,", text)
    text, m = re.subn(r"SHAPE_REPRESENTATION\('[^']*',", "SHAPE_REPRESENTATION($,", text)
    assert n and m
    path.write_text(text)
    return path


def test_an_unset_name_is_not_damage(step_file, capsys):
    path = _with_unset_names(step_file)
    assert load(path).warnings == []
    assert main(["match", str(path), str(path), "--method", "exact", "--strict"]) == 0
    assert "damaged" not in capsys.readouterr().err


def test_the_warning_names_the_entities_that_failed(step_file):
    path = step_file(parts.box_with_holes())
    text, n = re.subn(r"(ADVANCED_FACE\('[^']*',\(#\d+\),#\d+),\.T\.\)", r"\1,.Q.)", path.read_text(), count=1)
    assert n == 1  # a face's orientation flag garbled: the parser fails on that face
    path.write_text(text)
    note = next(w for w in load(path).warnings if "failures parsing" in w)
    assert re.search(r"1 failures parsing the file and 0 turning it into a shape \(on #\d+ AdvancedFace\)", note), note


def test_damaged_numbers_are_noted_read_in_a_child_or_not(step_file):
    """A direction garbled into a huge number still reads as a direction: the note on the
    file's numbers (scanned beside the reading child, or in this process) says so, once."""
    path = step_file(parts.box_with_holes())
    lines = path.read_text().splitlines()
    at = next(i for i, line in enumerate(lines) if "DIRECTION(" in line and line.count(",") == 3)
    lines[at] = re.sub(r"\(([-0-9.E+]+),", "(5.E+08,", lines[at], count=1)
    path.write_text("\n".join(lines) + "\n")
    for isolate in (True, False):
        notes = [w for w in load(path, isolate=isolate).warnings if "hold numbers beyond" in w]
        assert len(notes) == 1 and notes[0].startswith("1 points or directions"), isolate
