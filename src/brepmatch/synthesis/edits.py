"""The edits designers make, done in the kernel with history.

Every edit takes the current shape, its :class:`~brepmatch.loading.part.Part` (to choose what to
edit from numpy features), a ``numpy.random.Generator`` and a :class:`History` to update, and
returns the new shape and the parameters it used. Sizes are drawn relative to the part and
to the local geometry so that edits stay plausible. An edit that cannot be done raises
:class:`EditFailed` with a short reason.

Geometric deformations keep topology mostly: ``push_pull`` (one face or all coplanar faces,
along the normal), ``hole_resize``, ``hole_move``, ``stretch`` (the part cut by a section plane
and one side moved away, the gap filled). The ``direct`` family adds ``offset_group``: a group
of faces moved along their normals by up to the part's extent, its neighbours following; the
``grow`` family draws most of its moves outwards as shares of the part's largest extent instead,
and ``flush`` sweeps a plane face up to the plane of another facing the same way.
Constructive operations add or remove material:
``boss``, ``pocket``, ``through_hole`` (sketch a circle or polygon on a planar face and extrude
it), ``fillet``, ``chamfer`` and ``defeature`` (remove a hole or a fillet).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from typing import TYPE_CHECKING, Any

import numpy as np

from brepmatch.features import layout, surfaces
from brepmatch.kernel import ops
from brepmatch.kernel.history import History

if TYPE_CHECKING:
    from brepmatch.kernel.types import Shape
    from brepmatch.loading.part import Part

F, E = layout.FACE, layout.EDGE


class EditFailed(Exception):
    """The edit could not be applied to this part (no candidate, or the kernel failed)."""


def _size(part: Part) -> float:
    return part.size()


def _outward_plane_normals(part: Part) -> np.ndarray:
    s = part.features.surfaces
    n = np.cross(s.frame[:, 1], s.frame[:, 2])
    return np.where(part.graph.face_reversed[:, None], -n, n)


def _face_edges(part: Part, f: int) -> np.ndarray:
    """The edges bounding face f, sorted, each once."""
    g = part.graph
    return np.unique(g.coedge_edge[g.coedge_face == f])


def _unit_normal(part: Part, f: int) -> np.ndarray:
    """The outward unit normal of planar face f."""
    n = _outward_plane_normals(part)[f]
    return n / np.linalg.norm(n)


def _unit_normals(part: Part, faces: np.ndarray) -> np.ndarray:
    """(k, 3) outward unit normals of the planar ``faces``."""
    normals = _outward_plane_normals(part)[faces]
    return normals / np.linalg.norm(normals, axis=1, keepdims=True)


def _planar_faces(part: Part, min_share: float = 0.002) -> np.ndarray:
    area = part.features.face[:, F["area"]][:, 0]
    inside = part.features.face_grid[..., 6].reshape(len(area), -1).sum(axis=1)
    ok = (part.features.surfaces.code == surfaces.PLANE) & (area >= min_share * area.sum()) & (inside >= 4)
    return np.flatnonzero(ok)


def _holes(part: Part) -> np.ndarray:
    """Full-circle cylindrical faces whose material lies outside (holes)."""
    s = part.features.surfaces
    full = (s.uv_bounds[:, 1] - s.uv_bounds[:, 0]) > 2 * np.pi - 1e-6
    cyl = np.flatnonzero((s.native == surfaces.CYLINDER) & full)  # as written: u is the angle
    out = []
    for f in cyl:
        g = part.features.face_grid[f]
        p, n = g[..., :3].reshape(-1, 3), g[..., 3:6].reshape(-1, 3)
        loc, z = s.frame[f, 0], s.frame[f, 3]
        d = p - loc
        radial = d - (d @ z)[:, None] * z
        if np.mean(np.einsum("ki,ki->k", radial, n)) < 0:
            out.append(f)
    return np.asarray(out, dtype=np.int64)


def _extent_along(part: Part, n: np.ndarray) -> float:
    p = part.features.vertex[:, :3]
    proj = p @ n
    return float(proj.max() - proj.min()) if len(proj) else 0.0


def _alias_face_and_boundary(hist: History, part: Part, f: int, top: Callable[..., Any]) -> None:
    """Alias a face, its edges and vertices to their images at the far end of a prism."""
    face = part.index.faces[f]
    hist.alias("faces", face, top(face))
    g = part.graph
    edges = _face_edges(part, f)
    for e in edges:
        hist.alias("edges", part.index.edges[e], top(part.index.edges[e]))
    for v in np.unique(g.edge_vertices[edges].reshape(-1)):
        if v >= 0:
            hist.alias("vertices", part.index.vertices[v], top(part.index.vertices[v]))


def _finish(shape: Shape, hist: History, op_result: Shape) -> object:
    new, modified = op_result
    hist.apply(new, modified)
    return new


def _unified(shape: Shape, hist: History) -> Shape:
    try:
        return _finish(shape, hist, ops.unify(shape))
    except Exception:  # noqa: BLE001 - keep the un-unified shape
        return shape


def push_pull(
    shape: Shape,
    part: Part,
    rng: np.random.Generator,
    hist: History,
    reach: tuple[float, float] = (0.05, 0.3),
    size_share: float = 0.0,
) -> tuple[object, dict[Any, Any]]:
    """Move one planar face, or all faces coplanar with it, along its normal by a share drawn
    from ``reach`` of the part's extent that way (at most twice the face's own size); with
    ``size_share``, that often outwards by :data:`SIZE_REACH` of the part's largest extent."""
    cands = _planar_faces(part)
    if len(cands) == 0:
        raise EditFailed("no planar face")
    by_size = _by_size(rng, size_share)  # draws nothing without size_share: direct's stream is unchanged
    f = _thin_first(part, cands, rng) if by_size else int(rng.choice(cands))
    normals = _outward_plane_normals(part)
    n = normals[f] / np.linalg.norm(normals[f])
    group = [f]
    if rng.random() < 0.4:
        offs = part.features.face[cands, F["centroid"]] @ n
        same = (np.einsum("ki,i->k", normals[cands], n) > 1 - 1e-9) & (
            np.abs(offs - offs[list(cands).index(f)]) < 1e-6 * _size(part)
        )
        group = [int(c) for c in cands[same]]
    ext = _extent_along(part, n)
    local = np.sqrt(part.features.face[f, F["area"]][0])
    if by_size:
        out, d = True, _size_distance(part, rng)
    else:
        out = bool(rng.random() < 0.5)
        d = float(rng.uniform(*reach) * min(ext if ext > 0 else local, 2 * local))
    if d <= 0:
        raise EditFailed("no room")
    shape = _swept(shape, part, hist, group, n * (d if out else -d), out)
    return shape, {"faces": group, "distance": d if out else -d, "normal": n.round(6).tolist()}


