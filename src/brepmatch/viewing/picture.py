"""The one drawing of a matched pair that ``render`` and the report share: both parts in the
original's frame (the updated part's bodies moved back by the motions the matching found),
faces coloured by what happened to them, one camera for both, the view that shows most of what
changed, and insets for the changes still too small to see.

A changed face counts as seen where at least :data:`MIN_PIXELS` pixels of its colour show (in
the main view or an inset, edge lines excluded); :attr:`Drawing.hidden` lists the rest.
Lengths are mm, pictures (h, w, 3) RGB in [0, 1].
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np

from brepmatch.kernel.mesh import Mesh, tessellate
from brepmatch.reporting.changes import Difference, Side, motions
from brepmatch.viewing import raster
from brepmatch.viewing.colours import CLASS_COLOURS, UNMATCHED_ORIGINAL, UNMATCHED_UPDATED, hex_to_rgb, pair_colours
from brepmatch.viewing.views import AUTO_CANDIDATES, VIEWS

if TYPE_CHECKING:
    from brepmatch.loading.part import Part
    from brepmatch.matching.result import Matches

#: :func:`~brepmatch.kernel.mesh.tessellate`'s quality for pictures (deflection 1/250 of the diagonal)
MESH_QUALITY = 0.25
#: and its angular deflection, radians (a small hole still gets 13 sides)
MESH_ANGLE = 0.5
#: how many pixels of its colour a changed face needs to count as seen
MIN_PIXELS = 30
#: an inset's picture, pixels
INSET_SIZE = (210, 210)
#: insets per panel at most (``render``; the report shows every one it needs, up to
#: :data:`REPORT_INSETS`)
MAX_INSETS = 6
REPORT_INSETS = 150
#: rounds of ever tighter clusters for the changes an inset still shows too small
ROUNDS = 5
#: an inset's view is chosen at this share of its size (and pixel counts scaled to it)
CHOICE_SHARE = 0.5
#: views rasterised when choosing one (the others are ranked out by how much they face the changes)
RANKED = 2
#: the picture size the view is chosen at
CHOICE_SIZE = (128, 128)
#: a first cluster of small changes spans at most this share of the part's diagonal
CLUSTER_SHARE = 0.12
Scheme = Literal["changes", "pairs"]
SIDES: tuple[Side, Side] = ("original", "updated")
EDGE_RGB = (0.1, 0.1, 0.12)


@dataclass(frozen=True)
class Inset:
    """A zoomed section of one panel: its number, the changed faces it was made for, its clip
    box ((2, 3) corners, mm, the original's frame), view, picture and pixels seen per face."""

    side: Side
    number: int
    faces: tuple[int, ...]
    box: np.ndarray
    view: tuple[float, float]
    image: np.ndarray
    seen: dict[int, int]


@dataclass
class Drawing:
    """Both panels' pictures (one camera), the view, the changed faces' pixels seen in the main
    view per side, and the insets."""

    view: tuple[float, float]
    camera: raster.Camera
    images: tuple[np.ndarray, np.ndarray]
    seen: tuple[dict[int, int], dict[int, int]]
    changed: tuple[np.ndarray, np.ndarray]
    insets: list[Inset] = field(default_factory=list)

    def best_seen(self, side: Side) -> dict[int, int]:
        """Per changed face of ``side``: the most pixels it shows in the main view or an inset."""
        k = SIDES.index(side)
        out = dict(self.seen[k])
        for inset in self.insets:
            if inset.side == side:
                for f, n in inset.seen.items():
                    out[f] = max(out.get(f, 0), n)
        return out

    def hidden(self, side: Side) -> list[int]:
        """The changed faces of ``side`` seen nowhere with :data:`MIN_PIXELS` pixels."""
        best = self.best_seen(side)
        return [int(f) for f in np.flatnonzero(self.changed[SIDES.index(side)]) if best.get(int(f), 0) < MIN_PIXELS]


class Panel:
    """One side's mesh in the drawing frame, its face colours and which faces changed."""

    def __init__(self, mesh: Mesh, colours: np.ndarray, changed: np.ndarray) -> None:
        self.mesh, self.colours, self.changed = mesh, colours, changed
        tri = mesh.positions[mesh.triangles].astype(float)
        n = len(changed)
        self.lo = np.full((n, 3), np.inf)
        self.hi = np.full((n, 3), -np.inf)
        order = np.argsort(mesh.triangle_face, kind="stable")
        faces, start = np.unique(mesh.triangle_face[order], return_index=True)
        if len(faces):
            self.lo[faces] = np.minimum.reduceat(tri.min(axis=1)[order], start)
            self.hi[faces] = np.maximum.reduceat(tri.max(axis=1)[order], start)
        normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        area2 = np.linalg.norm(normal, axis=1, keepdims=True)
        self.normal = normal / np.maximum(area2, 1e-12)
        #: per face: area-weighted outward normal over its area (length 1 when flat, less when curved)
        area = np.bincount(mesh.triangle_face, area2[:, 0], n).astype(float)
        summed = np.stack([np.bincount(mesh.triangle_face, normal[:, k], n) for k in range(3)], axis=1)
        self.face_normal = summed / np.maximum(area, 1e-300)[:, None]
        self.face_area = area / 2
        #: per face: the centre of its largest triangle (a point on the face)
        self.face_point = np.full((n, 3), np.nan)
        order = np.argsort(area2[:, 0])  # the largest of each face written last
        self.face_point[mesh.triangle_face[order]] = tri[order].mean(axis=1)
        self.tri_lo, self.tri_hi = tri.min(axis=1), tri.max(axis=1)
        self.tri_area = area2[:, 0] / 2
        off = mesh.edge_offsets
        self.lines = [mesh.edge_points[off[k] : off[k + 1]].astype(float) for k in range(len(off) - 1)]
        big = np.array([[np.inf] * 3, [-np.inf] * 3])
        boxes = [np.stack([p.min(axis=0), p.max(axis=0)]) if len(p) else big for p in self.lines]
        self.line_box = np.array(boxes).reshape(-1, 2, 3)

    def within(self, clip: np.ndarray | None) -> tuple[np.ndarray, list[np.ndarray]]:
        """The triangles (indices) and edge polylines whose boxes meet ``clip`` (all without one)."""
        if clip is None:
            return np.arange(len(self.mesh.triangles)), self.lines
        meets = ((self.tri_hi >= clip[0]) & (self.tri_lo <= clip[1])).all(axis=1)
        hits = ((self.line_box[:, 1] >= clip[0]) & (self.line_box[:, 0] <= clip[1])).all(axis=1)
        lines = [self.lines[k] for k in np.flatnonzero(hits)]
        return np.flatnonzero(meets), lines

    def zbuffer(
        self,
        cam: raster.Camera,
        clip: np.ndarray | None = None,
        near: float = np.inf,
        within: tuple[np.ndarray, list[np.ndarray]] | None = None,
    ) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
        """(depth, triangle index into the whole mesh or -1, the polylines in the box); ``clip``,
        ``near``: as :func:`~brepmatch.viewing.raster.rasterise`; ``within``: :meth:`within` of
        ``clip``, when already known."""
        keep, lines = within or self.within(clip)
        corners = self.mesh.positions[self.mesh.triangles[keep]].reshape(-1, 3)  # only what is drawn
        depth, ids = raster.rasterise(cam, corners, np.arange(len(corners)).reshape(-1, 3), clip, near)
        return depth, np.where(ids >= 0, keep[np.maximum(ids, 0)], -1), lines


def _moved_back(mesh: Mesh, face_m: np.ndarray, edge_m: np.ndarray) -> Mesh:
    """``mesh`` (of the updated part) with each face's and edge's points carried back by the
    inverse of its body's motion (``face_m``, ``edge_m``: (n, 4, 4) original → updated)."""
    if np.allclose(face_m, np.eye(4)) and np.allclose(edge_m, np.eye(4)):
        return mesh
    inv_f, inv_e = np.linalg.inv(face_m), np.linalg.inv(edge_m)
    node_face = np.zeros(len(mesh.positions), dtype=np.int64)
    node_face[mesh.triangles.reshape(-1)] = np.repeat(mesh.triangle_face, 3)
    pts = mesh.positions.astype(float)
    pos = np.einsum("nij,nj->ni", inv_f[node_face, :3, :3], pts) + inv_f[node_face, :3, 3]
    counts = np.diff(mesh.edge_offsets)
    point_edge = np.repeat(np.arange(len(counts)), counts)
    ep = mesh.edge_points.astype(float)
    epos = np.einsum("nij,nj->ni", inv_e[point_edge, :3, :3], ep) + inv_e[point_edge, :3, 3]
    return Mesh(
        pos.astype(np.float32),
        mesh.triangles,
        mesh.triangle_face,
        epos.astype(np.float32),
        mesh.edge_offsets,
        mesh.vertices,
    )


def with_grid_faces(mesh: Mesh, part: Part) -> Mesh:
    """``mesh`` with a stand-in for every face the mesher gave no triangles: the face's UV
    sample grid (:mod:`brepmatch.features.faces`, sample centres, so a little inside its
    boundary), two triangles per cell whose corners are all inside, wound to face the
    grid's material normals."""
    n = part.counts()["faces"]
    empty = np.setdiff1d(np.arange(n), mesh.triangle_face)
    grid = part.features.face_grid
    pos, tris, owner = [mesh.positions], [mesh.triangles], [mesh.triangle_face]
    base = len(mesh.positions)
    for f in empty:
        g = grid[f].reshape(-1, 7).astype(float)
        side = grid.shape[1]
        at = np.arange(side * side).reshape(side, side)
        a, b, c, d = at[:-1, :-1].ravel(), at[1:, :-1].ravel(), at[:-1, 1:].ravel(), at[1:, 1:].ravel()
        cells = np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)])
        cells = cells[(g[cells, 6] > 0.5).all(axis=1)]
        if len(cells) == 0:
            continue
        p = g[:, :3]
        normal = np.cross(p[cells[:, 1]] - p[cells[:, 0]], p[cells[:, 2]] - p[cells[:, 0]])
        flip = np.einsum("ij,ij->i", normal, g[cells, 3:6].mean(axis=1)) < 0
        cells[flip] = cells[flip][:, ::-1]
        pos.append(p.astype(np.float32))
        tris.append((cells + base).astype(np.int32))
        owner.append(np.full(len(cells), f, dtype=np.int32))
        base += len(p)
    if len(pos) == 1:
        return mesh
    return Mesh(
        np.concatenate(pos),
        np.concatenate(tris),
        np.concatenate(owner),
        mesh.edge_points,
        mesh.edge_offsets,
        mesh.vertices,
    )


