"""Procedural source parts: every kind builds one valid solid with the surfaces it promises."""

from collections import Counter

import numpy as np
import pytest

from brepmatch.cli.main import main
from brepmatch.features import surfaces
from brepmatch.kernel import ops
from brepmatch.loading.part import from_shape
from brepmatch.synthesis import procedural

SEEDS = range(6)


def _codes(which: str) -> Counter:
    out = Counter()
    for seed in SEEDS:
        shape = procedural.make_part(seed, which)
        assert ops.is_valid(shape) and ops.solid_count(shape) == 1
        out.update(from_shape(shape).features.surfaces.code.tolist())
    return out


def test_shafts_are_turned_parts_with_cones_and_tori():
    c = _codes("shaft")
    assert set(c) <= {surfaces.PLANE, surfaces.CYLINDER, surfaces.CONE, surfaces.TORUS}
    assert c[surfaces.CONE] > 0 and c[surfaces.TORUS] > 0  # chamfered ends, filleted steps


def test_flanges_have_a_bolt_circle_a_filleted_hub_and_a_chamfered_rim():
    c = _codes("flange")
    assert set(c) <= {surfaces.PLANE, surfaces.CYLINDER, surfaces.CONE, surfaces.TORUS}
    assert c[surfaces.CYLINDER] >= 4 * len(SEEDS) and c[surfaces.TORUS] > 0 and c[surfaces.CONE] > 0


def test_rounded_parts_are_the_classic_kinds_with_rounded_or_chamfered_edges():
    for seed in SEEDS:
        rounded = from_shape(procedural.make_part(seed, "rounded"))
        assert rounded.counts()["faces"] >= 7
    plain = sum(from_shape(procedural.make_part(s, "plate")).counts()["faces"] for s in SEEDS)
    assert sum(from_shape(procedural.make_part(s, "rounded")).counts()["faces"] for s in SEEDS) != plain


def test_the_default_draw_is_the_classic_kinds():
    """Plates, brackets and housings only: planes and cylinders, as before ALL_SHAPES."""
    for seed in range(12):
        codes = set(from_shape(procedural.make_part(seed)).features.surfaces.code.tolist())
        assert codes <= {surfaces.PLANE, surfaces.CYLINDER}


@pytest.mark.parametrize("shapes", ["cube", ""])
def test_generate_refuses_unknown_shapes(tmp_path, shapes, capsys):
    code = main(["generate", "--procedural", "1", "--shapes", shapes, "--out", str(tmp_path / "d"), "--quiet"])
    assert code == 2 and "--shapes" in capsys.readouterr().err


@pytest.mark.parametrize("which", procedural.THIN_SHAPES)
def test_thin_stock_is_many_times_longer_than_thick(which):
    """Sheets and bars: one valid solid of planes and cylinders whose largest box extent is at
    least 5 times its smallest (the released models' thin plates and bars)."""
    for seed in SEEDS:
        shape = procedural.make_part(seed, which)
        assert ops.is_valid(shape) and ops.solid_count(shape) == 1
        part = from_shape(shape)
        box = part.features.bbox()
        extent = np.sort(box[3:] - box[:3])
        assert extent[2] >= 5 * extent[0]
        assert set(part.features.surfaces.code.tolist()) <= {surfaces.PLANE, surfaces.CYLINDER}


def test_shapes_names_expand_all_and_thin_once_each():
    from brepmatch.cli.generate_cmd import _shapes

    assert _shapes("all") == procedural.ALL_SHAPES  # as before thin stock existed
    assert _shapes("thin,bar,plate") == ("sheet", "bar", "plate")
    assert _shapes("all,thin") == procedural.KNOWN_SHAPES