def _swept(shape: Shape, part: Part, hist: History, group: list[int], vec: np.ndarray, out: bool) -> Any:
    """``shape`` with each face of ``group`` swept by ``vec`` (mm) into a prism fused to it
    (``out``) or cut from it, each face's identity passed to its prism's far face; unified."""
    for g in group:
        tool, top = ops.prism(part.index.faces[g], vec)
        _alias_face_and_boundary(hist, part, g, top)
        shape = _finish(shape, hist, (ops.fuse if out else ops.cut)(shape, tool))
    return _unified(shape, hist)


def parallel_planes(part: Part, faces: np.ndarray) -> list[tuple[int, int, float]]:
    """``(f, g, d)`` for plane faces f, g of ``faces`` facing the same way whose planes lie
    ``d`` mm apart along f's outward normal (``d`` ≠ 0: g's plane is that far out from f's)."""
    normals = _unit_normals(part, faces)
    centres = part.features.face[faces][:, F["centroid"]]
    tol = 1e-6 * _size(part)
    facing = (normals @ normals.T > 1 - 1e-9) & ~np.eye(len(faces), dtype=bool)
    out = []
    for i, j in zip(*np.nonzero(facing)):  # row-major: the pairs in the loops' order
        d = float((centres[j] - centres[i]) @ normals[i])
        if abs(d) > tol:
            out.append((int(faces[i]), int(faces[j]), d))
    return out


def flush(shape: Shape, part: Part, rng: np.random.Generator, hist: History) -> Any:
    """Direct editing's "up to face": a plane face swept along its normal until it lies on the
    plane of another plane face facing the same way (a step made flush, a boss cut down to the
    level beside it): faces between the two planes vanish and faces meeting on one plane merge."""
    pairs = parallel_planes(part, _planar_faces(part))
    if not pairs:
        raise EditFailed("no parallel plane face")
    f, g, d = pairs[int(rng.integers(len(pairs)))]
    n = _unit_normal(part, f)
    shape = _swept(shape, part, hist, [f], n * d, d > 0)
    return shape, {"faces": [f], "to": g, "distance": d, "normal": n.round(6).tolist()}


def _hole_params(part: Part, f: int) -> Any:
    s = part.features.surfaces
    loc, z = s.frame[f, 0], s.frame[f, 3]
    v0, v1 = s.uv_bounds[f, 2], s.uv_bounds[f, 3]
    return loc + v0 * z, z, float(s.radii[f, 0]), float(v1 - v0)


