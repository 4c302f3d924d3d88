"""Model weights as NumPy arrays, read from the same safetensors files training writes
(:mod:`brepmatch.learning.weights`), checked against the network their config describes."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from safetensors import safe_open

from brepmatch.errors import BadInputError

#: the model shipped in the package
SHIPPED = Path(__file__).resolve().parents[1] / "learning" / "weights" / "model.safetensors"
FORMAT = "brepmatch.model"
#: the edge types of the conditioner's joint graph (both incidence directions, face adjacency,
#: one per matched entity kind): the width of ``lin_edge``
EDGE_TYPES = (
    "loop>face",
    "face>loop",
    "edge>loop",
    "loop>edge",
    "vertex>edge",
    "edge>vertex",
    "face~face",
    "match:faces",
    "match:edges",
    "match:vertices",
)
PAIR_FEATURES = {"faces": 5, "edges": 5, "vertices": 1}
SHIFT_FEATURES = 4

Params = dict[str, np.ndarray]
#: a model file's config (the JSON training wrote; see ``brepmatch.learning.train.TrainConfig``)
Config = dict[str, Any]


def _mlp(prefix: str, i: int, h: int, o: int) -> dict[str, tuple[int, ...]]:
    return {
        f"{prefix}.0.weight": (h, i),
        f"{prefix}.0.bias": (h,),
        f"{prefix}.2.weight": (o, h),
        f"{prefix}.2.bias": (o,),
    }


def _encoder_shapes(dims: dict[str, int], h: int, face_layers: int) -> dict[str, tuple[int, ...]]:
    out: dict[str, tuple[int, ...]] = {}
    widths = {"faces": dims["faces"], "loops": dims["loops"], "edges": dims["edges"] + dims["samples"]}
    widths["vertices"] = dims["vertices"]
    for t, w in widths.items():
        out.update(_mlp(f"encoder.inp.{t}", w, h, h))
    g = "encoder.grid.net"
    out.update({f"{g}.0.weight": (16, 7, 3, 3), f"{g}.0.bias": (16,), f"{g}.2.weight": (32, 16, 3, 3)})
    out.update({f"{g}.2.bias": (32,), f"{g}.6.weight": (h, 32), f"{g}.6.bias": (h,)})
    for name in ["v2e", "e2l", "l2f"] + [f"ff{k}" for k in range(face_layers)] + ["f2l", "l2e", "e2v"]:
        out.update(_mlp(f"encoder.steps.{name}.f", 2 * h, h, h))
        out.update({f"encoder.steps.{name}.norm.weight": (h,), f"encoder.steps.{name}.norm.bias": (h,)})
    return out


def _conditioner_shapes(h: int, layers: int, heads: int) -> dict[str, tuple[int, ...]]:
    ch = h // heads
    out: dict[str, tuple[int, ...]] = {"conditioner.type_emb.weight": (4, h), "conditioner.side_emb.weight": (2, h)}
    for k in range(layers):
        c = f"conditioner.convs.{k}"
        out.update({f"{c}.lin.weight": (heads * ch, h), f"{c}.lin_edge.weight": (heads * ch, len(EDGE_TYPES))})
        out.update({f"{c}.{a}": (1, heads, ch) for a in ("att_src", "att_dst", "att_edge")})
        out.update(
            {f"{c}.bias": (heads * ch,), f"conditioner.norms.{k}.weight": (h,), f"conditioner.norms.{k}.bias": (h,)}
        )
    return out


def expected_shapes(config: Config) -> dict[str, tuple[int, ...]]:
    """Every weight the network of ``config`` reads, with its shape (PyTorch's names)."""
    h = int(config["hidden"])
    out = _encoder_shapes(config["dims"], h, int(config.get("face_layers", 2)))
    out.update(_conditioner_shapes(h, int(config.get("gat_layers", 4)), int(config.get("heads", 8))))
    extra = SHIFT_FEATURES if config.get("shift") else 0
    for k, pf in PAIR_FEATURES.items():
        m = f"scorer.mlps.{k}"
        out.update({f"{m}.0.weight": (2 * h, 4 * h + pf + extra), f"{m}.0.bias": (2 * h,)})
        out.update({f"{m}.2.weight": (h, 2 * h), f"{m}.2.bias": (h,), f"{m}.4.weight": (1, h), f"{m}.4.bias": (1,)})
    return out


def read_weights(path: str | Path | None = None, network: str | None = None) -> tuple[Params, Config, dict[str, Any]]:
    """(weights, config, card) of a model file (the shipped one by default). A missing, foreign
    or mismatched file is a :class:`BadInputError` with one line."""

    p = Path(path) if path else SHIPPED
    if not p.exists():
        raise BadInputError("model file not found (train one with 'brepmatch train')", str(p))
    try:
        with safe_open(str(p), framework="np") as fh:
            meta = fh.metadata() or {}
            params = {k: fh.get_tensor(k) for k in fh.keys()}
    except Exception as exc:  # noqa: BLE001 - any unreadable file
        raise BadInputError(f"not a safetensors model file ({type(exc).__name__})", str(p)) from None
    if meta.get("format") != FORMAT:
        raise BadInputError("not a brepmatch model file", str(p))
    config = json.loads(meta["config"])
    if "kind" in config and "network" not in config:  # files written before the rename
        config["network"] = config.pop("kind")
    if network and config.get("network", "model") != network:
        raise BadInputError(f"model file holds a {config.get('network')!r} network, not {network!r}", str(p))
    want = expected_shapes(config)
    wrong = sorted(set(want) ^ set(params)) or sorted(k for k in want if tuple(params[k].shape) != want[k])
    if wrong:
        raise BadInputError(f"model file does not fit this version's network ({wrong[0]})", str(p))
    return {k: v.astype(np.float32, copy=False) for k, v in params.items()}, config, json.loads(meta.get("card", "{}"))
