"""Model files: weights in safetensors (never pickle) with the config and dataset card in the
file's metadata and in a JSON file beside it. The shipped model lives in this package."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import torch
from safetensors.torch import save_file

from brepmatch.inference.network import Network
from brepmatch.inference.weights import FORMAT, SHIPPED, read_weights
from brepmatch.learning.model import MatchModel

__all__ = ["FORMAT", "SHIPPED", "as_network", "load_model", "save_model"]


def save_model(model: Any, path: str | Path, card: dict[Any, Any] | None = None) -> None:
    """Write weights (float32) and metadata atomically; ``card`` describes the training run."""

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    state = {k: v.detach().contiguous().float() for k, v in model.state_dict().items()}
    meta = {"format": FORMAT, "config": json.dumps(model.config), "card": json.dumps(card or {})}
    tmp = p.with_name(p.name + ".tmp")
    save_file(state, str(tmp), metadata=meta)
    tmp.replace(p)
    p.with_suffix(".json").write_text(json.dumps({"config": model.config, "card": card or {}}, indent=1) + "\n")


def load_model(path: str | Path | None = None, network: str | None = None) -> Any:
    """Load a model file (the shipped one by default) as a PyTorch ``MatchModel``. A missing,
    foreign or mismatched file is a :class:`BadInputError` with one line, never a crash (the
    checks are :func:`brepmatch.inference.weights.read_weights`')."""

    params, config, card = read_weights(path, network)
    model = MatchModel(config)
    model.load_state_dict({k: torch.from_numpy(v.copy()) for k, v in params.items()}, strict=True)
    model.eval()
    return model, card


def as_network(model: Any) -> Network:
    """The NumPy :class:`~brepmatch.inference.network.Network` of a PyTorch ``MatchModel``
    (the same weights: what inference computes with the model, without PyTorch)."""
    params = {k: v.detach().float().numpy().copy() for k, v in model.state_dict().items()}
    return Network.of(params, model.config)
