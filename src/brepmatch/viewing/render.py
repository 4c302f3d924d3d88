"""Static pictures of a matched pair (headless: numpy's z-buffer and matplotlib's Agg backend,
no display, no GPU): both parts side by side at one scale in the original's frame, faces
coloured by change (:mod:`~brepmatch.viewing.picture`), numbered insets with zoom boxes and
leaders for the changes too small to see whole, a legend with counts."""

from __future__ import annotations

import io
from dataclasses import replace
from math import ceil
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from brepmatch.errors import BadInputError
from brepmatch.matching.result import Matches, write_bytes_atomic
from brepmatch.reporting.changes import Difference, difference
from brepmatch.viewing import picture, raster
from brepmatch.viewing.colours import CLASS_COLOURS, UNMATCHED_ORIGINAL, UNMATCHED_UPDATED, hex_to_rgb, pair_colours
from brepmatch.viewing.views import VIEWS

if TYPE_CHECKING:
    from brepmatch.loading.part import Part

#: insets per row under each panel
PER_ROW = 3
#: pixels under an inset for its number
INSET_LABEL = 22
TOP, BOTTOM = 0.9, 0.08
#: a zoom box wider than this share of the panel marks nothing: left out, with its leader
ZOOM_BOX_SHARE = 0.6  # the panels' band in the main picture's height


def default_title(original: Part, updated: Part) -> str:
    """``original: a.step | updated: b.step``: the panels' order, left to right."""
    return f"original: {Path(original.path).name} | updated: {Path(updated.path).name}"


