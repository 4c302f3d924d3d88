"""A small z-buffer rasteriser in numpy: triangles into a depth and triangle-id image, edges
drawn only where nothing nearer hides them. Orthographic, for ``render``'s static pictures.

Coordinates: a view is (elevation, azimuth) in degrees, Z up. :func:`project` gives screen
x (right), y (down) in pixels and depth (larger is nearer the eye) with the part framed in
the image with a margin, so nothing touches the border.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

#: share of the smaller image side kept free around the framed part
MARGIN = 0.06
#: the smallest pixel box side triangles are grouped by
SMALL = 2
#: candidate pixels covered in one vectorised step
CHUNK = 1 << 20


class Camera(NamedTuple):
    """An orthographic camera framing given points: screen = (p @ axes.T) * scale + offset."""

    axes: np.ndarray  # (3, 3) rows: screen right, screen down, towards the eye
    scale: float  # pixels per mm
    offset: np.ndarray  # (2,) pixels
    size: tuple[int, int]  # (width, height) pixels

    @property
    def eye(self) -> np.ndarray:
        return self.axes[2]


def view_axes(elev: float, azim: float) -> np.ndarray:
    """(3, 3): screen right, screen down and towards the eye for a view (degrees, Z up)."""
    e, a = np.radians(elev), np.radians(azim)
    eye = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    up = np.array([0.0, 0.0, 1.0]) if abs(eye[2]) < 0.999 else np.array([-np.cos(a), -np.sin(a), 0.0])
    right = np.cross(up, eye)
    right /= np.linalg.norm(right)
    true_up = np.cross(eye, right)
    return np.stack([right, -true_up, eye])


def frame(points: np.ndarray, elev: float, azim: float, size: tuple[int, int]) -> Camera:
    """The camera that fits ``points`` (n, 3) into an image of ``size`` with :data:`MARGIN`."""
    axes = view_axes(elev, azim)
    xy = points @ axes[:2].T
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    w, h = size
    room = np.array([w, h]) - 2 * MARGIN * min(w, h)
    scale = float(np.min(room / np.maximum(hi - lo, 1e-9)))
    offset = np.array([w, h]) / 2 - (lo + hi) / 2 * scale
    return Camera(axes, scale, offset, size)


def project(cam: Camera, points: np.ndarray) -> np.ndarray:
    """(n, 3): pixel x, pixel y, depth in mm (larger is nearer)."""
    p = points @ cam.axes.T
    return np.c_[p[:, :2] * cam.scale + cam.offset, p[:, 2]]


def _edge_fn(
    ax: np.ndarray, ay: np.ndarray, bx: np.ndarray, by: np.ndarray, px: np.ndarray, py: np.ndarray
) -> np.ndarray:
    return (bx - ax) * (py - ay) - (by - ay) * (px - ax)


def _cover(tri: np.ndarray, px: np.ndarray, py: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For triangles (k, 3, 3) and candidate pixel centres (k, m): inside mask and depth."""
    x0, y0, z0 = (tri[:, 0, i][:, None] for i in range(3))
    x1, y1, z1 = (tri[:, 1, i][:, None] for i in range(3))
    x2, y2, z2 = (tri[:, 2, i][:, None] for i in range(3))
    area = _edge_fn(x0, y0, x1, y1, x2, y2)
    area = np.where(np.abs(area) < 1e-12, np.nan, area)
    w0 = _edge_fn(x1, y1, x2, y2, px, py) / area
    w1 = _edge_fn(x2, y2, x0, y0, px, py) / area
    w2 = 1.0 - w0 - w1
    inside = (w0 >= -1e-9) & (w1 >= -1e-9) & (w2 >= -1e-9)
    return inside, w0 * z0 + w1 * z1 + w2 * z2


def _splat(
    depth: np.ndarray, ids: np.ndarray, rows: np.ndarray, cols: np.ndarray, z: np.ndarray, tid: np.ndarray
) -> None:
    """Keep, per pixel, the nearest of the given samples (ties: the later triangle)."""
    if len(rows) == 0:
        return
    w = depth.shape[1]
    flat = rows * w + cols
    order = np.lexsort((z, flat))  # by pixel, then depth: the last of each pixel is nearest
    flat, z, tid = flat[order], z[order], tid[order]
    last = np.r_[flat[1:] != flat[:-1], True]
    flat, z, tid = flat[last], z[last], tid[last]
    d, i = depth.reshape(-1), ids.reshape(-1)
    nearer = z > d[flat]
    d[flat[nearer]] = z[nearer]
    i[flat[nearer]] = tid[nearer]


def _pow2(n: np.ndarray) -> np.ndarray:
    """The smallest power of two at least ``n`` (and at least :data:`SMALL`), element-wise."""
    return np.maximum(SMALL, 2 ** np.ceil(np.log2(np.maximum(n, 1))).astype(np.int64))