def _replace_hole(shape: Shape, part: Part, hist: History, f: int, new_base: np.ndarray, radius: float) -> Any:
    """Fill hole face ``f`` with a plug, then cut the new hole; the old hole's face, rim circles
    and seam live on as the new hole's (the cutting cylinder's) face, circles and seam."""
    base, axis, r, h = _hole_params(part, f)
    g = part.graph
    face = part.index.faces[f]
    edges = _face_edges(part, f)
    owners = {"face": hist.owners("faces", face)}
    ends: dict[str, list[int]] = {}
    for e in edges:
        mid = part.features.edge[e, E["mid"]]
        axial = float((mid - base) @ axis)
        role = "seam" if g.edge_seam[e] else ("bottom" if axial < 0.5 * h else "top")
        ends.setdefault(role, []).extend(hist.owners("edges", part.index.edges[e]))
    corners: dict[str, list[int]] = {}
    for v in np.unique(g.edge_vertices[edges].reshape(-1)):
        if v >= 0:
            axial = float((part.features.vertex[v, :3] - base) @ axis)
            corners.setdefault("bottom" if axial < 0.5 * h else "top", []).extend(
                hist.owners("vertices", part.index.vertices[v])
            )
    plug = ops.cylinder(base, axis, r, h)
    shape = _finish(shape, hist, ops.fuse(shape, plug))
    tool = ops.cylinder(new_base, axis, radius, h)
    lateral, rims = ops.cylinder_parts(tool)
    hist.add("faces", owners["face"], lateral)
    for role, es in ends.items():
        if role in rims:
            hist.add("edges", es, rims[role])
    for role, vs in corners.items():
        if len(vs) == 1 and role in rims:  # one vertex on that rim: the circle's own vertex
            hist.add("vertices", vs, ops.first_vertex(rims[role]))
    shape = _finish(shape, hist, ops.cut(shape, tool))
    return _unified(shape, hist)


def _pick_hole(part: Part, rng: np.random.Generator) -> Any:
    holes = _holes(part)
    if len(holes) == 0:
        raise EditFailed("no hole")
    f = int(rng.choice(holes))
    return (f, *_hole_params(part, f))


def hole_resize(
    shape: Shape,
    part: Part,
    rng: np.random.Generator,
    hist: History,
    log_factor: tuple[float, float] | None = None,
) -> Any:
    """Change a hole's radius by 25–60 % (up or down), or with ``log_factor`` (lo, hi) by a
    factor whose |log| is drawn uniformly from it (up or down)."""
    f, base, axis, r, h = _pick_hole(part, rng)
    if log_factor is not None:
        factor = float(np.exp(rng.uniform(*log_factor) * (1 if rng.random() < 0.5 else -1)))
    else:
        factor = float(rng.uniform(1.25, 1.6) if rng.random() < 0.5 else rng.uniform(0.4, 0.75))
    shape = _replace_hole(shape, part, hist, f, base, r * factor)
    return shape, {"face": f, "radius": r, "new_radius": r * factor}


def hole_move(shape: Shape, part: Part, rng: np.random.Generator, hist: History) -> Any:
    """Move a hole sideways by 0.5–2 radii."""
    f, base, axis, r, h = _pick_hole(part, rng)
    ref = np.array([1.0, 0, 0]) if abs(axis[0]) < 0.9 else np.array([0, 1.0, 0])
    x = np.cross(axis, ref)
    x /= np.linalg.norm(x)
    y = np.cross(axis, x)
    ang = rng.uniform(0, 2 * np.pi)
    shift = float(rng.uniform(0.5, 2.0) * r) * (np.cos(ang) * x + np.sin(ang) * y)
    shape = _replace_hole(shape, part, hist, f, base + shift, r)
    return shape, {"face": f, "radius": r, "shift": shift.round(6).tolist()}


def _thin_axis(box: np.ndarray, rng: np.random.Generator) -> int:
    """A box axis, drawn with odds inverse to the box's extent along it."""
    ext = np.maximum(box[3:] - box[:3], 1e-3 * max(float(np.max(box[3:] - box[:3])), 1e-9))
    return int(rng.choice(3, p=(1 / ext) / (1 / ext).sum()))


def _stretch_distance(
    rng: np.random.Generator, reach: tuple[float, float], log: bool, grow: bool, at: float, lo: float, hi: float
) -> float:
    """A stretch's distance, mm, for a section at ``at`` of the extent [``lo``, ``hi``] (see
    :func:`stretch`)."""
    if log:
        top = reach[1] if grow else min(0.48 * reach[1], 0.9 * (at - lo) / (hi - lo))
        return float(np.exp(rng.uniform(np.log(reach[0]), np.log(max(top, reach[0])))) * (hi - lo))
    if grow:
        return float(rng.uniform(*reach) * (hi - lo))
    return float(rng.uniform(0.6 * reach[0], 0.48 * reach[1]) * (hi - lo))