def _colours(diff: Difference, matches: Matches, side: Side, n: int, scheme: Scheme) -> np.ndarray:
    if scheme == "changes":
        rgb = {c: hex_to_rgb(h) for c, h in CLASS_COLOURS.items()}
        return np.array([rgb[c] for c in diff.classes("faces", side)]).reshape(n, 3)
    out = np.tile(hex_to_rgb(UNMATCHED_ORIGINAL if side == "original" else UNMATCHED_UPDATED), (n, 1))
    pal = pair_colours(len(matches.faces))
    for row, m in enumerate(matches.faces):
        out[m.original if side == "original" else m.updated] = pal[row]
    return out


def panels(original: Part, updated: Part, matches: Matches, diff: Difference, scheme: Scheme) -> tuple[Panel, Panel]:
    """Both sides tessellated, the updated one moved into the original's frame, coloured."""
    out = []
    for side, part in zip(SIDES, (original, updated)):
        mesh = with_grid_faces(tessellate(part.shape, part.size(), MESH_QUALITY, MESH_ANGLE), part)
        if side == "updated":
            fm, em = (motions(part, matches, kind, "updated") for kind in ("faces", "edges"))
            mesh = _moved_back(mesh, fm, em)
        n = part.counts()["faces"]
        changed = np.array([c != "unchanged" for c in diff.classes("faces", side)], dtype=bool).reshape(n)
        out.append(Panel(mesh, _colours(diff, matches, side, n, scheme), changed))
    return out[0], out[1]


