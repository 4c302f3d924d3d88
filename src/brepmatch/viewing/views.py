"""The named camera directions of ``render``: (elevation, azimuth) in degrees. No imports, so
the command line can offer them without loading numpy or the kernel."""

VIEWS: dict[str, tuple[int, int]] = {
    "iso": (28, -58),
    "front": (0, -90),
    "back": (0, 90),
    "left": (0, 180),
    "right": (0, 0),
    "top": (90, -90),
    "bottom": (-90, -90),
}

#: ``--view auto`` (the default) picks, among these oblique views (the eight isometric
#: octants: axis-aligned views flatten a part), the one that shows most of what changed
AUTO_CANDIDATES: tuple[tuple[int, int], ...] = tuple(
    (elev, azim) for elev in (28, -28) for azim in (-58, 32, 122, -148)
)