def stretch(
    shape: Shape,
    part: Part,
    rng: np.random.Generator,
    hist: History,
    reach: tuple[float, float] = (0.05, 0.25),
    log: bool = False,
    size_share: float = 0.0,
) -> Any:
    """Cut the part by a plane across one box axis and move the far side along the axis:
    away from the plane (the gap filled by sweeping the section) by a share drawn from
    ``reach`` of the part's extent (uniformly, or log-uniformly with ``log``), or towards it
    (the band in between removed, at most half as far and, with ``log``, at most 90 % of the
    near side). Everything beyond the plane moves; faces across it stretch. With
    ``size_share``, that often away by :data:`SIZE_REACH` of the part's largest extent."""
    box = part.features.bbox()
    by_size = _by_size(rng, size_share)  # draws nothing without size_share: direct's stream is unchanged
    axis = _thin_axis(box, rng) if by_size else int(rng.integers(3))
    lo, hi = float(box[axis]), float(box[axis + 3])
    if hi - lo <= 1e-6:
        raise EditFailed("flat part")
    at = float(lo + rng.uniform(0.3, 0.7) * (hi - lo))
    grow = bool(rng.random() < 0.7)
    if by_size:
        grow, d = True, _size_distance(part, rng)
    else:
        d = _stretch_distance(rng, reach, log, grow, at, lo, hi)
    n = np.zeros(3)
    n[axis] = 1.0
    big = 4.0 * _size(part) + 1.0
    corner = (box[:3] + box[3:]) / 2 - big / 2

    def slab(start: float) -> Any:
        c = corner.copy()
        c[axis] = start
        return ops.box(c, np.full(3, big))

    near, mod_near = ops.cut(shape, slab(at if grow else at - d))
    far, mod_far = ops.common(shape, slab(at))
    if ops.solid_count(near) == 0 or ops.solid_count(far) == 0:
        raise EditFailed("section missed the part")
    split = ops.compound(near, far)
    hist.apply(split, lambda s: mod_near(s) + mod_far(s))
    moved, mod_move = ops.translate(far, n * (d if grow else -d))
    hist.apply(ops.compound(near, moved), mod_move)
    pieces = ops.compound(near, moved)
    if grow:
        section = ops.planar_faces_at(far, n, at, 1e-6 * big)
        if not section:
            raise EditFailed("no section face")
        for sf in section:
            filler, _ = ops.prism(sf, n * d)
            pieces = _finish(pieces, hist, ops.fuse(pieces, filler))
    else:
        pieces = _finish(pieces, hist, ops.fuse(near, moved))
    return _unified(pieces, hist), {"axis": axis, "at": at, "distance": d if grow else -d}


def _sketch_site(part: Part, rng: np.random.Generator, f: int) -> Any:
    """A point inside planar face f, and the largest size that keeps a sketch inside it."""
    g = part.features.face_grid[f]
    inside = g[..., 6].reshape(-1) > 0.5
    pts = g[..., :3].reshape(-1, 3)[inside]
    edges = _face_edges(part, f)
    bound = part.features.edge_samples[edges, :, :3].reshape(-1, 3)
    if len(pts) == 0 or len(bound) == 0:
        raise EditFailed("no room on face")
    dist = np.linalg.norm(pts[:, None, :] - bound[None, :, :], axis=-1).min(axis=1)
    k = int(rng.choice(np.flatnonzero(dist >= 0.5 * dist.max())))
    return pts[k].astype(float), float(dist[k])


def _pick_site(part: Part, rng: np.random.Generator) -> Any:
    """A planar face (1 %+ of the area), a roomy point on it, the room there, its unit normal."""
    cands = _planar_faces(part, min_share=0.01)
    if len(cands) == 0:
        raise EditFailed("no planar face")
    f = int(rng.choice(cands))
    centre, room = _sketch_site(part, rng, f)
    return f, centre, room, _unit_normal(part, f)


def _sketch_on_face(part: Part, rng: np.random.Generator) -> Any:
    f, centre, room, n = _pick_site(part, rng)
    kind = str(rng.choice(["circle", "rectangle", "hexagon"]))
    size = float(rng.uniform(0.3, 0.7) * room / (1.5 if kind == "rectangle" else 1.0))
    if size <= 1e-3:
        raise EditFailed("no room on face")
    aspect = float(rng.uniform(0.5, 1.5))
    angle = float(rng.uniform(0, np.pi))
    face = ops.sketch_face(centre, n, kind, size, aspect, angle)
    return f, face, centre, n, kind, size, aspect, angle


