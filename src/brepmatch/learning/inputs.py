from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import torch
from safetensors import safe_open
from safetensors.torch import load_file, save_file

from brepmatch.features import layout
from brepmatch.features.edges import EDGE_SAMPLES
from brepmatch.features.frame import Frame
from brepmatch.inference.arrays import TYPES, PartArrays, pair_frame, part_arrays
from brepmatch.matching.result import Matches
from brepmatch.vocabulary import KINDS

if TYPE_CHECKING:
    from brepmatch.loading.part import Part

__all__ = ["TYPES", "PairTensors", "PartTensors", "pair_tensors", "part_tensors"]


@dataclass
class PartTensors:
    """One part's inputs (normalised in its pair's frame) and incidences (int64)."""

    x: dict[str, torch.Tensor]  # per type: (n, d) float32
    grid: torch.Tensor  # (F, 7, G, G) float32
    samples: torch.Tensor  # (E, 6·S) float32: edge samples flattened
    pos: dict[str, torch.Tensor]  # faces/edges/vertices: (n, 3) centroids / points in the frame
    code: dict[str, torch.Tensor]  # faces: surface code, edges: curve code
    loop_face: torch.Tensor
    coedge_loop: torch.Tensor
    coedge_edge: torch.Tensor
    edge_vertices: torch.Tensor  # (E, 2), -1 possible
    face_adjacency: torch.Tensor  # (K, 2)

    def counts(self) -> dict[str, int]:
        return {t: int(self.x[t].shape[0]) for t in TYPES}

    def arrays(self) -> PartArrays:
        """The same inputs as NumPy arrays (what inference reads)."""
        n = lambda d: {k: v.numpy() for k, v in d.items()}  # noqa: E731
        names = ("loop_face", "coedge_loop", "coedge_edge", "edge_vertices", "face_adjacency")
        rest = {name: getattr(self, name).numpy() for name in names}
        return PartArrays(
            x=n(self.x),
            grid=self.grid.numpy(),
            samples=self.samples.numpy(),
            pos=n(self.pos),
            code=n(self.code),
            **rest,
        )

    def to_dict(self, prefix: str) -> dict[str, torch.Tensor]:
        d = {f"{prefix}x.{t}": v for t, v in self.x.items()}
        d.update({f"{prefix}pos.{t}": v for t, v in self.pos.items()})
        d.update({f"{prefix}code.{t}": v for t, v in self.code.items()})
        for name in ("grid", "samples", "loop_face", "coedge_loop", "coedge_edge", "edge_vertices", "face_adjacency"):
            d[prefix + name] = getattr(self, name)
        return {k: v.contiguous() for k, v in d.items()}

    @classmethod
    def from_dict(cls, d: dict[str, torch.Tensor], prefix: str) -> PartTensors:
        def group(name: str) -> Any:
            return {k[len(prefix) + len(name) + 1 :]: v for k, v in d.items() if k.startswith(f"{prefix}{name}.")}

        return cls(
            x=group("x"),
            grid=d[prefix + "grid"],
            samples=d[prefix + "samples"],
            pos=group("pos"),
            code=group("code"),
            loop_face=d[prefix + "loop_face"],
            coedge_loop=d[prefix + "coedge_loop"],
            coedge_edge=d[prefix + "coedge_edge"],
            edge_vertices=d[prefix + "edge_vertices"],
            face_adjacency=d[prefix + "face_adjacency"],
        )


def part_tensors(part: Part, frame: Frame) -> PartTensors:
    """Tensors of one loaded part in ``frame`` (the arrays inference reads, as tensors)."""
    arr = part_arrays(part, frame)
    t = torch.as_tensor
    return PartTensors(
        x={k: t(v) for k, v in arr.x.items()},
        grid=t(arr.grid),
        samples=t(arr.samples),
        pos={k: t(v) for k, v in arr.pos.items()},
        code={k: t(v) for k, v in arr.code.items()},
        loop_face=t(arr.loop_face),
        coedge_loop=t(arr.coedge_loop),
        coedge_edge=t(arr.coedge_edge),
        edge_vertices=t(arr.edge_vertices),
        face_adjacency=t(arr.face_adjacency),
    )


@dataclass
class PairTensors:
    a: PartTensors  # original
    b: PartTensors  # updated
    truth: dict[str, torch.Tensor]  # faces/edges/vertices: (k, 2) true (original, updated) pairs
    # faces/edges/vertices: (k, 2) the matches inference starts from (exact + translated seeds);
    # empty when not computed
    seeds: dict[str, torch.Tensor] = field(default_factory=dict)
    # faces/edges/vertices: indices the truth cannot judge (:class:`Unjudged`): unlabelled
    # originals, extra pieces of split originals, unjudged updated entities; empty for none
    unlabelled_a: dict[str, torch.Tensor] = field(default_factory=dict)
    pieces_a: dict[str, torch.Tensor] = field(default_factory=dict)
    unjudged_b: dict[str, torch.Tensor] = field(default_factory=dict)


