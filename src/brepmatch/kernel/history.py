"""Composing the kernel's own history over a sequence of edits (the generator's ground truth).

For every face, edge and vertex of the original part, :class:`History` keeps its *images*:
the sub-shapes of the current shape it has become. After each kernel operation an image that
is still present in the result (same sub-shape) is kept as is; otherwise it is replaced by the
operation's ``Modified`` images that are present in the result; otherwise it is gone
(deleted). ``Generated`` shapes are new entities and match nothing. Presence is checked first,
because some algorithms report ``IsDeleted`` for sub-shapes they in fact kept.

Edits that build a tool from an entity (a prism swept from a face, a new cylinder replacing a
hole) say so with :meth:`History.alias`: the tool's sub-shape becomes a further image of every
original entity the aliased shape stands for, and then flows through the boolean like any
argument's sub-shape.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from OCP.collections import IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher as ShapeMap
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE, TopAbs_VERTEX
from OCP.TopExp import TopExp

from brepmatch.vocabulary import KINDS

if TYPE_CHECKING:
    from OCP.TopoDS import TopoDS_Shape

TOPABS = {"faces": TopAbs_FACE, "edges": TopAbs_EDGE, "vertices": TopAbs_VERTEX}


def shape_map(shape: TopoDS_Shape, kind: str) -> ShapeMap:
    """Indexed map of the ``kind`` sub-shapes of ``shape`` (1-based, MapShapes order)."""
    m = ShapeMap()
    TopExp.MapShapes_s(shape, TOPABS[kind], m)
    return m


class History:
    """Images of the original part's entities in the current shape."""

    def __init__(self, index: Any) -> None:
        """``index``: the original part's :class:`~brepmatch.kernel.topology.ShapeIndex`."""
        self.images: dict[str, list[list[Any]]] = {k: [[s] for s in getattr(index, k)] for k in KINDS}
        self.changed: dict[str, list[bool]] = {k: [False] * len(v) for k, v in self.images.items()}
        self.pending: list[tuple[str, object, object]] = []  # (kind, alias, shape it stands in for)

    def copy(self) -> History:
        out = History.__new__(History)
        out.images = {k: [list(v) for v in lists] for k, lists in self.images.items()}
        out.changed = {k: list(v) for k, v in self.changed.items()}
        out.pending = list(self.pending)
        return out

    def owners(self, kind: str, shape: TopoDS_Shape) -> list[int]:
        """Indices of the original entities that ``shape`` is currently an image of."""
        return [i for i, imgs in enumerate(self.images[kind]) if any(s.IsSame(shape) for s in imgs)]

    def add(self, kind: str, owners: list[int], image: TopoDS_Shape) -> None:
        """Make ``image`` a further image of the original entities ``owners``."""
        for i in owners:
            if not any(s.IsSame(image) for s in self.images[kind][i]):
                self.images[kind][i].append(image)

    def alias(self, kind: str, shape: TopoDS_Shape, alias: TopoDS_Shape) -> int:
        """Let ``alias`` (a tool's sub-shape) carry on the identity of ``shape`` if the next
        operation removes ``shape``; if ``shape`` survives it, the alias is dropped. Returns
        how many originals it applied to."""
        n = 0
        for imgs in self.images[kind]:
            if any(s.IsSame(shape) for s in imgs) and not any(s.IsSame(alias) for s in imgs):
                imgs.append(alias)
                n += 1
        if n:
            self.pending.append((kind, alias, shape))
        return n

    def apply(self, result: TopoDS_Shape, modified: Any, renames: bool = False) -> None:
        """Push every image through one operation whose output is ``result``.

        ``modified(s)`` returns the operation's Modified images of ``s`` (an iterable of shapes).
        An entity counts as changed once an image of it had to be replaced or was lost, unless
        ``renames`` says the operation only copies (the geometry stays as it was).
        """
        maps = {kind: shape_map(result, kind) for kind in KINDS}
        void = {kind: [a for k, a, src in self.pending if k == kind and maps[kind].Contains(src)] for kind in KINDS}
        self.pending = []
        for kind in KINDS:
            present = maps[kind]
            for i, imgs in enumerate(self.images[kind]):
                imgs[:] = [s for s in imgs if not any(s.IsSame(a) for a in void[kind])]
                before = len(imgs)
                kept_as_is = 0
                new: list[Any] = []
                for s in imgs:
                    if present.Contains(s):
                        cands = [s]
                        kept_as_is += 1
                    else:
                        try:
                            cands = [m for m in modified(s) if present.Contains(m)]
                        except Exception:  # noqa: BLE001 - a shape the operation never saw
                            cands = []
                    for c in cands:
                        if not any(c.IsSame(x) for x in new):
                            new.append(c)
                imgs[:] = new
                if not renames and (kept_as_is < before or len(new) != before):
                    self.changed[kind][i] = True

    def to_indices(self, updated_index: Any) -> dict[str, list[list[int]]]:
        """Images as indices of the updated part (``updated_index``: its ShapeIndex)."""
        out: dict[str, list[list[int]]] = {}
        for kind in KINDS:
            m = ShapeMap()
            for s in getattr(updated_index, kind):
                m.Add(s)
            out[kind] = [sorted({m.FindIndex(s) - 1 for s in imgs if m.Contains(s)}) for imgs in self.images[kind]]
        return out

    def kept(self) -> dict[str, list[bool]]:
        """Per original entity: did every operation keep it as it was (unchanged)?"""
        return {k: [not c for c in self.changed[k]] for k in KINDS}