def boss(shape: Shape, part: Part, rng: np.random.Generator, hist: History) -> Any:
    """Extrude a sketch on a planar face outwards (add material)."""
    f, face, centre, n, kind, size, aspect, angle = _sketch_on_face(part, rng)
    h = float(rng.uniform(0.3, 1.5) * size)
    tool, _ = ops.prism(face, n * h)
    shape = _finish(shape, hist, ops.fuse(shape, tool))
    return _unified(shape, hist), {
        "face": f,
        "sketch": kind,
        "size": size,
        "aspect": aspect,
        "height": h,
        "centre": centre.round(6).tolist(),
    }


def pocket(shape: Shape, part: Part, rng: np.random.Generator, hist: History) -> Any:
    """Extrude a sketch on a planar face inwards (remove material), not through the part."""
    f, face, centre, n, kind, size, aspect, angle = _sketch_on_face(part, rng)
    depth = float(rng.uniform(0.15, 0.6) * min(_extent_along(part, n), 2 * size))
    tool, _ = ops.prism(face, -n * depth)
    shape = _finish(shape, hist, ops.cut(shape, tool))
    return _unified(shape, hist), {
        "face": f,
        "sketch": kind,
        "size": size,
        "aspect": aspect,
        "depth": depth,
        "centre": centre.round(6).tolist(),
    }


def through_hole(shape: Shape, part: Part, rng: np.random.Generator, hist: History) -> Any:
    """Drill a round hole through the part, normal to a planar face."""
    f, centre, room, n = _pick_site(part, rng)
    r = float(rng.uniform(0.2, 0.6) * room)
    length = 2.0 * _size(part) + 1.0
    tool = ops.cylinder(centre + n * (0.5 * length), -n, r, length)
    shape = _finish(shape, hist, ops.cut(shape, tool))
    return shape, {"face": f, "radius": r, "centre": centre.round(6).tolist()}


#: half-side of an across-the-boundary sketch, as a share of its face's box diagonal
ACROSS_SIZE = (0.1, 0.45)
#: its aspect (drawn log-uniformly): long thin sketches cross a face and split it
ACROSS_ASPECT = (0.25, 4.0)
#: how deep a notch cuts, as a share of the part's extent along the face normal
NOTCH_DEPTH = (0.15, 0.9)


def _across_sketch(part: Part, rng: np.random.Generator) -> tuple[int, object, np.ndarray, dict[Any, Any]]:
    """A rectangle on a planar face centred on a point of its boundary, so that it reaches
    past the face's edges (as a designer's sketch often does): half of the time it is squared
    to the boundary edge there. Returns the face, the sketch, its outward unit normal, params."""
    cands = _planar_faces(part, min_share=0.01)
    if len(cands) == 0:
        raise EditFailed("no planar face")
    f = int(rng.choice(cands))
    edges = _face_edges(part, f)
    samples = part.features.edge_samples[edges]  # (k, S, 6): points, tangents
    e, s = int(rng.integers(len(edges))), int(rng.integers(1, samples.shape[1] - 1))
    centre, tangent = samples[e, s, :3].astype(float), samples[e, s, 3:6].astype(float)
    n = _unit_normal(part, f)
    bbox = part.features.face[f, F["bbox"]]
    size = float(rng.uniform(*ACROSS_SIZE) * np.linalg.norm(bbox[3:] - bbox[:3]))
    aspect = float(np.exp(rng.uniform(*np.log(ACROSS_ASPECT))))
    squared = bool(rng.random() < 0.5 and np.linalg.norm(tangent) > 1e-9)
    x, y = ops.sketch_axes(n)
    angle = float(np.arctan2(tangent @ y, tangent @ x)) if squared else float(rng.uniform(0, np.pi))
    face = ops.sketch_face(centre, n, "rectangle", size, aspect, angle)
    params = {"face": f, "size": size, "aspect": aspect, "squared": squared, "centre": centre.round(6).tolist()}
    return f, face, n, params


def notch(shape: Shape, part: Part, rng: np.random.Generator, hist: History) -> Any:
    """Cut a rectangle sketched across a planar face's boundary into the part: a notch, a step
    or (a long one) a slot that splits the face."""
    f, face, n, params = _across_sketch(part, rng)
    depth = float(rng.uniform(*NOTCH_DEPTH) * _extent_along(part, n))
    if depth <= 1e-3:
        raise EditFailed("no depth")
    tool, _ = ops.prism(face, -n * depth)
    shape = _finish(shape, hist, ops.cut(shape, tool))
    return _unified(shape, hist), {**params, "depth": depth}


def ledge(shape: Shape, part: Part, rng: np.random.Generator, hist: History) -> Any:
    """Extrude a rectangle sketched across a planar face's boundary outwards (add material that
    reaches past the face: its neighbours grow or are split)."""
    f, face, n, params = _across_sketch(part, rng)
    h = float(rng.uniform(0.2, 1.0) * params["size"])
    tool, _ = ops.prism(face, n * h)
    shape = _finish(shape, hist, ops.fuse(shape, tool))
    return _unified(shape, hist), {**params, "height": h}