def shade(
    cam: raster.Camera, panel: Panel, edge_width: int, clip: np.ndarray | None = None, near: float = np.inf
) -> tuple[np.ndarray, np.ndarray]:
    """(picture (h, w, 3), pixels of its colour seen per face (n,)) of one panel: flat-shaded
    faces by the z-buffer on white, dark edges where nothing hides them."""
    w, h = cam.size
    mesh = panel.mesh
    depth, ids, lines = panel.zbuffer(cam, clip, near)
    light = cam.eye + np.array([0.3, -0.2, 0.6])
    light /= np.linalg.norm(light)
    shade_ = 0.45 + 0.55 * np.abs(panel.normal @ light)
    img = np.ones((h, w, 3))
    hit = ids >= 0
    img[hit] = np.clip(panel.colours[mesh.triangle_face[ids[hit]]] * shade_[ids[hit], None], 0, 1)
    r, c = raster.visible_edge_pixels(cam, depth, lines, tolerance=2.5 / cam.scale, clip=clip, near=near)
    edge = np.zeros((h, w), dtype=bool)
    for dr in range(edge_width):
        for dc in range(edge_width):
            edge[np.clip(r + dr, 0, h - 1), np.clip(c + dc, 0, w - 1)] = True
    img[edge] = EDGE_RGB
    shown = hit & ~edge
    seen = np.bincount(mesh.triangle_face[ids[shown]], minlength=len(panel.changed))
    return img, seen