def unproject(cam: Camera, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """(n, 3) points (mm) at pixel coordinates ``x``, ``y`` and depth ``z``: :func:`project`'s inverse."""
    sx, sy = (x - cam.offset[0]) / cam.scale, (y - cam.offset[1]) / cam.scale
    return sx[:, None] * cam.axes[0] + sy[:, None] * cam.axes[1] + z[:, None] * cam.axes[2]


def _inside(points: np.ndarray, clip: np.ndarray | None) -> np.ndarray:
    if clip is None:
        return np.ones(len(points), dtype=bool)
    return ((points >= clip[0]) & (points <= clip[1])).all(axis=1)


def rasterise(
    cam: Camera,
    positions: np.ndarray,
    triangles: np.ndarray,
    clip: np.ndarray | None = None,
    near: float = np.inf,
) -> tuple[np.ndarray, np.ndarray]:
    """(depth (h, w), triangle id (h, w), -1 where empty) of the triangles seen by ``cam``.

    Triangles are grouped by the size of their pixel box, rounded up to powers of two in x and
    y; each group is covered at once over its boxes (at most :data:`CHUNK` candidate pixels per
    step), so a thin sliver costs its own box and not a square one. Equal to testing every
    pixel centre against every triangle (``tests/viewing/test_raster.py``). ``clip``: (2, 3)
    lower and upper corner of a box (mm): only surface inside it is drawn (a section view);
    ``near``: nothing nearer the eye than this depth (mm) is drawn."""
    w, h = cam.size
    depth = np.full((h, w), -np.inf)
    ids = np.full((h, w), -1, dtype=np.int64)
    if len(triangles) == 0:
        return depth, ids
    tri = project(cam, positions.astype(float))[triangles]  # (T, 3, 3)
    lo = np.clip(np.floor(tri[:, :, :2].min(axis=1) - 0.5).astype(int), 0, [w - 1, h - 1])
    hi = np.clip(np.ceil(tri[:, :, :2].max(axis=1) + 0.5).astype(int), 0, [w - 1, h - 1])
    box = _pow2(hi - lo + 1)  # (T, 2)
    key = box[:, 0] * (1 << 32) + box[:, 1]
    rows_all: list[np.ndarray] = []
    cols_all: list[np.ndarray] = []
    z_all: list[np.ndarray] = []
    t_all: list[np.ndarray] = []
    for k in np.unique(key):
        members = np.flatnonzero(key == k)
        bw, bh = int(box[members[0], 0]), int(box[members[0], 1])
        mx, my = np.meshgrid(np.arange(bw), np.arange(bh))
        gx, gy = mx.reshape(-1), my.reshape(-1)
        step = max(1, CHUNK // (bw * bh))
        for at in range(0, len(members), step):
            sel = members[at : at + step]
            cols = lo[sel, 0][:, None] + gx[None]
            rows = lo[sel, 1][:, None] + gy[None]
            inside, z = _cover(tri[sel], cols + 0.5, rows + 0.5)
            inside &= (cols <= hi[sel, 0][:, None]) & (rows <= hi[sel, 1][:, None])
            a, b = np.nonzero(inside)
            rows_all.append(rows[a, b])
            cols_all.append(cols[a, b])
            z_all.append(z[a, b])
            t_all.append(sel[a])
    rows, cols, z, t = (np.concatenate(x) for x in (rows_all, cols_all, z_all, t_all))
    if clip is not None or near < np.inf:
        keep = _inside(unproject(cam, cols + 0.5, rows + 0.5, z), clip) & (z <= near)
        rows, cols, z, t = rows[keep], cols[keep], z[keep], t[keep]
    _splat(depth, ids, rows, cols, z, t)
    return depth, ids


def visible_edge_pixels(
    cam: Camera,
    depth: np.ndarray,
    polylines: list[np.ndarray],
    tolerance: float,
    clip: np.ndarray | None = None,
    near: float = np.inf,
) -> tuple[np.ndarray, np.ndarray]:
    """(rows, cols) of the edge polylines' pixels that nothing nearer hides: each polyline is
    sampled every half pixel and a sample is kept when its depth is within ``tolerance`` (mm)
    of the z-buffer's (or the pixel is empty), and inside ``clip`` and beyond ``near`` (as
    :func:`rasterise`)."""
    h, w = depth.shape
    padded = np.pad(depth, 1, constant_values=-np.inf)
    # the farthest surface in each pixel's 3 x 3 neighbourhood: an edge on a face's boundary
    # lies on it; one behind a face is hidden by every neighbour
    far = np.min([padded[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w] for dr in (-1, 0, 1) for dc in (-1, 0, 1)], axis=0)
    lines = [q for q in polylines if len(q) >= 2]
    if not lines:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    pts = np.concatenate(lines).astype(float)
    last = np.cumsum([len(q) for q in lines]) - 1  # a polyline's last point starts no segment
    first = np.setdiff1d(np.arange(len(pts) - 1), last)
    p = project(cam, pts)
    seg = np.linalg.norm(p[first + 1, :2] - p[first, :2], axis=1)
    n = np.clip(np.ceil(seg / 0.5).astype(int), 1, 8 * (w + h))  # a close-up's long edges: bounded
    start = np.repeat(first, n)
    t = np.arange(len(start)) - np.repeat(np.cumsum(n) - n, n)  # 0 .. n-1 within each segment
    s = p[start] + (p[start + 1] - p[start]) * (t / np.repeat(n, n))[:, None]
    s = np.concatenate([s, p[last]])  # every polyline's end point too
    c, r = np.floor(s[:, 0]).astype(int), np.floor(s[:, 1]).astype(int)
    ok = (c >= 0) & (c < w) & (r >= 0) & (r < h)
    ok &= _inside(unproject(cam, s[:, 0], s[:, 1], s[:, 2]), clip) & (s[:, 2] <= near)
    c, r, z = c[ok], r[ok], s[ok, 2]
    seen = z >= far[r, c] - tolerance
    return r[seen], c[seen]