def _edge_candidates(part: Part, convexity: tuple[int, ...]) -> np.ndarray:
    g = part.graph
    code = part.features.edges.curves.code
    ok = np.isin(g.edge_convexity, convexity) & np.isin(code, (surfaces.LINE, surfaces.CIRCLE)) & ~g.edge_degenerate
    return np.flatnonzero(ok)


def _local_size(part: Part, e: int) -> float:
    faces = part.graph.edge_faces()[e]
    areas = part.features.face[faces[faces >= 0], F["area"]][:, 0]
    length = part.features.edge[e, E["length"]][0]
    return float(min(length, np.sqrt(max(areas.min(), 0.0)) if len(areas) else length))


def _pick_edges(part: Part, rng: np.random.Generator, convexity: tuple[int, ...]) -> list[int]:
    cands = _edge_candidates(part, convexity)
    if len(cands) == 0:
        cands = _edge_candidates(part, (0, 1))
    if len(cands) == 0:
        raise EditFailed("no edge to round")
    first = int(rng.choice(cands))
    chosen = [first]
    if rng.random() < 0.3:  # a few more edges of the same kind and about the same length
        ln = part.features.edge[cands, E["length"]][:, 0]
        l0 = part.features.edge[first, E["length"]][0]
        similar = cands[(np.abs(ln - l0) <= 0.05 * l0) & (cands != first)]
        if len(similar):
            chosen += [
                int(x) for x in rng.choice(similar, size=min(len(similar), int(rng.integers(1, 4))), replace=False)
            ]
    return chosen


def fillet(shape: Shape, part: Part, rng: np.random.Generator, hist: History) -> Shape:
    """Round one or a few edges (and their tangent chains), radius relative to local size."""
    conv = (0,) if rng.random() < 0.6 else (1,)
    edges = _pick_edges(part, rng, conv)
    r = float(rng.uniform(0.08, 0.3) * min(_local_size(part, e) for e in edges))
    shape = _finish(shape, hist, ops.fillet(shape, [part.index.edges[e] for e in edges], r))
    return shape, {"edges": edges, "radius": r}


def chamfer(shape: Shape, part: Part, rng: np.random.Generator, hist: History) -> Shape:
    """Chamfer one or a few convex edges, size relative to local size."""
    edges = _pick_edges(part, rng, (0,))
    d = float(rng.uniform(0.08, 0.3) * min(_local_size(part, e) for e in edges))
    shape = _finish(shape, hist, ops.chamfer(shape, [part.index.edges[e] for e in edges], d))
    return shape, {"edges": edges, "distance": d}


def defeature(shape: Shape, part: Part, rng: np.random.Generator, hist: History) -> Shape:
    """Remove a hole or a fillet face with the kernel's defeaturing."""
    g = part.graph
    smooth = np.bincount(g.coedge_face[g.edge_convexity[g.coedge_edge] == 2], minlength=g.n_faces)
    code = part.features.surfaces.code
    fillets = np.flatnonzero(((code == surfaces.CYLINDER) | (code == surfaces.TORUS)) & (smooth >= 2))
    cands = np.r_[_holes(part), fillets]
    if len(cands) == 0:
        raise EditFailed("no feature to remove")
    f = int(rng.choice(cands))
    shape = _finish(shape, hist, ops.defeature(shape, [part.index.faces[f]]))
    return shape, {"face": f}


#: how a face group for :func:`offset_group` is drawn, and how often
GROUP_MODES: dict[str, float] = {"face": 0.3, "coplanar": 0.2, "tangent": 0.25, "feature": 0.25}
#: at most this share of the part's faces moves in one group
MAX_GROUP_SHARE = 0.4
#: offset distances as shares of the part's extent along the face normal, drawn log-uniformly:
#: the least, the most outwards, the most into the material (set so the generated pairs' face
#: area changes approach the released variations': ``benchmarks/dataset_profile.py``)
OFFSET_REACH = (0.05, 2.0, 0.6)
#: how often a plane group's offset is drawn relative to the walls next to it instead (a
#: feature's own dimension changes: a boss twice as tall), and those shares (least, most
#: outwards, most inwards: below the walls' height)
LOCAL_SHARE = 0.5
LOCAL_REACH = (0.2, 5.0, 0.85)
#: the ``grow`` family's outward moves as shares of the part's largest box extent, whatever its
#: extent along the move (a 5 mm plate pulled 400 mm thick, as in released variations whose
#: changed faces grow 2.7-fold at the median): the least and the most, drawn log-uniformly
SIZE_REACH = (0.2, 1.0)
#: how often a ``grow`` move is drawn that way (else as its ``direct`` counterpart; half as
#: often, with reach (0.1, 1.0), the generated face area changes stayed near direct's)
SIZE_SHARE = 0.8


