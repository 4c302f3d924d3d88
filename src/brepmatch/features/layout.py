"""Column layouts of the feature matrices: which columns hold what, and in which units.

Each entity type has one float64 matrix (rows = entities in index order). A column's ``unit``
says how it changes under the pair normalisation (:mod:`brepmatch.features.frame`):
positions shift and scale, lengths scale, areas scale squared, second moments to the fourth
power, the rest (one-hots, directions, angles, flags, counts) stay as they are.
"""

from __future__ import annotations

from dataclasses import dataclass

UNITS = ("onehot", "direction", "position", "length", "area", "moment", "angle", "flag", "count")


@dataclass(frozen=True)
class Column:
    name: str
    width: int
    unit: str
    doc: str


class Layout:
    """An ordered set of named column groups."""

    def __init__(self, name: str, columns: list[Column]) -> None:
        self.name = name
        self.columns = columns
        self._slices: dict[str, slice] = {}
        at = 0
        for c in columns:
            assert c.unit in UNITS, c.unit
            self._slices[c.name] = slice(at, at + c.width)
            at += c.width
        self.width = at

    def __getitem__(self, name: str) -> slice:
        return self._slices[name]

    def unit_mask(self, unit: str) -> list[int]:
        """Column numbers of every column of ``unit``."""
        return [i for c in self.columns if c.unit == unit for i in range(self[c.name].start, self[c.name].stop)]

    def markdown(self) -> str:
        """The layout as a Markdown table (used in the README)."""
        rows = ["| columns | name | unit | meaning |", "| --- | --- | --- | --- |"]
        for c in self.columns:
            s = self[c.name]
            span = f"{s.start}" if c.width == 1 else f"{s.start}–{s.stop - 1}"
            rows.append(f"| {span} | `{c.name}` | {c.unit} | {c.doc} |")
        return "\n".join(rows)


FACE = Layout(
    "face",
    [
        Column(
            "surface",
            11,
            "onehot",
            "surface type, SPEC order: plane, cylinder, cone, sphere, torus, bspline, bezier, revolution, "
            "extrusion, offset, other",
        ),
        Column(
            "axis",
            3,
            "direction",
            "plane normal or axis of revolution, sign-normalised (first non-zero component positive)",
        ),
        Column(
            "origin",
            3,
            "position",
            "canonical point: plane foot of the frame centre, cylinder axis point nearest it, cone apex, "
            "sphere/torus centre",
        ),
        Column("radius", 2, "length", "radius (cylinder, sphere, torus major) and torus minor radius"),
        Column("angle", 1, "angle", "cone semi-angle, radians"),
        Column("reversed", 1, "flag", "face orientation is REVERSED (material normal opposite the surface's)"),
        Column("area", 1, "area", "area, mm²"),
        Column("perimeter", 1, "length", "total length of the boundary (seam edges count twice)"),
        Column("bbox", 6, "position", "xmin, ymin, zmin, xmax, ymax, zmax"),
        Column("centroid", 3, "position", "area-weighted centre"),
        Column("inertia", 6, "moment", "inertia tensor about the centroid: Ixx, Iyy, Izz, Ixy, Ixz, Iyz, mm⁴"),
        Column("loops", 1, "count", "number of loops"),
        Column("coedges", 1, "count", "number of coedges"),
    ],
)

EDGE = Layout(
    "edge",
    [
        Column(
            "curve",
            9,
            "onehot",
            "curve type, SPEC order: line, circle, ellipse, hyperbola, parabola, bspline, bezier, offset, other",
        ),
        Column("axis", 3, "direction", "line direction or conic plane normal, sign-normalised"),
        Column("origin", 3, "position", "canonical point: line point nearest the frame centre, conic centre"),
        Column("radius", 2, "length", "circle radius, ellipse major and minor radii"),
        Column("length", 1, "length", "arc length, mm"),
        Column("start", 3, "position", "point at the first parameter"),
        Column("end", 3, "position", "point at the last parameter"),
        Column("mid", 3, "position", "point halfway by arc length"),
        Column("start_tangent", 3, "direction", "unit tangent at the start, curve direction"),
        Column("end_tangent", 3, "direction", "unit tangent at the end, curve direction"),
        Column("bbox", 6, "position", "xmin, ymin, zmin, xmax, ymax, zmax"),
        Column("centroid", 3, "position", "length-weighted centre"),
        Column("convexity", 3, "onehot", "convex, concave, smooth (all 0: undefined)"),
        Column("degenerate", 1, "flag", "degenerate edge (a pole: no 3-d curve)"),
        Column("seam", 1, "flag", "seam edge (used twice by one face)"),
        Column("closed", 1, "flag", "start and end vertex are the same"),
    ],
)

LOOP = Layout(
    "loop",
    [
        Column("outer", 1, "flag", "outer loop of its face"),
        Column("length", 1, "length", "total length of its coedges' edges"),
        Column("bbox", 6, "position", "union of its edges' boxes"),
        Column("centroid", 3, "position", "length-weighted centre of its edges"),
        Column("coedges", 1, "count", "number of coedges"),
    ],
)

VERTEX = Layout(
    "vertex",
    [
        Column("point", 3, "position", "position"),
        Column("degree", 1, "count", "number of edge ends at the vertex"),
    ],
)

LAYOUTS = {"face": FACE, "edge": EDGE, "loop": LOOP, "vertex": VERTEX}