def _face_pixels(
    cam: raster.Camera,
    panel: Panel,
    clip: np.ndarray | None = None,
    near: float = np.inf,
    within: tuple[np.ndarray, list[np.ndarray]] | None = None,
) -> np.ndarray:
    """Pixels per face in ``cam``'s z-buffer (no shading, no edges): for choosing views."""
    _, ids, _ = panel.zbuffer(cam, clip, near, within)
    return np.bincount(panel.mesh.triangle_face[ids[ids >= 0]], minlength=len(panel.changed))


def _score(pixels: np.ndarray, faces: np.ndarray, need: float) -> tuple[int, float]:
    """Faces of ``faces`` with at least ``need`` pixels, then their pixels (capped per face)."""
    px = pixels[faces]
    return int((px >= need).sum()), float(np.minimum(px, 4 * need).sum())


def _facing(panel: Panel, faces: np.ndarray, view: tuple[float, float]) -> float:
    """How much of ``faces`` faces the eye of ``view`` (mm², occlusion ignored): a cheap first
    ranking of views before any is rasterised."""
    tri = np.flatnonzero(np.isin(panel.mesh.triangle_face, faces))
    eye = raster.view_axes(*view)[2]
    return float((np.abs(panel.normal[tri] @ eye) * panel.tri_area[tri]).sum())


def _ranked(
    pair: list[tuple[Panel, np.ndarray]], views: list[tuple[float, float]], keep: int
) -> list[tuple[float, float]]:
    """The ``keep`` views of ``views`` that face the given faces most (:func:`_facing`)."""
    score = [sum(_facing(p, f, v) for p, f in pair) for v in views]
    return [views[k] for k in np.argsort(score, kind="stable")[::-1][:keep]]


