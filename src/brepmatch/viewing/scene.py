from __future__ import annotations

import base64
from typing import TYPE_CHECKING, Any

import numpy as np

from brepmatch.kernel.geometry import CURVE_TYPES, SURFACE_TYPES
from brepmatch.kernel.mesh import Mesh, tessellate
from brepmatch.matching.result import Matches
from brepmatch.vocabulary import KINDS

if TYPE_CHECKING:
    from brepmatch.loading.part import Part


def _b64(a: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(a).tobytes()).decode("ascii")


def mesh_json(mesh: Mesh) -> dict[Any, Any]:
    """Little-endian float32 / int32 buffers, base64."""
    return {
        "positions": _b64(mesh.positions.astype("<f4")),
        "triangles": _b64(mesh.triangles.astype("<i4")),
        "triangle_face": _b64(mesh.triangle_face.astype("<i4")),
        "edge_points": _b64(mesh.edge_points.astype("<f4")),
        "edge_offsets": _b64(mesh.edge_offsets.astype("<i4")),
        "vertices": _b64(mesh.vertices.astype("<f4")),
    }


def part_json(part: Part, name: str) -> dict[Any, Any]:
    """A part's header, tessellation and per-face surface types (for the entity panel)."""

    mesh = tessellate(part.shape, part.size())
    return {
        "name": name,
        "path": str(part.path),
        "sha256": part.sha256,
        "counts": part.counts(),
        "bbox": [float(x) for x in part.features.bbox()],
        "surface": [SURFACE_TYPES[c] for c in part.features.surfaces.code.tolist()],
        "curve": [CURVE_TYPES[c] for c in part.features.edges.curves.code.tolist()],
        "mesh": mesh_json(mesh),
        "bodies": bodies_json(part),
    }


def bodies_json(part: Part) -> list[dict[Any, Any]]:
    """Per body its label and the indices of its faces, edges and vertices."""
    return [{"label": b.label, **{k: b.of(k).tolist() for k in KINDS}} for b in part.bodies]


def matches_json(matches: Matches) -> dict[Any, Any]:
    """Per type: rows of [original, updated, score, source, change, also, merged] (change None
    for files of format version 1)."""
    return {
        k: [
            [m.original, m.updated, float(m.score), m.source, m.change, list(m.also), list(m.merged)]
            for m in matches.of(k)
        ]
        for k in KINDS
    }


def body_pairs_json(matches: Matches) -> list[list[Any]]:
    """The body correspondence: rows of [original, updated, change, candidates] (indices into
    each part's ``bodies``, None where a side has none)."""
    return [[r.original, r.updated, r.change, list(r.candidates)] for r in matches.bodies]


def scene(original: Part, updated: Part, matches: Matches, method: str | None = None) -> dict[Any, Any]:
    """Everything the viewer page draws: both parts, the matches and the body pairs."""
    return {
        "original": part_json(original, "original"),
        "updated": part_json(updated, "updated"),
        "matches": matches_json(matches),
        "body_pairs": body_pairs_json(matches),
        "method": method or matches.method,
        "threshold": matches.threshold,
    }
