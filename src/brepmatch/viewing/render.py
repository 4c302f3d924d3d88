"""Static pictures of a matched pair (headless: matplotlib's Agg backend, no display, no GPU),
in the viewer's colours: both parts side by side in one frame, flat-shaded faces, dark edges."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from brepmatch.errors import BadInputError
from brepmatch.kernel.mesh import tessellate
from brepmatch.matching.result import Matches, write_bytes_atomic
from brepmatch.viewing.colours import UNMATCHED_ORIGINAL, UNMATCHED_UPDATED, hex_to_rgb, pair_colours
from brepmatch.viewing.views import VIEWS

#: camera (elevation, azimuth) in degrees, Z up


def face_colours(matches: Matches, n_original: int, n_updated: int) -> tuple[np.ndarray, np.ndarray]:
    """(n, 3) RGB per face of each part: pair colours for matched faces, warning colours for the rest."""
    co = np.tile(hex_to_rgb(UNMATCHED_ORIGINAL), (n_original, 1))
    cu = np.tile(hex_to_rgb(UNMATCHED_UPDATED), (n_updated, 1))
    pal = pair_colours(len(matches.faces))
    for row, m in enumerate(matches.faces):
        co[m.original] = pal[row]
        cu[m.updated] = pal[row]
    return co, cu


def _draw(ax, mesh, colours: np.ndarray, elev: float, azim: float, lo, hi, title: str, fontsize: float) -> None:
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    tri = mesh.positions[mesh.triangles]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    e, a = np.radians(elev), np.radians(azim)
    eye = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    light = eye + np.array([0.3, -0.2, 0.6])
    light /= np.linalg.norm(light)
    front = n @ eye > -1e-6  # outward winding: back faces of a closed solid are hidden anyway
    shade = 0.45 + 0.55 * np.abs(n[front] @ light)
    fc = np.clip(colours[mesh.triangle_face[front]] * shade[:, None], 0, 1)
    ax.add_collection3d(Poly3DCollection(tri[front], facecolors=fc, edgecolors=fc, linewidths=0.3))
    segs = []
    off = mesh.edge_offsets
    for k in range(len(off) - 1):
        pts = mesh.edge_points[off[k] : off[k + 1]]
        if len(pts) > 1:
            segs.append(pts)
    if segs:
        ax.add_collection3d(Line3DCollection(segs, colors=(0.1, 0.1, 0.12, 0.9), linewidths=0.5))
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(np.maximum(hi - lo, 1e-9), zoom=1.35)
    ax.set_proj_type("ortho")
    ax.view_init(elev=elev, azim=azim)
    ax.set_axis_off()
    ax.set_title(title, fontsize=fontsize, y=0.98)


def render(
    original,
    updated,
    matches: Matches,
    out: str | Path,
    view: str = "iso",
    size: tuple[int, int] = (1400, 700),
    title: str | None = None,
) -> Path:
    """Write a PNG of both parts (original left, updated right) coloured by ``matches``."""
    if view not in VIEWS:
        raise BadInputError(f"unknown view {view!r} (one of {', '.join(VIEWS)})")
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    mo = tessellate(original.shape, original.size(), quality=0.5)
    mu = tessellate(updated.shape, updated.size(), quality=0.5)
    co, cu = face_colours(matches, original.counts()["faces"], updated.counts()["faces"])
    bo, bu = original.features.bbox(), updated.features.bbox()
    lo, hi = np.minimum(bo[:3], bu[:3]), np.maximum(bo[3:], bu[3:])
    elev, azim = VIEWS[view]
    dpi = 100
    fs = float(np.clip(size[0] / 130.0, 6.0, 11.0))  # font size that fits the picture
    fig = plt.figure(figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi)
    nf = len(matches.faces)
    for k, (mesh, col, name, total) in enumerate(
        ((mo, co, "original", original.counts()["faces"]), (mu, cu, "updated", updated.counts()["faces"]))
    ):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        _draw(ax, mesh, col, elev, azim, lo, hi, f"{name}: {nf} of {total} faces matched", fs)
    fig.legend(
        handles=[
            Patch(color=pair_colours(3)[1], label="matched (same colour on both)"),
            Patch(color=hex_to_rgb(UNMATCHED_UPDATED), label="unmatched updated"),
            Patch(color=hex_to_rgb(UNMATCHED_ORIGINAL), label="unmatched original"),
        ],
        loc="lower center",
        ncol=3,
        frameon=False,
        fontsize=fs,
    )
    if title and size[1] >= 400:
        fig.suptitle(title, fontsize=fs)
    fig.subplots_adjust(left=0, right=1, top=0.9, bottom=0.08, wspace=0)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    write_bytes_atomic(buf.getvalue(), out)
    return Path(out)
