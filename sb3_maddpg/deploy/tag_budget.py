"""How many pixels a robot's tag covers at the arena's edge: the check that a lab can be tracked at all.

The detector needs a tag of at least :data:`MIN_TAG_PIXELS` pixels across (``docs/hardware-tracking.md``
measures it on synthetic frames). :func:`tag_pixels_at_edge` computes the smallest size a tag takes on
the arena's boundary circle, either exactly from a floor calibration (its intrinsics, distortion and
camera pose) or, before the camera is calibrated, from a nominal camera looking straight down at the
arena's centre (:class:`NominalCamera`, the fleet YAML's ``camera.model``). It also checks that the whole
arena is in view.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sb3_maddpg.deploy.camera_model import project_points, tag_corners_world

#: Smallest tag, in pixels across its black square, that the detector finds reliably.
MIN_TAG_PIXELS = 22.0
#: Points on the arena's edge where the tag size is evaluated with a calibration.
EDGE_SAMPLES = 72


@dataclass(frozen=True)
class NominalCamera:
    """A camera looking straight down at the arena's centre, before any calibration.

    :param resolution: image width and height, pixels (the resolution the camera will stream).
    :param horizontal_fov: horizontal field of view, degrees (from the camera's data sheet).
    :param height: height of the lens above the floor, metres.
    """

    resolution: tuple[int, int]
    horizontal_fov: float
    height: float

    @property
    def focal_px(self) -> float:
        """Focal length in pixels of an ideal pinhole with this field of view."""
        return 0.5 * self.resolution[0] / math.tan(math.radians(self.horizontal_fov) / 2.0)


@dataclass(frozen=True)
class TagBudget:
    """The smallest tag size over the arena's edge, and whether the arena is in view.

    :param min_pixels: smallest edge of a tag's black square on the arena's edge, pixels.
    :param in_view: the whole arena (at the tags' height) is inside the image.
    :param basis: ``"calibration"`` or ``"camera.model"``: what the figure was computed from.
    """

    min_pixels: float
    in_view: bool
    basis: str

    def problems(self, tag_size: float, minimum: float = MIN_TAG_PIXELS) -> list[str]:
        """What makes the arena untrackable, one sentence each; empty when it can be tracked.

        :param tag_size: edge of the tags' black square, metres (for the message).
        :param minimum: the smallest acceptable tag size, pixels.
        """
        out = []
        if self.min_pixels < minimum:
            out.append(
                f"tags of {tag_size * 1000:.0f} mm are {self.min_pixels:.1f} px at the arena's edge (from "
                f"{self.basis}); the detector needs >= {minimum:g} px: use larger tags, a smaller arena, a "
                "higher resolution or a lower camera (table in docs/hardware.md)"
            )
        if not self.in_view:
            out.append(f"the arena is not entirely in the camera's view (from {self.basis})")
        return out


def nominal_tag_pixels(
    camera: NominalCamera, arena_radius: float, tag_size: float, tag_height: float, robot_radius: float = 0.05
) -> TagBudget:
    """Tag size and view check for a camera looking straight down at the arena's centre.

    A face-up tag at depth ``d`` below an ideal downward camera covers ``f * tag_size / d`` pixels
    anywhere in the image, so the edge is no worse than the centre; the arena plus ``robot_radius`` must
    fit inside the image's shorter half-extent at the tags' height.

    :param camera: the nominal camera.
    :param arena_radius: arena radius, metres.
    :param tag_size: edge of the tags' black square, metres.
    :param tag_height: height of the tags above the floor, metres.
    :param robot_radius: how far a robot sticks out past its tag's centre, metres.
    """
    depth = camera.height - tag_height
    if depth <= 0:
        return TagBudget(0.0, False, "camera.model")
    half_view = 0.5 * min(camera.resolution) / camera.focal_px * depth
    return TagBudget(camera.focal_px * tag_size / depth, arena_radius + robot_radius <= half_view, "camera.model")


def calibrated_tag_pixels(
    calibration: object, arena_centre: tuple[float, float], arena_radius: float, tag_size: float, tag_height: float
) -> TagBudget:
    """Tag size and view check from a floor calibration: every tag orientation on the arena's edge.

    The four corners of a tag centred on each of :data:`EDGE_SAMPLES` points of the boundary circle, at
    0 and 45 degrees, are projected through the calibrated camera (distortion included); the smallest edge
    of any projected tag is the figure. Needs OpenCV (the ``[camera]`` extra).

    :param calibration: a :class:`~sb3_maddpg.deploy.calibration.FloorCalibration`.
    :param arena_centre: arena centre in the calibration's frame, metres.
    :param arena_radius: arena radius, metres.
    :param tag_size: edge of the tags' black square, metres.
    :param tag_height: height of the tags above the floor, metres.
    """
    intrinsics, extrinsics = calibration.intrinsics, calibration.extrinsics  # type: ignore[attr-defined]
    width, height = intrinsics.image_size
    smallest, in_view = math.inf, True
    for angle in np.linspace(0.0, 2.0 * math.pi, EDGE_SAMPLES, endpoint=False):
        x = arena_centre[0] + arena_radius * math.cos(angle)
        y = arena_centre[1] + arena_radius * math.sin(angle)
        for yaw in (0.0, math.pi / 4):
            try:
                pixels = project_points(tag_corners_world(x, y, yaw, tag_size, tag_height), intrinsics, extrinsics)
            except ValueError:  # behind the camera
                return TagBudget(0.0, False, "calibration")
            edges = np.linalg.norm(np.roll(pixels, -1, axis=0) - pixels, axis=1)
            smallest = min(smallest, float(edges.min()))
            inside = np.all((pixels >= 0) & (pixels <= np.array([width - 1, height - 1])))
            in_view = in_view and bool(inside)
    return TagBudget(smallest, in_view, "calibration")
