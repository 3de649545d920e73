"""The official tag36h11 images, for printing robot and floor tags (and for synthetic test frames).

They come from OpenCV's built-in ``DICT_APRILTAG_36h11`` (no download), ROTATED 180 degrees: OpenCV's
marker image is the official tag36h11 layout turned upside down (ids decode the same, but a heading read
from an unrotated image would be off by pi).
"""

from __future__ import annotations

import numpy as np

from sb3_maddpg.deploy._camera_deps import import_aruco

#: Cells across a tag36h11 black square (6 data cells + a black border cell on each side).
TAG36H11_CELLS = 8
#: Number of ids in tag36h11.
TAG36H11_IDS = 587


def official_tag36h11_image(tag_id: int, cell_px: int = 10, white_border_cells: int = 1) -> np.ndarray:
    """The official tag36h11 image of ``tag_id`` (first row = top of the printed tag), grey ``uint8``.

    :param tag_id: tag id, ``0 <= tag_id < 587``.
    :param cell_px: pixels per tag cell.
    :param white_border_cells: width, in cells, of the white border around the black square.
    :return: a square image of ``(8 + 2 * white_border_cells) * cell_px`` pixels.
    """
    if not (isinstance(tag_id, int | np.integer) and 0 <= tag_id < TAG36H11_IDS):
        raise ValueError(f"tag_id must be an integer in [0, {TAG36H11_IDS}) for tag36h11, got {tag_id!r}")
    if cell_px < 1 or white_border_cells < 1:
        raise ValueError(f"cell_px and white_border_cells must be >= 1, got {cell_px!r} and {white_border_cells!r}")
    aruco = import_aruco()
    dictionary = aruco.getPredefinedDictionary(aruco.DICT_APRILTAG_36h11)
    marker = aruco.generateImageMarker(dictionary, int(tag_id), TAG36H11_CELLS * cell_px, borderBits=1)
    official = np.ascontiguousarray(np.rot90(marker, 2))  # OpenCV's layout is the official one upside down
    pad = white_border_cells * cell_px
    return np.pad(official, pad, mode="constant", constant_values=255)