def choose_view(pair: tuple[Panel, Panel], points: np.ndarray) -> tuple[float, float]:
    """Among :data:`~brepmatch.viewing.views.AUTO_CANDIDATES`, the view in which most changed
    faces of both panels show (then most of their pixels): the :data:`RANKED` that face them
    most are rasterised and compared. Isometric when nothing changed."""
    if not any(p.changed.any() for p in pair):
        return VIEWS["iso"]
    best: tuple[float, float] = VIEWS["iso"]
    score = (-1, -1.0)
    for view in _ranked([(p, np.flatnonzero(p.changed)) for p in pair], list(AUTO_CANDIDATES), RANKED):
        cam = raster.frame(points, *view, CHOICE_SIZE)
        got = [_score(_face_pixels(cam, p), np.flatnonzero(p.changed), 1.0) for p in pair]
        s = (sum(g[0] for g in got), sum(g[1] for g in got))
        if s > score:
            best, score = view, s
    return best


def _clusters(panel: Panel, faces: list[int], limit: float) -> list[list[int]]:
    """Faces grouped greedily so that each group's box spans at most ``limit`` (mm) and its
    flat faces face about one way (within 70°), so one view can look at all of them."""
    groups: list[tuple[np.ndarray, np.ndarray, np.ndarray, list[int]]] = []
    for f in faces:
        n = panel.face_normal[f]
        for k, (lo, hi, normal, members) in enumerate(groups):
            nlo, nhi = np.minimum(lo, panel.lo[f]), np.maximum(hi, panel.hi[f])
            turned = (
                np.linalg.norm(n) > 0.5 and np.linalg.norm(normal) > 0.5 and n @ normal < 0.34 * np.linalg.norm(normal)
            )
            if np.linalg.norm(nhi - nlo) <= limit and not turned:
                groups[k] = (nlo, nhi, normal + n, [*members, f])
                break
        else:
            groups.append((panel.lo[f].copy(), panel.hi[f].copy(), n.copy(), [f]))
    return [g[3] for g in groups]


def _towards(normal: np.ndarray) -> tuple[float, float]:
    """(elevation, azimuth) of the view from ``normal``'s side (degrees)."""
    u = normal / np.linalg.norm(normal)
    return float(np.degrees(np.arcsin(np.clip(u[2], -1, 1)))), float(np.degrees(np.arctan2(u[1], u[0])))


def _inset(
    panel: Panel, side: Side, faces: list[int], diag: float, edge_width: int, box: np.ndarray | None = None
) -> Inset:
    """The inset for one cluster: a section around it (its box, or ``box``, and nothing nearer
    the eye than its nearest point), seen from the side its faces face or from the oblique view
    that shows most of them, and its picture."""
    if box is None:
        lo, hi = panel.lo[faces].min(axis=0), panel.hi[faces].max(axis=0)
        pad = max(0.35 * float(np.linalg.norm(hi - lo)), 0.004 * diag)
        box = np.stack([lo - pad, hi + pad])
    else:
        pad = float(np.linalg.norm(box[1] - box[0]))
    corners = np.array([[box[i, 0], box[j, 1], box[k, 2]] for i in (0, 1) for j in (0, 1) for k in (0, 1)])
    members, near = np.array(faces), panel.within(box)
    own = panel.mesh.positions[panel.mesh.triangles[np.isin(panel.mesh.triangle_face, members)]].reshape(-1, 3)
    normal = panel.face_normal[members].sum(axis=0)
    views: list[tuple[float, float]] = list(AUTO_CANDIDATES)
    if np.linalg.norm(normal) > 0.3 * len(faces):  # faces that face one way: look from there too
        views.insert(0, _towards(normal))
    views = _ranked([(panel, members)], views, 1 if len(faces) == 1 else RANKED)
    best: tuple[tuple[int, float], raster.Camera, float] | None = None
    chosen: tuple[float, float] = AUTO_CANDIDATES[0]
    small = (int(INSET_SIZE[0] * CHOICE_SHARE), int(INSET_SIZE[1] * CHOICE_SHARE))
    for view in views:
        cam = raster.frame(corners, *view, small)
        front = float(raster.project(cam, own.astype(float))[:, 2].max()) + 1e-3 * pad if len(own) else np.inf
        s = _score(_face_pixels(cam, panel, box, front, near), members, MIN_PIXELS * CHOICE_SHARE**2)
        if best is None or s > best[0]:
            best, chosen = (s, cam, front), view
    assert best is not None
    img, seen = shade(raster.frame(corners, *chosen, INSET_SIZE), panel, edge_width, box, best[2])
    return Inset(side, 0, tuple(faces), box, chosen, img, {f: int(seen[f]) for f in faces})


