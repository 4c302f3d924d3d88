"""The words brepmatch's files, commands and modules share, at the bottom of every layer.

No imports beyond ``typing``: the command line reads its choices from here without loading the
kernel, numpy or PyTorch (``brepmatch --help`` stays instant).
"""

from __future__ import annotations

from typing import Literal, get_args

#: the entity types, in file order
Kind = Literal["faces", "edges", "vertices"]
KINDS: tuple[Kind, ...] = get_args(Kind)

#: what happened to a matched entity: ``unchanged`` (coincides within δ where the files place
#: it), ``moved`` (coincides within δ after the rigid motion registration found, or a region's
#: translation), ``modified`` (matched, but its geometry differs, or could not be shown equal)
Change = Literal["unchanged", "moved", "modified"]
CHANGES: tuple[Change, ...] = get_args(Change)

#: what happened to a body (:mod:`brepmatch.matching.bodies`): ``unchanged`` and ``moved`` as an
#: entity (every entity of both matched, none modified), ``modified`` (paired, something in it
#: changed), ``added`` / ``removed`` (no partner), ``ambiguous`` (several look alike: not guessed)
BodyChange = Literal["unchanged", "moved", "modified", "added", "removed", "ambiguous"]
BODY_CHANGES: tuple[BodyChange, ...] = get_args(BodyChange)

#: the recipes ``generate`` makes datasets by (which edits a variation applies); "kind" is the
#: entity type only
DatasetRecipe = Literal["complete", "geometric", "constructive", "direct", "across", "grow", "flush", "patterns"]
DATASET_RECIPES: tuple[DatasetRecipe, ...] = get_args(DatasetRecipe)

#: the matching methods a user picks from (the registry in :mod:`brepmatch.methods`
#: also holds the learned matcher's ablations, for ``evaluate``)
MethodName = Literal["exact", "overlap", "adjacency", "model", "clr"]
METHOD_NAMES: tuple[MethodName, ...] = get_args(MethodName)
DEFAULT_METHOD: MethodName = "model"