def face_group(part: Part, f: int, mode: str, rng: np.random.Generator) -> list[int]:
    """Faces that a designer would move together with face ``f``: ``face`` (it alone),
    ``coplanar`` (every plane face on its plane, e.g. one side of a part across a slot),
    ``tangent`` (its chain of tangent-connected faces: a fillet chain, a slot's rounded ends)
    or ``feature`` (the faces reached from it across edges of one convexity, convex for a
    boss, concave for a pocket, with the tangent ones; at most 8)."""
    g = part.graph
    if mode == "coplanar":
        if part.features.surfaces.code[f] != surfaces.PLANE:
            return [f]
        normals = _outward_plane_normals(part)
        n = normals[f] / np.linalg.norm(normals[f])
        offs = part.features.face[:, F["centroid"]] @ n
        plane = part.features.surfaces.code == surfaces.PLANE
        same = plane & (normals @ n > 1 - 1e-9) & (np.abs(offs - offs[f]) < 1e-6 * _size(part))
        return [int(i) for i in np.flatnonzero(same)]
    if mode == "face":
        return [f]
    adj = g.face_adjacency
    conv = g.edge_convexity[adj[:, 2]]
    allowed = {2} if mode == "tangent" else {2, int(rng.integers(2))}
    across = np.isin(conv, sorted(allowed))
    group, frontier = [f], [f]
    while frontier and len(group) < 8:
        nxt = adj[across & np.isin(adj[:, 0], frontier), 1].tolist()  # in adjacency row order
        frontier = [int(b) for b in dict.fromkeys(nxt) if b not in group]
        group += frontier[: 8 - len(group)]
    return group


def _largest_extent(part: Part) -> float:
    """The part's largest box extent, mm."""
    box = part.features.bbox()
    return float(np.max(box[3:] - box[:3]))


def _by_size(rng: np.random.Generator, size_share: float) -> bool:
    """Whether an outward move is drawn as a share of the part's largest extent (``grow``)."""
    return size_share > 0 and bool(rng.random() < size_share)


def _thin_first(part: Part, faces: np.ndarray, rng: np.random.Generator) -> int:
    """One of the plane ``faces``, drawn with odds inverse to the part's extent along its
    normal: a plate's broad faces (pulled, they make it a block) far more often than its rims."""
    ext = np.array([_extent_along(part, n) for n in _unit_normals(part, faces)])
    w = 1.0 / np.maximum(ext, 1e-3 * max(float(ext.max()), 1e-9))
    return int(rng.choice(faces, p=w / w.sum()))


def _size_distance(part: Part, rng: np.random.Generator) -> float:
    """An outward distance, mm: :data:`SIZE_REACH` of the largest extent, log-uniformly."""
    lo, hi = SIZE_REACH
    return float(np.exp(rng.uniform(np.log(lo), np.log(hi))) * _largest_extent(part))


def _offset_distance(
    part: Part, group: list[int], n: np.ndarray | None, rng: np.random.Generator, out: bool
) -> tuple[float, str]:
    """An offset distance (mm, positive) for :func:`offset_group` and the scale it was drawn on:
    the walls next to the group, or the part's extent along ``n``."""
    ext = _wall_extent(part, group, n) if n is not None else 0.0
    if ext > 0 and rng.random() < LOCAL_SHARE:  # a dimension of the feature itself changes
        scale, reach = "walls", LOCAL_REACH
    else:
        scale, reach = "part", OFFSET_REACH
        ext = _extent_along(part, n) if n is not None else 0.5 * _size(part)
    return float(np.exp(rng.uniform(np.log(reach[0]), np.log(reach[1 if out else 2]))) * max(ext, 1e-6)), scale


