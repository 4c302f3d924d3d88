"""A part's bodies: one per solid, named and placed by the file's product tree where it has one,
holding disjoint entities that cover the part, in the whole part's index order."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import parts
import pytest

from brepmatch.cli.main import main
from brepmatch.kernel.assembly import solids_of
from brepmatch.kernel.io import write_step
from brepmatch.kernel.topology import extract
from brepmatch.kernel.xde import write_step_assembly
from brepmatch.loading.part import body_part, from_shape, load, placed
from brepmatch.vocabulary import KINDS


def _moved(x: float, y: float = 0.0, z: float = 0.0, turn: float = 0.0) -> np.ndarray:
    c, s = np.cos(turn), np.sin(turn)
    return np.array([[c, -s, 0, x], [s, c, 0, y], [0, 0, 1, z], [0, 0, 0, 1.0]])


def _cover(part) -> None:
    """Every entity in exactly one body."""
    for kind in KINDS:
        held = np.concatenate([b.of(kind) for b in part.bodies])
        assert sorted(held.tolist()) == list(range(part.counts()[kind])), kind


def test_one_body_per_solid_without_a_product_tree():
    part = from_shape(parts.multi_solid())
    assert [b.name for b in part.bodies] == ["solid 1", "solid 2", "solid 3"]
    assert [len(b.faces) for b in part.bodies] == [6, 6, 3]
    assert all(b.instance == () and np.allclose(b.placement, np.eye(4)) for b in part.bodies)
    _cover(part)


def test_a_single_solid_is_one_body():
    part = from_shape(parts.box_with_holes())
    assert len(part.bodies) == 1 and part.bodies[0].solid == 0
    _cover(part)


def test_a_sheet_is_a_body_of_its_own():
    part = from_shape(parts.single_face_sheet())
    assert [(b.name, b.solid) for b in part.bodies] == [("sheet", -1)]
    _cover(part)


@pytest.fixture(scope="module")
def assembly(tmp_path_factory):
    """Two instances of one bracket and one of a pin, each placed: a STEP assembly."""
    path = tmp_path_factory.mktemp("asm") / "asm.step"
    places = [_moved(0, 0, 0), _moved(100, 0, 0, np.pi / 2), _moved(0, 50, 10)]
    write_step_assembly(
        "Rig",
        [("Bracket", parts.box_with_holes()), ("Pin", parts.cylinder())],
        [(0, "left bracket", places[0]), (0, "right bracket", places[1]), (1, "pin", places[2])],
        path,
    )
    return path, places


def test_the_product_tree_names_and_places_every_body(assembly):
    path, places = assembly
    part = load(path)
    assert part.warnings == []
    got = {b.instance: b for b in part.bodies}
    assert set(got) == {("Rig", "left bracket"), ("Rig", "right bracket"), ("Rig", "pin")}
    for (name, instance), at in zip(
        [("Bracket", "left bracket"), ("Bracket", "right bracket"), ("Pin", "pin")], places
    ):
        body = got[("Rig", instance)]
        assert body.name == name and body.label == f"Rig/{instance}"
        assert np.allclose(body.placement, at, atol=1e-9)
    _cover(part)
    # the two brackets hold the same geometry, moved: same counts, centroids a placement apart
    left, right = got[("Rig", "left bracket")], got[("Rig", "right bracket")]
    assert [len(left.of(k)) for k in KINDS] == [len(right.of(k)) for k in KINDS]


def test_moving_a_part_moves_its_bodies(assembly):
    path, _ = assembly
    part = load(path)
    turn = _moved(5, 6, 7, 0.3)
    for before, after in zip(part.bodies, placed(part, turn).bodies):
        assert np.allclose(after.placement, turn @ before.placement)
        assert all(np.array_equal(before.of(k), after.of(k)) for k in KINDS)


def test_inspect_lists_the_bodies(assembly, capsys):
    path, _ = assembly
    assert main(["inspect", str(path)]) == 0
    out = capsys.readouterr().out
    assert "Bracket  (Rig/left bracket)" in out and "Pin  (Rig/pin)" in out
    assert main(["inspect", str(path), "--json"]) == 0
    import json

    bodies = json.loads(capsys.readouterr().out)["bodies"]
    assert [b["instance"] for b in bodies] == [["Rig", "left bracket"], ["Rig", "right bracket"], ["Rig", "pin"]]


def _same_arrays(cut, alone, what: str) -> None:
    for name, value in vars(cut).items():
        other = getattr(alone, name)
        if isinstance(value, np.ndarray):
            assert value.shape == other.shape, f"{what}.{name}"
            assert np.allclose(value, other, atol=1e-9, equal_nan=True), f"{what}.{name}"
        elif hasattr(value, "__dataclass_fields__"):
            _same_arrays(value, other, f"{what}.{name}")


@pytest.mark.parametrize("shape", [parts.multi_solid, parts.placed_solids, parts.freeform_beside_a_far_box])
def test_a_body_cut_from_the_part_is_the_body_read_alone(shape):
    """The fast path (graph and features cut from the whole part's) against the reference (the
    body's solid read by the kernel again): the same graph and the same features, free-form
    geometry recognised within its own body's tolerance, not the whole file's."""
    whole = from_shape(shape())
    assert len(whole.bodies) > 1
    for k, body in enumerate(whole.bodies):
        view = body_part(whole, k)
        alone = from_shape(solids_of(whole.shape)[body.solid])
        _same_arrays(view.part.graph, alone.graph, "graph")
        _same_arrays(view.part.features, alone.features, "features")
        assert [b.name for b in view.part.bodies] == [body.name]
        for kind in KINDS:
            assert view.of(kind).tolist() == body.of(kind).tolist()
            assert view.part.counts()[kind] == len(body.of(kind))


@pytest.mark.parametrize("shape", [parts.multi_solid, parts.placed_solids, parts.freeform_beside_a_far_box])
def test_the_kernel_pass_body_by_body_in_workers_is_the_one_pass(shape, monkeypatch):
    """The fast path (each solid read in a forked worker, joined) against the reference (one
    pass over the whole part): the same graph and the same features."""
    from brepmatch.loading import kernel_pass  # the threshold is lowered for small parts

    monkeypatch.setattr(kernel_pass, "PARALLEL_MIN_FACES", 1)
    one = from_shape(shape())
    graph, feats, walked = kernel_pass.kernel_pass_by_body(one.shape, workers=2)
    assert walked is None  # the workers did run
    _same_arrays(graph, one.graph, "graph")
    _same_arrays(feats, one.features, "features")
    whole = extract(one.shape)[1]
    joined = kernel_pass.joined_raw(
        [extract(s)[1] for s in solids_of(one.shape)], [len(extract(s)[0].vertices) for s in solids_of(one.shape)]
    )
    for name, value in vars(whole).items():
        assert np.array_equal(value, getattr(joined, name)), name


def test_parts_whose_solids_share_entities_are_read_in_one_pass(monkeypatch):
    """A face outside every solid, or a face two solids share: not disjoint solids, the
    one-process pass (the whole part's index comes back)."""
    from OCP.BRep import BRep_Builder  # a loose face added to a compound

    from brepmatch.loading import kernel_pass  # the rule that picks the pass

    monkeypatch.setattr(kernel_pass, "PARALLEL_MIN_FACES", 1)
    loose = parts.multi_solid()
    BRep_Builder().Add(loose, parts.single_face_sheet())
    for comp in (loose, parts.solids_sharing_a_face()):
        assert kernel_pass.disjoint_solid_counts(comp, solids_of(comp)) is None
        assert kernel_pass.kernel_pass_by_body(comp, workers=2)[2] is not None
    comp = parts.multi_solid()
    counts = kernel_pass.disjoint_solid_counts(comp, solids_of(comp))
    assert counts is not None and counts.tolist() == [[6, 12, 8], [6, 12, 8], [3, 3, 2]]


@pytest.mark.parametrize("which", ["example", "assembly", "multisolid"])
def test_describing_a_file_equals_describing_its_loaded_part(which, tmp_path):
    """``inspect``'s reading path (the shape left in the reading child) says what the loaded
    part says: every entity, attribute, body, warning, hole and pattern."""
    from brepmatch.loading.part import describe_file, example_pair

    if which == "example":
        path = example_pair()[0]
    elif which == "assembly":
        path = Path(__file__).resolve().parents[2].parent / "shared" / "assemblies" / "Manta_M4P_Din_Mount_2pc.step"
        if not path.exists():
            pytest.skip("needs ../shared/assemblies")
    else:
        path = tmp_path / "two.step"
        write_step(parts.multi_solid(), path)
    assert describe_file(path, features=True) == load(path).describe(features=True)