def _pairs_of(matches: Matches | None, kind: str) -> torch.Tensor:
    p = matches.pairs(kind) if matches is not None else np.zeros((0, 2), dtype=np.int64)
    return torch.as_tensor(p, dtype=torch.int64).reshape(-1, 2)


@dataclass(frozen=True)
class Unjudged:
    """Per kind, the indices a truth file cannot judge. Candidate pairs touching ``pieces_a``
    (extra pieces of a split original entity: its truth row names the first piece) or
    ``updated`` (unlabelled updated entities, extra pieces of a split updated one) are never
    judged; a pair with an ``original`` (unlabelled original) only when the updated entity
    has a true partner elsewhere."""

    original: dict[str, list[int]]
    pieces_a: dict[str, list[int]]
    updated: dict[str, list[int]]


def unjudged(truth: Matches, raw: dict[Any, Any]) -> Unjudged:
    """What ``truth`` (Matches) and ``raw`` (its file as read) leave unjudged, as ``evaluate``
    scores (``unlabelled``, ``split_original``, ``also``)."""
    unl = raw.get("unlabelled", {})
    return Unjudged(
        original={k: sorted(unl.get("original", {}).get(k, ())) for k in KINDS},
        pieces_a={k: sorted({int(i) for i, _ in raw.get("split_original", {}).get(k, ())}) for k in KINDS},
        updated={
            k: sorted(set(unl.get("updated", {}).get(k, ())) | {j for m in truth.of(k) for j in m.also}) for k in KINDS
        },
    )


def pair_tensors(
    original: Part,
    updated: Part,
    truth: Matches | None = None,
    seeds: Matches | None = None,
    raw: dict[Any, Any] | None = None,
) -> PairTensors:
    """Both parts in their common frame, with the true pairs when ``truth`` (Matches) is given
    (``raw``, the truth file as read, names the entities it cannot judge) and inference's
    starting matches when ``seeds`` (Matches) is."""
    frame = pair_frame(original, updated)
    u = unjudged(truth, raw) if truth is not None and raw is not None else Unjudged({}, {}, {})
    idx = lambda d: {k: torch.as_tensor(v, dtype=torch.int64).reshape(-1) for k, v in d.items()}  # noqa: E731
    return PairTensors(
        part_tensors(original, frame),
        part_tensors(updated, frame),
        {k: _pairs_of(truth, k) for k in KINDS},
        {k: _pairs_of(seeds, k) for k in KINDS} if seeds is not None else {},
        idx(u.original),
        idx(u.pieces_a),
        idx(u.updated),
    )


#: bumped when the cached content changes (2: the seeds of inference are cached too; 3: the
#: entities the truth cannot judge)
CACHE_VERSION = "3"


def save_pair(p: PairTensors, path: Path) -> None:
    """Cache a pair as one safetensors file (written atomically)."""

    d = {
        **p.a.to_dict("a."),
        **p.b.to_dict("b."),
        **{f"truth.{k}": v.contiguous() for k, v in p.truth.items()},
        **{f"seed.{k}": v.contiguous() for k, v in p.seeds.items()},
        **{
            f"{name}.{k}": v.contiguous()
            for name in ("unlabelled_a", "pieces_a", "unjudged_b")
            for k, v in getattr(p, name).items()
        },
    }
    tmp = path.with_suffix(".tmp")
    save_file(d, str(tmp), metadata={"format": "brepmatch.pair", "version": CACHE_VERSION})
    tmp.replace(path)


def cache_is_current(path: Path) -> bool:
    """True when ``path`` is a pair cache file of this version."""

    try:
        with safe_open(str(path), framework="pt") as fh:
            return (fh.metadata() or {}).get("version") == CACHE_VERSION
    except Exception:  # noqa: BLE001 - unreadable: rebuild it
        return False


def load_pair(path: Path) -> PairTensors:

    d = load_file(str(path))
    group = lambda pre: {k[len(pre) :]: v for k, v in d.items() if k.startswith(pre)}  # noqa: E731
    return PairTensors(
        PartTensors.from_dict(d, "a."),
        PartTensors.from_dict(d, "b."),
        group("truth."),
        group("seed."),
        group("unlabelled_a."),
        group("pieces_a."),
        group("unjudged_b."),
    )


def input_dims() -> dict[str, int]:
    """Widths of the per-type inputs (for building the model)."""

    return {
        "faces": layout.FACE.width,
        "loops": layout.LOOP.width,
        "edges": layout.EDGE.width,
        "vertices": layout.VERTEX.width,
        "samples": EDGE_SAMPLES * 6,
    }
