"""The one colour scheme of the viewer and the renders.

By change (the default of ``render`` and the report): unchanged faces light grey, modified
purple, moved blue, added (unmatched updated) red, removed (unmatched original) amber. By pair:
matched pairs get the same colour on both parts, drawn from greens, blues and purples (hues
kept away from the two warning colours), with the same red and amber for the unmatched.
"""

from __future__ import annotations

import colorsys

import numpy as np

UNMATCHED_UPDATED = "#e5322d"
UNMATCHED_ORIGINAL = "#f2a900"
#: what the warning colours are called in text that describes a picture (captions, legends)
SPOKEN = {UNMATCHED_UPDATED: "red", UNMATCHED_ORIGINAL: "amber"}
CLASS_NAMES = {
    "matched": "matched (same colour on both parts)",
    "unmatched_updated": "unmatched updated (new)",
    "unmatched_original": "unmatched original (gone)",
}


#: the change classes' colours (``render``, the report): what changed stands out of a light grey
CLASS_COLOURS = {
    "unchanged": "#d5d8dc",
    "modified": "#8e44ad",
    "moved": "#1f77d0",
    "added": UNMATCHED_UPDATED,
    "removed": UNMATCHED_ORIGINAL,
}
SPOKEN.update(
    {CLASS_COLOURS["unchanged"]: "light grey", CLASS_COLOURS["modified"]: "purple", CLASS_COLOURS["moved"]: "blue"}
)


def pair_colours(n: int) -> np.ndarray:
    """(n, 3) RGB in [0, 1] for n matched pairs, neighbours in index order well apart in hue."""
    k = np.arange(n)
    hue = (100.0 + (k * 137.508) % 190.0) / 360.0  # 100°–290°: greens, cyans, blues, purples
    light = 0.45 + 0.15 * ((k * 7) % 3) / 2.0
    return np.array([colorsys.hls_to_rgb(h, lit, 0.65) for h, lit in zip(hue, light)]).reshape(-1, 3)


def hex_to_rgb(h: str) -> tuple[float, float, float]:
    h = h.lstrip("#")
    return tuple(int(h[i : i + 2], 16) / 255.0 for i in (0, 2, 4))  # type: ignore[return-value]
