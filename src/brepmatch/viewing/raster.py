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
#: triangles with a pixel box at most this wide go through the vectorised path
SMALL = 8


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


def _edge_fn(ax, ay, bx, by, px, py):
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


def _splat(depth, ids, rows, cols, z, tid) -> None:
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


def rasterise(cam: Camera, positions: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(depth (h, w), triangle id (h, w), -1 where empty) of the triangles seen by ``cam``."""
    w, h = cam.size
    depth = np.full((h, w), -np.inf)
    ids = np.full((h, w), -1, dtype=np.int64)
    if len(triangles) == 0:
        return depth, ids
    tri = project(cam, positions.astype(float))[triangles]  # (T, 3, 3)
    lo = np.clip(np.floor(tri[:, :, :2].min(axis=1) - 0.5).astype(int), 0, [w - 1, h - 1])
    hi = np.clip(np.ceil(tri[:, :, :2].max(axis=1) + 0.5).astype(int), 0, [w - 1, h - 1])
    span = (hi - lo + 1).max(axis=1)
    small = np.flatnonzero(span <= SMALL)
    if len(small):
        gx, gy = np.meshgrid(np.arange(SMALL), np.arange(SMALL))
        cols = lo[small, 0][:, None] + gx.reshape(-1)[None]
        rows = lo[small, 1][:, None] + gy.reshape(-1)[None]
        inside, z = _cover(tri[small], cols + 0.5, rows + 0.5)
        inside &= (cols <= hi[small, 0][:, None]) & (rows <= hi[small, 1][:, None])
        k, m = np.nonzero(inside)
        _splat(depth, ids, rows[k, m], cols[k, m], z[k, m], small[k])
    for t in np.flatnonzero(span > SMALL):
        xs, ys = np.arange(lo[t, 0], hi[t, 0] + 1), np.arange(lo[t, 1], hi[t, 1] + 1)
        gx, gy = np.meshgrid(xs, ys)
        inside, z = _cover(tri[t : t + 1], gx.reshape(1, -1) + 0.5, gy.reshape(1, -1) + 0.5)
        m = np.flatnonzero(inside[0])
        _splat(depth, ids, gy.reshape(-1)[m], gx.reshape(-1)[m], z[0, m], np.full(len(m), t))
    return depth, ids


def visible_edge_pixels(
    cam: Camera, depth: np.ndarray, polylines: list[np.ndarray], tolerance: float
) -> tuple[np.ndarray, np.ndarray]:
    """(rows, cols) of the edge polylines' pixels that nothing nearer hides: each polyline is
    sampled every half pixel and a sample is kept when its depth is within ``tolerance`` (mm)
    of the z-buffer's (or the pixel is empty)."""
    h, w = depth.shape
    padded = np.pad(depth, 1, constant_values=-np.inf)
    # the farthest surface in each pixel's 3 x 3 neighbourhood: an edge on a face's boundary
    # lies on it; one behind a face is hidden by every neighbour
    far = np.min([padded[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w] for dr in (-1, 0, 1) for dc in (-1, 0, 1)], axis=0)
    rows, cols = [], []
    for pts in polylines:
        if len(pts) < 2:
            continue
        p = project(cam, pts.astype(float))
        seg = np.linalg.norm(np.diff(p[:, :2], axis=0), axis=1)
        n = np.maximum(np.ceil(seg / 0.5).astype(int), 1)
        t = np.concatenate([np.arange(k) / k for k in n])
        start = np.repeat(np.arange(len(seg)), n)
        s = p[start] + (p[start + 1] - p[start]) * t[:, None]
        c, r = np.floor(s[:, 0]).astype(int), np.floor(s[:, 1]).astype(int)
        ok = (c >= 0) & (c < w) & (r >= 0) & (r < h)
        c, r, z = c[ok], r[ok], s[ok, 2]
        seen = z >= far[r, c] - tolerance
        rows.append(r[seen])
        cols.append(c[seen])
    if not rows:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    return np.concatenate(rows), np.concatenate(cols)
