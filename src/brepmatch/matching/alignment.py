"""The alignment record: the rigid motion put on the original before matching, and how it was found.

A motion is a 4×4 row-major matrix in mm, x_updated = R · x_original + t. It is written to the
matches file as ``"transform"`` (see ``docs/formats.md``) and read back from there or from a file
a user writes (``match --transform T.json``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from brepmatch.errors import BadInputError
from brepmatch.kernel.placement import rigid_trsf

#: identity: no motion explains the parts clearly better than none; found: estimated and
#: applied; given: supplied by the user and applied; ambiguous: several motions explain the
#: parts equally (a symmetric part), none applied; scaled: the parts differ by a unit factor
#: (``scale``), reported and not applied; off: registration was not run
How = Literal["identity", "found", "given", "ambiguous", "scaled", "off"]
HOWS: tuple[How, ...] = ("identity", "found", "given", "ambiguous", "scaled", "off")
#: what a motion was estimated from: look-alike faces and edges, or (for parts an edit changed
#: all over) the whole shapes, by their dominant directions and an ICP of their surfaces;
#: ``explained`` and ``identity_explained`` are then the share of the original's surface the
#: motion / the parts as they lie lay on the updated one, in percent, and ``entities`` 100
By = Literal["look-alikes", "shape"]
BYS: tuple[By, ...] = ("look-alikes", "shape")


@dataclass(frozen=True)
class Candidate:
    """One motion and the number of updated faces and edges it explains."""

    matrix: np.ndarray  # (4, 4)
    explained: int


@dataclass(frozen=True)
class Alignment:
    """The motion that carries the original onto the updated part (identity unless ``how`` is
    found or given); matching puts its inverse on the updated part."""

    matrix: np.ndarray  # (4, 4) row-major, mm
    how: How
    explained: int = 0  # updated faces and edges the motion explains (a look-alike lands on them)
    identity_explained: int = 0  # updated faces and edges the parts explain as they lie
    entities: int = 0  # updated faces and edges
    candidates: tuple[Candidate, ...] = field(default=())  # equally good motions when ambiguous
    #: other motions with the same rotation that each carry a large region of the original
    #: onto the updated part (the far side of a stretch, a moved feature): matched as such
    regions: tuple[Candidate, ...] = field(default=())
    #: with ``scaled``: the unit factor updated / original that explains the pair (not applied)
    scale: float = 1.0
    by: By = "look-alikes"

    @classmethod
    def identity(
        cls,
        how: How = "identity",
        explained: int = 0,
        identity_explained: int = 0,
        entities: int = 0,
        candidates: tuple[Candidate, ...] = (),
    ) -> Alignment:
        """No motion applied, with the counts that led there."""
        return cls(np.eye(4), how, explained, identity_explained, entities, candidates)

    @property
    def applied(self) -> bool:
        """Whether the pair is matched under the motion (not as the files lie)."""
        return self.how in ("found", "given") and not np.allclose(self.matrix, np.eye(4), rtol=0, atol=1e-12)

    def explains(self) -> str:
        """What the motion explains, in words."""
        if self.by == "shape":
            return (
                f"lays {self.explained} % of the original's surface on the updated one "
                f"({self.identity_explained} % as they lie)"
            )
        return f"explains {self.explained}/{self.entities} faces and edges"

    def rotation_deg(self) -> float:
        """Rotation angle of the motion, degrees in [0, 180]."""
        return rotation_angle_deg(self.matrix[:3, :3])

    def describe(self) -> str:
        """One line for the terminal."""
        if self.how == "off":
            return "alignment off"
        if self.how == "scaled":
            return (
                f"alignment: the updated part is {self.scale:g} times the original (a unit mix-up, "
                "inch and mm?); matched as the files lie: match with --scale auto, or rescale one of them"
            )
        if self.how == "ambiguous" and not self.candidates:
            return (
                "alignment ambiguous: the look-alike faces all lie on one axis, so a turn about it "
                "cannot be told; matched as the files lie"
            )
        if self.how == "ambiguous":
            return (
                f"alignment ambiguous: {len(self.candidates)} motions fit about equally (the best "
                f"{self.explains()}; a symmetric part); matched as the files lie"
            )
        if not self.applied and self.identity_explained == 0 and self.how == "identity":
            return (
                f"alignment: no motion found and nothing in place (0/{self.entities} faces and edges); "
                "matched as the files lie"
            )
        if not self.applied:
            return f"alignment: none needed ({self.identity_explained}/{self.entities} faces and edges in place)"
        t = self.matrix[:3, 3]
        axis = rotation_axis(self.matrix[:3, :3])
        rot = (
            f"rotated {self.rotation_deg():.3f}° about ({axis[0]:.3f}, {axis[1]:.3f}, {axis[2]:.3f}), "
            if self.rotation_deg() > 0
            else ""
        )
        basis = "the whole shape" if self.by == "shape" else "look-alikes"
        what = "given" if self.how == "given" else f"found from {basis}; {self.explains()}"
        return f"alignment {what}: original {rot}moved by ({t[0]:.4g}, {t[1]:.4g}, {t[2]:.4g}) mm"

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "matrix": _rows(self.matrix),
            "how": self.how,
            "explained": self.explained,
            "identity_explained": self.identity_explained,
            "entities": self.entities,
        }
        if self.scale != 1.0:
            out["scale"] = self.scale
        if self.by != "look-alikes":
            out["by"] = self.by
        for key, cands in (("candidates", self.candidates), ("regions", self.regions)):
            if cands:
                out[key] = [{"matrix": _rows(c.matrix), "explained": c.explained} for c in cands]
        return out


def _rows(m: np.ndarray) -> list[list[float]]:
    return [[round(float(x), 12) for x in row] for row in np.asarray(m)]


def rotation_angle_deg(r: np.ndarray) -> float:
    """Angle of a rotation matrix (3, 3), degrees in [0, 180]."""
    c = (float(np.trace(r)) - 1.0) / 2.0
    return math.degrees(math.acos(min(1.0, max(-1.0, c))))


def rotation_axis(r: np.ndarray) -> np.ndarray:
    """Unit axis of a rotation matrix (any unit vector for the identity)."""
    w = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    n = np.linalg.norm(w)
    if n > 1e-9:
        return w / n
    vals, vecs = np.linalg.eigh((r + r.T) / 2.0)  # 180°: the axis is the eigenvector of eigenvalue 1
    return vecs[:, int(np.argmax(vals))]


def matrix_from_json(value: object, name: str) -> np.ndarray:
    """A 4×4 rigid motion from JSON: nested rows or 16 numbers, row-major, mm."""
    try:
        m = np.asarray(value, dtype=float).reshape(4, 4)
    except (TypeError, ValueError):
        raise BadInputError("'matrix' must be 4x4 numbers (rows, or 16 row-major)", name) from None

    try:
        rigid_trsf(m)
    except ValueError as exc:
        raise BadInputError(str(exc), name) from None
    return m


def from_json(data: object, name: str) -> Alignment:
    """An alignment from its JSON form (a ``transform`` block, or just ``{"matrix": ...}``)."""
    if not isinstance(data, dict) or "matrix" not in data:
        raise BadInputError("a transform needs a 'matrix' (4x4, row-major, mm)", name)
    how = data.get("how", "given")
    if how not in HOWS:
        raise BadInputError(f"unknown transform 'how' {how!r} (one of {', '.join(HOWS)})", name)
    counts = {k: int(data.get(k, 0)) for k in ("explained", "identity_explained", "entities")}
    by = data.get("by", "look-alikes")
    if by not in BYS:
        raise BadInputError(f"unknown transform 'by' {by!r} (one of {', '.join(BYS)})", name)

    def listed(key: str) -> tuple[Candidate, ...]:
        return tuple(
            Candidate(matrix_from_json(c.get("matrix"), name), int(c.get("explained", 0)))
            for c in data.get(key, [])
            if isinstance(c, dict)
        )

    return Alignment(
        matrix_from_json(data["matrix"], name),
        how,
        candidates=listed("candidates"),
        regions=listed("regions"),
        scale=float(data.get("scale", 1.0)),
        by=by,
        **counts,
    )


def read_transform(path: str) -> Alignment:
    """A user's transform file: ``{"matrix": ...}`` or a matches file with a ``transform``."""
    try:
        data = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise BadInputError("no such file", path) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise BadInputError(f"not a JSON transform file ({exc})", path) from None
    block = data.get("transform", data) if isinstance(data, dict) else data
    got = from_json(block, path)
    return Alignment(got.matrix, "given", entities=got.entities)


def rotation_about(axis: np.ndarray, degrees: float) -> np.ndarray:
    """The rotation (3, 3) by ``degrees`` about ``axis`` (right-hand rule)."""
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    a = math.radians(degrees)
    cross = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(a) * cross + (1 - math.cos(a)) * cross @ cross


def random_motion(rng: np.random.Generator, reach: float) -> np.ndarray:
    """A uniformly random rotation (from a unit quaternion) and a translation of up to ``reach``
    mm per axis, as a 4×4 matrix."""
    w, x, y, z = rng.normal(size=4)
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    m = np.eye(4)
    m[:3, :3] = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]
    m[:3, 3] = rng.uniform(-reach, reach, 3)
    return m