def picture_png(
    original: Part,
    updated: Part,
    matches: Matches,
    view: str = "auto",
    size: tuple[int, int] = (1400, 700),
    title: str | None = None,
    scheme: picture.Scheme = "changes",
    diff: Difference | None = None,
    most_insets: int = picture.MAX_INSETS,
) -> tuple[bytes, picture.Drawing]:
    """The PNG bytes of a pair's picture and the drawing it shows (see :func:`render`); the
    drawing holds up to ``most_insets`` insets per side, the picture the first
    :data:`~brepmatch.viewing.picture.MAX_INSETS` of them."""
    if view not in VIEWS and view != "auto":
        raise BadInputError(f"unknown view {view!r} (auto, or one of {', '.join(VIEWS)})")
    diff = diff or difference(original, updated, matches)
    w, h = size
    panel = (w // 2, max(50, int(h * (TOP - BOTTOM))))
    chosen = None if view == "auto" else VIEWS[view]
    drawing = picture.draw(original, updated, matches, diff, panel, chosen, scheme, 2 if w >= 1200 else 1, most_insets)
    png = _figure(drawing, diff, (original, updated), matches, size, title or default_title(original, updated), scheme)
    return png, drawing


def _figure(
    drawing: picture.Drawing,
    diff: Difference,
    parts: tuple[Part, Part],
    matches: Matches,
    size: tuple[int, int],
    title: str,
    scheme: picture.Scheme,
) -> bytes:
    """The PNG: both panels with their titles, the first insets of each side under its panel
    (zoom boxes and leaders), the legend, the title, and a word on what is still not seen."""
    # matplotlib (about 0.3 s) loads only when a picture is drawn
    import matplotlib

    matplotlib.use("Agg")
    # matplotlib (about 0.3 s) loads only when a picture is drawn
    import matplotlib.pyplot as plt

    w, h = size
    shown = [i for s in picture.SIDES for i in [j for j in drawing.insets if j.side == s][: picture.MAX_INSETS]]
    rows = [ceil(sum(i.side == s for i in shown) / PER_ROW) for s in picture.SIDES]
    strip = max(rows) * (picture.INSET_SIZE[1] + INSET_LABEL)
    total = h + strip
    fs = float(np.clip(w / 130.0, 6.0, 11.0))  # font size that fits the picture
    fig = plt.figure(figsize=(w / 100, total / 100), dpi=100)
    mains = []
    for k, (side, part) in enumerate(zip(picture.SIDES, parts)):
        ax = fig.add_axes((k / 2, (strip + BOTTOM * h) / total, 0.5, (TOP - BOTTOM) * h / total))
        ax.imshow(drawing.images[k], interpolation="nearest")
        ax.set_axis_off()
        ax.set_title(_panel_title(diff, side, part, matches), fontsize=fs, y=0.98)
        mains.append(ax)
    _insets(fig, drawing, shown, mains, (w, h, total), fs)
    _legend(fig, diff, scheme, fs, (strip + 0.005 * h) / total)
    if h >= 400:
        fig.suptitle(title, fontsize=fs * 1.1)
    here = replace(drawing, insets=shown)
    hidden = sum(len(here.hidden(s)) for s in picture.SIDES)
    if hidden:
        words = f"{hidden} changed faces too small to see here\n('brepmatch report' shows each)"
        fig.text(0.01, 1 - 0.05 * h / total, words, ha="left", va="top", fontsize=fs * 0.9, color="#7a1f1f")
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return buf.getvalue()


def render(
    original: Part,
    updated: Part,
    matches: Matches,
    out: str | Path,
    view: str = "auto",
    size: tuple[int, int] = (1400, 700),
    title: str | None = None,
    scheme: picture.Scheme = "changes",
) -> Path:
    """Write a PNG of both parts (original left, updated right, in the original's frame),
    coloured by change (``scheme="pairs"``: matched pairs in one colour each), drawn by a
    z-buffer (hidden faces and edges hidden), framed whole with a margin. ``view``: a name of
    :data:`~brepmatch.viewing.views.VIEWS`, or ``auto``: the view that shows most of the
    changed faces. ``size``: the main picture (w, h pixels); insets add rows below it.
    ``title``: above both panels (default :func:`default_title`)."""
    data, _ = picture_png(original, updated, matches, view, size, title, scheme)
    write_bytes_atomic(data, out)
    return Path(out)


def _panel_title(diff: Difference, side: str, part: Part, matches: Matches) -> str:
    counts = diff.counts("faces")
    n = part.counts()["faces"]
    if side == "original":
        what = f"{counts['removed']} removed, {counts['modified']} modified, {counts['moved']} moved"
        return f"original: {n} faces, {what}"
    moved = (matches.alignment is not None and matches.alignment.applied) or any(
        r.transform is not None and not np.allclose(r.transform, np.eye(4)) for r in matches.bodies
    )
    frame = " (drawn in the original's frame)" if moved else ""
    return f"updated: {n} faces, {counts['added']} added{frame}"


def _insets(fig, drawing: picture.Drawing, shown: list, mains: list, dims: tuple[int, int, int], fs: float) -> None:
    """Each inset in the rows under its panel, its zoom box on the panel and a leader between."""
    # matplotlib (about 0.3 s) loads only when a picture is drawn
    from matplotlib.patches import ConnectionPatch, Rectangle

    w, h, total = dims
    iw, ih = picture.INSET_SIZE
    for k, side in enumerate(picture.SIDES):
        mine = [i for i in shown if i.side == side]
        for n, inset in enumerate(mine):
            row, col = divmod(n, PER_ROW)
            x0 = k * w / 2 + (col + 0.5) * (w / 2) / PER_ROW - iw / 2
            y0 = total - h - (row + 1) * (ih + INSET_LABEL) + INSET_LABEL
            ax = fig.add_axes((x0 / w, y0 / total, iw / w, ih / total))
            ax.imshow(inset.image, interpolation="nearest")
            ax.set_xticks([])
            ax.set_yticks([])
            for spine in ax.spines.values():
                spine.set_color("#555a60")
            ax.set_xlabel(str(inset.number), fontsize=fs, labelpad=2)
            corners = np.array(
                [[inset.box[i, 0], inset.box[j, 1], inset.box[m, 2]] for i in (0, 1) for j in (0, 1) for m in (0, 1)]
            )
            xy = raster.project(drawing.camera, corners)[:, :2]
            lo, hi = xy.min(axis=0), xy.max(axis=0)
            if (hi - lo).max() > ZOOM_BOX_SHARE * min(drawing.camera.size):
                continue  # a section of most of the part (a face seen from behind): no zoom box
            mains[k].add_patch(Rectangle(tuple(lo), *(hi - lo), fill=False, edgecolor="#222", linewidth=0.8))
            mains[k].text(hi[0] + 2, lo[1], str(inset.number), fontsize=fs * 0.8, color="#222", va="top")
            fig.add_artist(
                ConnectionPatch(
                    ((lo[0] + hi[0]) / 2, hi[1]),
                    (0.5, 1.0),
                    coordsA=mains[k].transData,
                    coordsB=ax.transAxes,
                    color="#888",
                    linewidth=0.6,
                )
            )


def _legend(fig, diff: Difference, scheme: picture.Scheme, fontsize: float, bottom: float) -> None:
    """The colour key under both panels, with the face counts of each class."""
    # matplotlib (about 0.3 s) loads only when a picture is drawn
    from matplotlib.patches import Patch

    if scheme == "pairs":
        handles = [
            Patch(color=pair_colours(3)[1], label="matched (same colour on both)"),
            Patch(color=hex_to_rgb(UNMATCHED_UPDATED), label="unmatched updated"),
            Patch(color=hex_to_rgb(UNMATCHED_ORIGINAL), label="unmatched original"),
        ]
    else:
        counts = diff.counts("faces")
        handles = [
            Patch(color=hex_to_rgb(CLASS_COLOURS[c]), label=f"{c} ({counts[c]})")
            for c in ("unchanged", "modified", "moved", "added", "removed")
        ]
    fig.legend(
        handles=handles,
        loc="lower center",
        ncol=len(handles),
        frameon=False,
        fontsize=fontsize,
        bbox_to_anchor=(0.5, bottom),
    )
