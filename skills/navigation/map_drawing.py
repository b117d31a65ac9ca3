"""Drawing and writing the committed occupancy maps (map_server's PGM + YAML).

Why a module: the house map's and the study's small-room generators draw rectangles in world
coordinates and write the same two files; one definition keeps both maps in one format.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

FREE, OCCUPIED, UNKNOWN = 254, 0, 205

_YAML = """image: {image}
resolution: {res}
origin: [{ox}, {oy}, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary
"""


def fill_rect(
    img: np.ndarray,
    rect: tuple[float, float, float, float],
    value: int,
    origin: tuple[float, float],
    resolution: float,
) -> None:
    """Set the cells of ``rect`` = (xmin, xmax, ymin, ymax) in metres (row 0 at the bottom),
    at least one cell wide, to ``value``."""
    xmin, xmax, ymin, ymax = rect
    c0 = int(round((xmin - origin[0]) / resolution))
    c1 = int(round((xmax - origin[0]) / resolution))
    r0 = int(round((ymin - origin[1]) / resolution))
    r1 = int(round((ymax - origin[1]) / resolution))
    img[max(r0, 0) : max(r1, r0 + 1), max(c0, 0) : max(c1, c0 + 1)] = value


def write_map(
    folder: str | Path,
    stem: str,
    image_bottom_up: np.ndarray,
    resolution: float,
    origin: tuple[float, float],
    generator: str,
) -> None:
    """Write ``stem.pgm`` (flipped: PGM row 0 is the top, with a comment naming the
    generator) and ``stem.yaml`` (map_server's fields) into ``folder``."""
    folder = Path(folder)
    img = image_bottom_up[::-1]
    header = f"P5\n# plansys {generator}\n{img.shape[1]} {img.shape[0]}\n255\n".encode()
    (folder / f"{stem}.pgm").write_bytes(header + np.ascontiguousarray(img).tobytes())
    (folder / f"{stem}.yaml").write_text(
        _YAML.format(image=f"{stem}.pgm", res=resolution, ox=origin[0], oy=origin[1])
    )
