"""The pair normalisation: one common frame for both parts of a pair.

The frame centres the union of the two parts' bounding boxes at the origin and scales its
largest side to 1 (so both parts fit in [-0.5, 0.5]^3). Results are always reported in the
files' own units; the frame is kept so any normalised value can be mapped back.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from brepmatch.features import layout


@dataclass(frozen=True)
class Frame:
    """x_normalised = (x - centre) / scale; lengths / scale; areas / scale²; moments / scale⁴."""

    centre: np.ndarray  # (3,) mm
    scale: float  # mm

    @classmethod
    def of_boxes(cls, *boxes: np.ndarray) -> Frame:
        """The frame of the union of boxes (6,) [xmin, ymin, zmin, xmax, ymax, zmax]."""
        b = np.asarray(boxes, dtype=float).reshape(-1, 6)
        lo, hi = b[:, :3].min(axis=0), b[:, 3:].max(axis=0)
        size = float(np.max(hi - lo))
        return cls(centre=(lo + hi) / 2.0, scale=size if size > 0 else 1.0)

    def points(self, x: np.ndarray) -> np.ndarray:
        """Map points (…, 3) into the frame."""
        return (np.asarray(x) - self.centre) / self.scale

    def points_back(self, x: np.ndarray) -> np.ndarray:
        """Map points (…, 3) from the frame back to the files' units."""
        return np.asarray(x) * self.scale + self.centre

    def matrix(self, m: np.ndarray, lay: layout.Layout) -> np.ndarray:
        """Normalise a feature matrix laid out by ``lay`` (positions in groups of 3)."""
        out = np.array(m, dtype=float, copy=True)
        pos = lay.unit_mask("position")
        if pos:
            for trio in np.asarray(pos).reshape(-1, 3):
                out[:, trio] = (out[:, trio] - self.centre) / self.scale
        for unit, power in (("length", 1), ("area", 2), ("moment", 4)):
            cols = lay.unit_mask(unit)
            if cols:
                out[:, cols] /= self.scale**power
        return out

    def grid(self, g: np.ndarray) -> np.ndarray:
        """Normalise a UV grid or edge samples: first 3 channels are points."""
        out = np.array(g, dtype=np.float32, copy=True)
        out[..., :3] = (out[..., :3] - self.centre) / self.scale
        return out