def offset_group(shape: Shape, part: Part, rng: np.random.Generator, hist: History, size_share: float = 0.0) -> Any:
    """Direct editing: move a group of faces (:func:`face_group`) along their normals by one
    distance (:data:`OFFSET_REACH` of the part's extent that way), the neighbouring faces
    stretching or shrinking to meet them; with ``size_share``, that often outwards by
    :data:`SIZE_REACH` of the part's largest extent instead. A result whose faces cut through
    each other is refused."""
    area = part.features.face[:, F["area"]][:, 0]
    cands = np.flatnonzero(area > 1e-3 * area.sum())
    if len(cands) == 0:
        raise EditFailed("no face")
    by_size = _by_size(rng, size_share)  # draws nothing without size_share: direct's stream is unchanged
    planes = cands[part.features.surfaces.code[cands] == surfaces.PLANE]
    f = _thin_first(part, planes, rng) if by_size and len(planes) else int(rng.choice(cands))
    modes = sorted(GROUP_MODES)
    w = np.array([GROUP_MODES[m] for m in modes])
    mode = str(rng.choice(modes, p=w / w.sum()))
    group = face_group(part, f, mode, rng)
    if len(group) > MAX_GROUP_SHARE * part.graph.n_faces + 1:
        raise EditFailed("group too large")
    plane = part.features.surfaces.code[f] == surfaces.PLANE
    n = _outward_plane_normals(part)[f] if plane else None
    n = n / np.linalg.norm(n) if n is not None else None
    if by_size:
        out, scale, d = True, "size", _size_distance(part, rng)
    else:
        out = bool(rng.random() < 0.5)
        d, scale = _offset_distance(part, group, n, rng, out)
    d = d if out else -d
    faces = [part.index.faces[i] for i in group]
    new, modified = ops.offset_faces(shape, faces, [d] * len(group))
    if ops.self_intersects(new):
        raise EditFailed("self-intersecting result")
    shape = _finish(shape, hist, (new, modified))
    return _unified(shape, hist), {"faces": group, "mode": mode, "distance": d, "scale": scale}


def _wall_extent(part: Part, group: list[int], n: np.ndarray) -> float:
    """Median extent along ``n`` (mm) of the faces next to ``group`` (the walls an offset of the
    group stretches), over their vertices and UV-grid samples; 0 when none has any."""
    g = part.graph
    adj = g.face_adjacency
    nbrs = sorted(set(adj[np.isin(adj[:, 0], group), 1].tolist()) - set(group))
    ext = []
    for b in nbrs:
        grid = part.features.face_grid[b].reshape(-1, 7)
        ends = g.edge_vertices[g.coedge_edge[g.coedge_face == b]].ravel()
        pts = np.concatenate([grid[grid[:, 6] > 0, :3], part.features.vertex[ends[ends >= 0], :3]])
        proj = pts @ n
        if len(proj):
            ext.append(float(proj.max() - proj.min()))
    ext = [e for e in ext if e > 1e-6 * _size(part)]
    return float(np.median(ext)) if ext else 0.0


GEOMETRIC: dict[str, Callable[..., Any]] = {
    "push_pull": push_pull,
    "hole_resize": hole_resize,
    "hole_move": hole_move,
    "stretch": stretch,
}
CONSTRUCTIVE: dict[str, Callable[..., Any]] = {
    "boss": boss,
    "pocket": pocket,
    "through_hole": through_hole,
    "fillet": fillet,
    "chamfer": chamfer,
    "defeature": defeature,
}
#: the constructive edits of the across recipe: those above plus sketches across a face's
#: boundary, which split faces and change their areas many-fold as the released variations do
CONSTRUCTIVE_ACROSS: dict[str, Callable[..., Any]] = {**CONSTRUCTIVE, "notch": notch, "ledge": ledge}
#: direct editing as in the released variations: groups of faces moved by large amounts
DIRECT: dict[str, Callable[..., Any]] = {
    "offset_group": offset_group,
    "push_pull": partial(push_pull, reach=(0.2, 1.5)),
    "stretch": partial(stretch, reach=(0.1, 3.0), log=True),
    "hole_move": hole_move,
    "hole_resize": partial(hole_resize, log_factor=(0.2, 1.1)),
}
#: direct editing whose moves are mostly outwards and as large as the part whatever its
#: thickness that way (the released variations' many-fold face growth)
GROW: dict[str, Callable[..., Any]] = {
    **DIRECT,
    "offset_group": partial(offset_group, size_share=SIZE_SHARE),
    "push_pull": partial(push_pull, reach=(0.2, 1.5), size_share=SIZE_SHARE),
    "stretch": partial(stretch, reach=(0.1, 3.0), log=True, size_share=SIZE_SHARE),
}
#: moves "up to" another face: faces between vanish, faces on one plane merge (the released
#: variations lose and merge faces several times as often as the other recipes)
FLUSH: dict[str, Callable[..., Any]] = {"flush": flush}
FAMILIES: dict[str, dict[str, Callable[..., Any]]] = {
    "geometric": GEOMETRIC,
    "constructive": CONSTRUCTIVE,
    "direct": DIRECT,
    "grow": GROW,
    "flush": FLUSH,
    "across": CONSTRUCTIVE_ACROSS,
}
#: how often each edit is drawn within its family (relative weights; default 1)
WEIGHTS: dict[str, dict[str, float]] = {
    "geometric": {"stretch": 2.0, "push_pull": 1.5},
    "direct": {"offset_group": 5.0, "stretch": 2.0},
    "grow": {"offset_group": 5.0, "stretch": 2.0},
    "across": {"notch": 3.0, "ledge": 2.0},
}
