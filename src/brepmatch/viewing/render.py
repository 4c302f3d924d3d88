"""Static pictures of a matched pair (headless: numpy's z-buffer, composed and written with
Pillow; no display, no GPU): both parts side by side at one scale in the original's frame, faces
coloured by change (:mod:`~brepmatch.viewing.picture`), numbered insets with zoom boxes and
leaders for the changes too small to see whole, a legend with counts."""

from __future__ import annotations

import io
from dataclasses import replace
from functools import lru_cache
from math import ceil
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from brepmatch.errors import BadInputError
from brepmatch.matching.result import Matches, write_bytes_atomic
from brepmatch.reporting.changes import Difference, difference
from brepmatch.viewing import picture, raster
from brepmatch.viewing.colours import CLASS_COLOURS, UNMATCHED_ORIGINAL, UNMATCHED_UPDATED, hex_to_rgb, pair_colours
from brepmatch.viewing.views import VIEWS

if TYPE_CHECKING:
    from brepmatch.loading.part import Part

INK, FRAME, LEADER, WARN = (34, 34, 34), (85, 90, 96), (140, 140, 140), (122, 31, 31)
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
    """The PNG: the title, both panels with their titles, the legend, the first insets of each
    side under its panel (zoom boxes and leaders), and a word on what is still not seen."""
    w, h = size
    shown = [i for s in picture.SIDES for i in [j for j in drawing.insets if j.side == s][: picture.MAX_INSETS]]
    rows = [ceil(sum(i.side == s for i in shown) / PER_ROW) for s in picture.SIDES]
    total = h + max(rows) * (picture.INSET_SIZE[1] + INSET_LABEL)
    px = float(np.clip(w / 130.0, 6.0, 11.0)) * 100 / 72  # the text size that fits the picture, pixels
    canvas = Image.new("RGB", (w, total), "white")
    pen = ImageDraw.Draw(canvas)
    top = int((1 - TOP) * h)
    for k, (side, part) in enumerate(zip(picture.SIDES, parts)):
        canvas.paste(_image(drawing.images[k]), (k * (w // 2), top))
        pen.text(
            (k * (w // 2) + w // 4, top - 2),
            _panel_title(diff, side, part, matches),
            fill=INK,
            font=_font(px),
            anchor="md",
        )
    if h >= 400:
        pen.text((w // 2, int(0.012 * h)), title, fill=INK, font=_font(px * 1.1), anchor="ma")
    _legend(pen, diff, scheme, _font(px), (w // 2, h - int(0.02 * h)))
    _insets(canvas, pen, drawing, shown, (w, h, top), _font(px))
    here = replace(drawing, insets=shown)
    hidden = sum(len(here.hidden(s)) for s in picture.SIDES)
    if hidden:
        words = f"{hidden} changed faces too small to see here\n('brepmatch report' shows each)"
        pen.multiline_text((6, h - int(0.005 * h)), words, fill=WARN, font=_font(px * 0.8), anchor="ld")
    buf = io.BytesIO()
    canvas.save(buf, format="PNG", compress_level=3)
    return buf.getvalue()


def _image(rgb: np.ndarray) -> Image.Image:
    return Image.fromarray((np.clip(rgb, 0, 1) * 255 + 0.5).astype(np.uint8), "RGB")


def png_bytes(rgb: np.ndarray) -> bytes:
    """A picture ((h, w, 3) RGB in [0, 1]) as PNG bytes."""
    buf = io.BytesIO()
    _image(rgb).save(buf, format="PNG", compress_level=3)
    return buf.getvalue()


@lru_cache(maxsize=8)
def _font(px: float) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    """Pillow's own scalable font at ``px`` pixels (no font files to find)."""
    return ImageFont.load_default(max(6, round(px)))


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


def _insets(
    canvas: Image.Image,
    pen: ImageDraw.ImageDraw,
    drawing: picture.Drawing,
    shown: list[Any],
    dims: tuple[int, int, int],
    font: Any,
) -> None:
    """Each inset in the rows under its panel, its zoom box on the panel and a leader between."""
    w, h, top = dims
    iw, ih = picture.INSET_SIZE
    for k, side in enumerate(picture.SIDES):
        mine = [i for i in shown if i.side == side]
        for n, inset in enumerate(mine):
            row, col = divmod(n, PER_ROW)
            x0 = int(k * w / 2 + (col + 0.5) * (w / 2) / PER_ROW - iw / 2)
            y0 = h + row * (ih + INSET_LABEL)
            canvas.paste(_image(inset.image), (x0, y0))
            pen.rectangle((x0 - 1, y0 - 1, x0 + iw, y0 + ih), outline=FRAME)
            pen.text((x0 + iw // 2, y0 + ih + 2), str(inset.number), fill=INK, font=font, anchor="ma")
            corners = np.array(
                [[inset.box[i, 0], inset.box[j, 1], inset.box[m, 2]] for i in (0, 1) for j in (0, 1) for m in (0, 1)]
            )
            xy = raster.project(drawing.camera, corners)[:, :2]
            lo, hi = xy.min(axis=0), xy.max(axis=0)
            if (hi - lo).max() > ZOOM_BOX_SHARE * min(drawing.camera.size):
                continue  # a section of most of the part (a face seen from behind): no zoom box
            ox = k * (w // 2)
            box = (ox + lo[0], top + lo[1], ox + hi[0], top + hi[1])
            pen.line((ox + (lo[0] + hi[0]) / 2, top + hi[1], x0 + iw / 2, y0 - 1), fill=LEADER, width=1)
            pen.rectangle(box, outline=INK, width=1)
            pen.text((box[2] + 2, box[1]), str(inset.number), fill=INK, font=font)


def _legend(pen: ImageDraw.ImageDraw, diff: Difference, scheme: picture.Scheme, font: Any, at: tuple[int, int]) -> None:
    """The colour key under both panels, with the face counts of each class, centred at ``at``."""
    if scheme == "pairs":
        keys = [
            (tuple(pair_colours(3)[1]), "matched (same colour on both)"),
            (hex_to_rgb(UNMATCHED_UPDATED), "unmatched updated"),
            (hex_to_rgb(UNMATCHED_ORIGINAL), "unmatched original"),
        ]
    else:
        counts = diff.counts("faces")
        keys = [
            (hex_to_rgb(CLASS_COLOURS[c]), f"{c} ({counts[c]})")
            for c in ("unchanged", "modified", "moved", "added", "removed")
        ]
    size = font.size if hasattr(font, "size") else 12
    gap, chip = size * 1.6, size * 1.4
    widths = [chip + 6 + pen.textlength(label, font=font) for _, label in keys]
    x = at[0] - (sum(widths) + gap * (len(keys) - 1)) / 2
    for (rgb, label), width in zip(keys, widths):
        fill = tuple(int(round(c * 255)) for c in rgb)
        pen.rectangle((x, at[1] - size * 0.8, x + chip, at[1] + size * 0.1), fill=fill)
        pen.text((x + chip + 6, at[1]), label, fill=INK, font=font, anchor="ls")
        x += width + gap
