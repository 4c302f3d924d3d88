"""The one colour scheme of the viewer and the renders.

Matched pairs get the same colour on both parts, drawn from greens, blues and purples (hues
kept away from the two warning colours); unmatched updated entities are red, unmatched
original entities amber.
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


def pair_colours(n: int) -> np.ndarray:
    """(n, 3) RGB in [0, 1] for n matched pairs, neighbours in index order well apart in hue."""
    k = np.arange(n)
    hue = (100.0 + (k * 137.508) % 190.0) / 360.0  # 100°–290°: greens, cyans, blues, purples
    light = 0.45 + 0.15 * ((k * 7) % 3) / 2.0
    return np.array([colorsys.hls_to_rgb(h, lit, 0.65) for h, lit in zip(hue, light)]).reshape(-1, 3)


def hex_to_rgb(h: str) -> tuple[float, float, float]:
    h = h.lstrip("#")
    return tuple(int(h[i : i + 2], 16) / 255.0 for i in (0, 2, 4))  # type: ignore[return-value]
