"""Model files: weights in safetensors (never pickle) with the config and dataset card in the
file's metadata and in a JSON file beside it. The shipped model lives in this package."""

from __future__ import annotations

import json
from pathlib import Path


from brepmatch.errors import BadInputError

from brepmatch.inference.network import Network
from brepmatch.inference.weights import FORMAT, SHIPPED

__all__ = ["FORMAT", "SHIPPED", "as_network", "load_model", "save_model"]


def save_model(model, path: str | Path, card: dict | None = None) -> None:
    """Write weights (float32) and metadata atomically; ``card`` describes the training run."""
    from safetensors.torch import save_file

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    state = {k: v.detach().contiguous().float() for k, v in model.state_dict().items()}
    meta = {"format": FORMAT, "config": json.dumps(model.config), "card": json.dumps(card or {})}
    tmp = p.with_name(p.name + ".tmp")
    save_file(state, str(tmp), metadata=meta)
    tmp.replace(p)
    p.with_suffix(".json").write_text(json.dumps({"config": model.config, "card": card or {}}, indent=1) + "\n")


def load_model(path: str | Path | None = None, kind: str | None = None):
    """Load a model file (the shipped one by default). A missing, foreign or mismatched file is
    a :class:`BadInputError` with one line, never a crash."""
    from safetensors import safe_open

    from brepmatch.learning.model import MatchModel

    p = Path(path) if path else SHIPPED
    if not p.exists():
        raise BadInputError("model file not found (train one with 'brepmatch train')", str(p))
    try:
        with safe_open(str(p), framework="pt") as fh:
            meta = fh.metadata() or {}
            state = {k: fh.get_tensor(k) for k in fh.keys()}
    except Exception as exc:  # noqa: BLE001 - any unreadable file
        raise BadInputError(f"not a safetensors model file ({type(exc).__name__})", str(p)) from None
    if meta.get("format") != FORMAT:
        raise BadInputError("not a brepmatch model file", str(p))
    config = json.loads(meta["config"])
    if kind and config.get("kind", "model") != kind:
        raise BadInputError(f"model file is a {config.get('kind')!r} model, not {kind!r}", str(p))
    model = MatchModel(config)
    try:
        model.load_state_dict(state, strict=True)
    except RuntimeError as exc:
        raise BadInputError(
            f"model file does not fit this version's network ({str(exc).splitlines()[0]})", str(p)
        ) from None
    model.eval()
    return model, json.loads(meta.get("card", "{}"))


def as_network(model) -> Network:
    """The NumPy :class:`~brepmatch.inference.network.Network` of a PyTorch ``MatchModel``
    (the same weights: what inference computes with the model, without PyTorch)."""
    params = {k: v.detach().float().numpy().copy() for k, v in model.state_dict().items()}
    return Network.of(params, model.config)
