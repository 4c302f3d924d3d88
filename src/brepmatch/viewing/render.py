"""Static pictures of a matched pair (headless: numpy's z-buffer and matplotlib's Agg backend,
no display, no GPU), in the viewer's colours: both parts side by side at one scale,
flat-shaded faces, dark visible edges."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from brepmatch.errors import BadInputError
from brepmatch.kernel.mesh import tessellate
from brepmatch.matching.result import Matches, write_bytes_atomic
from brepmatch.viewing.colours import UNMATCHED_ORIGINAL, UNMATCHED_UPDATED, hex_to_rgb, pair_colours
from brepmatch.viewing import raster
from brepmatch.viewing.views import AUTO_CANDIDATES, VIEWS
import io

if TYPE_CHECKING:
    from brepmatch.loading.part import Part


def face_colours(matches: Matches, n_original: int, n_updated: int) -> tuple[np.ndarray, np.ndarray]:
    """(n, 3) RGB per face of each part: pair colours for matched faces, warning colours for the rest."""
    co = np.tile(hex_to_rgb(UNMATCHED_ORIGINAL), (n_original, 1))
    cu = np.tile(hex_to_rgb(UNMATCHED_UPDATED), (n_updated, 1))
    pal = pair_colours(len(matches.faces))
    for row, m in enumerate(matches.faces):
        co[m.original] = pal[row]
        cu[m.updated] = pal[row]
    return co, cu


def _shaded(cam: raster.Camera, mesh, colours: np.ndarray, edge_width: int) -> np.ndarray:
    """(h, w, 3) picture of one part: flat-shaded faces by the z-buffer, white background,
    dark edges where nothing hides them."""
    w, h = cam.size
    depth, ids = raster.rasterise(cam, mesh.positions, mesh.triangles)
    tri = mesh.positions[mesh.triangles].astype(float)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    light = cam.eye + np.array([0.3, -0.2, 0.6])
    light /= np.linalg.norm(light)
    shade = 0.45 + 0.55 * np.abs(n @ light)
    img = np.ones((h, w, 3))
    hit = ids >= 0
    img[hit] = np.clip(colours[mesh.triangle_face[ids[hit]]] * shade[ids[hit], None], 0, 1)
    off = mesh.edge_offsets
    lines = [mesh.edge_points[off[k] : off[k + 1]] for k in range(len(off) - 1)]
    r, c = raster.visible_edge_pixels(cam, depth, lines, tolerance=2.5 / cam.scale)
    for dr in range(edge_width):
        for dc in range(edge_width):
            img[np.clip(r + dr, 0, h - 1), np.clip(c + dc, 0, w - 1)] = (0.1, 0.1, 0.12)
    return img


def changed_faces(matches: Matches, n_original: int, n_updated: int) -> tuple[np.ndarray, np.ndarray]:
    """Masks of the faces a picture should show: the original's removed ones, and the updated
    part's added and modified ones."""
    removed = np.ones(n_original, dtype=bool)
    added = np.ones(n_updated, dtype=bool)
    for m in matches.faces:
        removed[[m.original, *m.merged]] = False
        added[[m.updated, *m.also]] = m.change == "modified"
    return removed, added


def best_view(meshes: tuple, masks: tuple[np.ndarray, np.ndarray], points: np.ndarray) -> tuple[float, float]:
    """The candidate view (:data:`~brepmatch.viewing.views.AUTO_CANDIDATES`) in which the most
    pixels show a changed face of either part (the isometric view when nothing changed)."""
    best, score = VIEWS["iso"], 0
    for view in AUTO_CANDIDATES:
        cam = raster.frame(points, *view, (160, 160))
        seen = 0
        for mesh, mask in zip(meshes, masks):
            _, ids = raster.rasterise(cam, mesh.positions, mesh.triangles)
            hit = ids[ids >= 0]
            seen += int(mask[mesh.triangle_face[hit]].sum()) if len(hit) else 0
        if seen > score:
            best, score = view, seen
    return best


def render(
    original: Part,
    updated: Part,
    matches: Matches,
    out: str | Path,
    view: str = "auto",
    size: tuple[int, int] = (1400, 700),
    title: str | None = None,
) -> Path:
    """Write a PNG of both parts (original left, updated right) coloured by ``matches``, drawn
    by a z-buffer (:mod:`~brepmatch.viewing.raster`: hidden faces and edges hidden), framed
    whole with a margin. ``view``: a name of :data:`~brepmatch.viewing.views.VIEWS`, or
    ``auto``: the view that shows most of the changed faces."""
    if view not in VIEWS and view != "auto":
        raise BadInputError(f"unknown view {view!r} (auto, or one of {', '.join(VIEWS)})")

    # matplotlib (about 0.3 s) loads only when a picture is drawn
    import matplotlib

    matplotlib.use("Agg")
    # matplotlib (about 0.3 s) loads only when a picture is drawn
    import matplotlib.pyplot as plt

    mo = tessellate(original.shape, original.size(), quality=0.5)
    mu = tessellate(updated.shape, updated.size(), quality=0.5)
    co, cu = face_colours(matches, original.counts()["faces"], updated.counts()["faces"])
    points = np.concatenate([mo.positions, mu.positions, mo.edge_points, mu.edge_points]).astype(float)
    if view == "auto":
        masks = changed_faces(matches, original.counts()["faces"], updated.counts()["faces"])
        elev, azim = best_view((mo, mu), masks, points)
    else:
        elev, azim = VIEWS[view]
    dpi = 100
    fs = float(np.clip(size[0] / 130.0, 6.0, 11.0))  # font size that fits the picture
    fig = plt.figure(figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi)
    top, bottom = 0.9, 0.08
    panel = (size[0] // 2, max(50, int(size[1] * (top - bottom))))
    # both parts framed by one camera (the same scale), each panel showing its own part whole
    cam = raster.frame(points, elev, azim, panel)
    width = 2 if size[0] >= 1200 else 1
    sides = ((mo, co, "original", original.counts()["faces"]), (mu, cu, "updated", updated.counts()["faces"]))
    for k, (mesh, col, name, total) in enumerate(sides):
        ax = fig.add_axes((k / 2, bottom, 0.5, top - bottom))
        ax.imshow(_shaded(cam, mesh, col, width), interpolation="nearest")
        ax.set_axis_off()
        ax.set_title(f"{name}: {len(matches.faces)} of {total} faces matched", fontsize=fs, y=0.98)
    _legend(fig, fs)
    if title and size[1] >= 400:
        fig.suptitle(title, fontsize=fs)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    write_bytes_atomic(buf.getvalue(), out)
    return Path(out)


def _legend(fig, fontsize: float) -> None:
    """The colour key under both panels."""
    # matplotlib (about 0.3 s) loads only when a picture is drawn
    from matplotlib.patches import Patch

    fig.legend(
        handles=[
            Patch(color=pair_colours(3)[1], label="matched (same colour on both)"),
            Patch(color=hex_to_rgb(UNMATCHED_UPDATED), label="unmatched updated"),
            Patch(color=hex_to_rgb(UNMATCHED_ORIGINAL), label="unmatched original"),
        ],
        loc="lower center",
        ncol=3,
        frameon=False,
        fontsize=fontsize,
    )
