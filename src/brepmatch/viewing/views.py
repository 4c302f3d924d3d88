"""The named camera directions of ``render``: (elevation, azimuth) in degrees. No imports, so
the command line can offer them without loading matplotlib."""

VIEWS: dict[str, tuple[int, int]] = {
    "iso": (28, -58),
    "front": (0, -90),
    "back": (0, 90),
    "left": (0, 180),
    "right": (0, 0),
    "top": (90, -90),
    "bottom": (-90, -90),
}
