"""The optional parts of the install: ``pip install brepmatch`` brings what matching, inspecting,
transferring, viewing and rendering need; the rest comes with an extra. A command that needs a
missing extra stops with one line naming it (exit 2), never an ImportError's traceback."""

from __future__ import annotations

import importlib
from types import ModuleType

from brepmatch.errors import BadInputError

#: extra -> (what it brings, the modules it installs)
EXTRAS: dict[str, tuple[str, tuple[str, ...]]] = {
    "train": ("PyTorch", ("torch",)),
    "serve": ("FastAPI and uvicorn", ("fastapi", "uvicorn", "multipart")),
    "cluster": ("Dask", ("dask", "distributed")),
}


def need(extra: str, what: str) -> list[ModuleType]:
    """The modules of ``extra``, imported; :class:`BadInputError` saying that ``what`` needs the
    extra when one is missing."""
    try:
        return [importlib.import_module(name) for name in EXTRAS[extra][1]]
    except ImportError:
        raise BadInputError(
            f"{what} needs {EXTRAS[extra][0]}, which this install lacks: pip install 'brepmatch[{extra}]'"
        ) from None