def insets(
    panel: Panel, side: Side, seen: np.ndarray, diag: float, most: int = MAX_INSETS, edge_width: int = 1
) -> list[Inset]:
    """Insets for the changed faces of ``panel`` the main view shows with fewer than
    :data:`MIN_PIXELS` pixels (``seen``: pixels per face there): clusters of them, the largest
    first, then tighter clusters for what is still too small, at most ``most``; an inset that
    shows none of its faces is dropped."""
    pending = [int(f) for f in np.flatnonzero(panel.changed & (seen < MIN_PIXELS)) if np.isfinite(panel.lo[f]).all()]
    out: list[Inset] = []
    limit = CLUSTER_SHARE * diag
    for _ in range(ROUNDS):
        still: list[int] = []
        for group in sorted(_clusters(panel, pending, limit), key=len, reverse=True):
            if len(out) >= most:
                return out
            got = _inset(panel, side, group, diag, edge_width)
            if any(n >= MIN_PIXELS for n in got.seen.values()):
                out.append(got)
            still += [f for f in group if got.seen[f] < MIN_PIXELS]
        if not still:
            return out
        pending, limit = still, limit / 3
    for f in pending:  # what even a tight cluster shows too small: a close-up of a piece of it
        if len(out) >= most:
            break
        half = max(2.0 * float(np.sqrt(panel.face_area[f])), 1e-5 * diag)
        got = _inset(
            panel, side, [f], diag, edge_width, np.stack([panel.face_point[f] - half, panel.face_point[f] + half])
        )
        if got.seen[f] >= MIN_PIXELS:
            out.append(got)
    return out


def draw(
    original: Part,
    updated: Part,
    matches: Matches,
    diff: Difference,
    panel_size: tuple[int, int],
    view: tuple[float, float] | None = None,
    scheme: Scheme = "changes",
    edge_width: int = 2,
    most_insets: int = MAX_INSETS,
) -> Drawing:
    """The drawing of a pair: both panels at ``panel_size`` (w, h pixels) under one camera,
    ``view`` (elevation, azimuth; None: :func:`choose_view`), and up to ``most_insets`` insets
    for each side."""
    pair = panels(original, updated, matches, diff, scheme)
    points = np.concatenate([p.mesh.positions for p in pair] + [p.mesh.edge_points for p in pair]).astype(float)
    if len(points) == 0:
        points = np.zeros((1, 3))
    chosen = choose_view(pair, points) if view is None else view
    cam = raster.frame(points, *chosen, panel_size)
    images, seen, found = [], [], []
    diag = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0))) or 1.0
    for side, panel in zip(SIDES, pair):
        img, px = shade(cam, panel, edge_width)
        images.append(img)
        seen.append({int(f): int(px[f]) for f in np.flatnonzero(panel.changed)})
        found += insets(panel, side, px, diag, most_insets)
    numbered = [Inset(i.side, k + 1, i.faces, i.box, i.view, i.image, i.seen) for k, i in enumerate(found)]
    return Drawing(
        chosen, cam, (images[0], images[1]), (seen[0], seen[1]), (pair[0].changed, pair[1].changed), numbered
    )
