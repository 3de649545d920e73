"""Test support, not used by the deploy loop: synthetic overhead camera frames and a replayed capture.

Tags at known poses seen through a pinhole camera, for the tests and the docs to check tracking without
a camera. Tag images are :func:`~sb3_maddpg.deploy.tag_images.official_tag36h11_image`. Each tag is
drawn by a perspective warp of its image onto the projections of its corners at its own height, on a
supersampled canvas that is then box-filtered to the camera's resolution (pixel area integration); blur
and sensor noise are added last.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sb3_maddpg.deploy._camera_deps import import_cv2
from sb3_maddpg.deploy.camera_model import (
    CameraExtrinsics,
    CameraIntrinsics,
    project_points,
    tag_corners_world,
    transform_points_2d,
)
from sb3_maddpg.deploy.tag_images import TAG36H11_CELLS, TAG36H11_IDS, official_tag36h11_image

__all__ = [
    "TAG36H11_CELLS",
    "TAG36H11_IDS",
    "FrameSequence",
    "SyntheticTag",
    "official_tag36h11_image",
    "render_overhead_frame",
    "robot_tag",
]


@dataclass(frozen=True)
class SyntheticTag:
    """A face-up tag in a synthetic scene.

    :param tag_id: tag36h11 id.
    :param x: arena x of the tag's centre, metres.
    :param y: arena y of the tag's centre, metres.
    :param yaw: arena direction of the tag's top edge, radians.
    :param size: edge of the black square, metres.
    :param height: height of the tag's plane above the floor, metres.
    :param white_border_cells: white border around the black square, in tag cells.
    :param backing_size: edge of a dark square drawn under the tag at the same height (a robot's top),
        metres; ``None`` draws none.
    """

    tag_id: int
    x: float
    y: float
    yaw: float
    size: float
    height: float = 0.0
    white_border_cells: int = 1
    backing_size: float | None = None


def robot_tag(
    tag_id: int,
    pose: Sequence[float],
    tag_size: float,
    height: float,
    offset: tuple[float, float] = (0.0, 0.0),
    yaw_offset: float = 0.0,
    backing_size: float | None = None,
) -> SyntheticTag:
    """The :class:`SyntheticTag` on a robot at arena ``pose = (x, y, yaw)``.

    :param tag_id: tag36h11 id.
    :param pose: robot pose ``(x, y, yaw)`` in the arena.
    :param tag_size: edge of the black square, metres.
    :param height: height of the tag above the floor, metres.
    :param offset: tag centre in the robot frame (``x`` forward, ``y`` left), metres.
    :param yaw_offset: direction of the tag's top edge in the robot frame, radians.
    :param backing_size: see :class:`SyntheticTag`.
    """
    pose = np.asarray(pose, dtype=float)
    centre = transform_points_2d(np.asarray(offset, dtype=float).reshape(1, 2), pose)[0]
    return SyntheticTag(
        tag_id,
        float(centre[0]),
        float(centre[1]),
        float(pose[2] + yaw_offset),
        tag_size,
        height,
        backing_size=backing_size,
    )


def _warp_onto(canvas: np.ndarray, source: np.ndarray, source_quad: np.ndarray, target_quad: np.ndarray) -> None:
    """Composite ``source`` onto ``canvas`` (float32, in place): ``source_quad`` lands on ``target_quad``.

    Only the bounding box of the target is warped; a warped coverage mask anti-aliases the edges.
    """
    cv2 = import_cv2()
    height, width = source.shape
    full_source = np.array([[-0.5, -0.5], [width - 0.5, -0.5], [width - 0.5, height - 0.5], [-0.5, height - 0.5]])
    homography = cv2.getPerspectiveTransform(source_quad.astype(np.float32), target_quad.astype(np.float32))
    outline = cv2.perspectiveTransform(full_source.reshape(-1, 1, 2), homography).reshape(-1, 2)
    x0, y0 = np.floor(outline.min(axis=0)).astype(int) - 1
    x1, y1 = np.ceil(outline.max(axis=0)).astype(int) + 2
    x0, y0 = max(x0, 0), max(y0, 0)
    x1, y1 = min(x1, canvas.shape[1]), min(y1, canvas.shape[0])
    if x1 <= x0 or y1 <= y0:
        return
    shifted = np.array([[1.0, 0.0, -x0], [0.0, 1.0, -y0], [0.0, 0.0, 1.0]]) @ homography
    size = (x1 - x0, y1 - y0)
    flags = cv2.INTER_LINEAR
    patch = cv2.warpPerspective(source.astype(np.float32), shifted, size, flags=flags, borderValue=0.0)
    mask = cv2.warpPerspective(np.ones_like(source, dtype=np.float32), shifted, size, flags=flags, borderValue=0.0)
    region = canvas[y0:y1, x0:x1]
    region *= 1.0 - mask
    region += patch


def render_overhead_frame(
    intrinsics: CameraIntrinsics,
    extrinsics: CameraExtrinsics,
    tags: Sequence[SyntheticTag],
    *,
    noise_std: float = 0.0,
    blur_sigma: float = 0.0,
    floor_level: float = 120.0,
    backing_level: float = 40.0,
    supersample: int = 3,
    cell_px: int = 12,
    rng: np.random.Generator | int | None = None,
    bgr: bool = False,
) -> np.ndarray:
    """Render an overhead camera frame of face-up tags on a uniform floor.

    :param intrinsics: the camera's intrinsics (size and distortion of the frame).
    :param extrinsics: the camera's pose in the arena.
    :param tags: the tags to draw, lowest first is not required (they are drawn by increasing height).
    :param noise_std: standard deviation of additive Gaussian sensor noise, grey levels.
    :param blur_sigma: standard deviation of a Gaussian blur (optics, focus), output pixels.
    :param floor_level: grey level of the floor.
    :param backing_level: grey level of a tag's dark backing (see :class:`SyntheticTag`).
    :param supersample: the canvas is rendered this many times finer, then area-averaged.
    :param cell_px: pixels per tag cell in the source tag images.
    :param rng: generator or seed of the noise.
    :param bgr: return a 3-channel BGR frame (what ``cv2.VideoCapture`` gives) instead of grey.
    :return: ``uint8`` frame of shape ``(height, width)`` or ``(height, width, 3)``.
    """
    cv2 = import_cv2()
    if supersample < 1:
        raise ValueError(f"supersample must be >= 1, got {supersample!r}")
    if noise_std < 0 or blur_sigma < 0:
        raise ValueError(f"noise_std and blur_sigma must be >= 0, got {noise_std!r} and {blur_sigma!r}")
    width, height = intrinsics.image_size
    s = int(supersample)
    canvas = np.full((height * s, width * s), float(floor_level), dtype=np.float32)

    def to_canvas(pixels: np.ndarray) -> np.ndarray:
        return (pixels + 0.5) * s - 0.5  # pixel centres of the fine grid

    for tag in sorted(tags, key=lambda t: t.height):
        if tag.backing_size is not None:
            corners = tag_corners_world(tag.x, tag.y, tag.yaw, tag.backing_size, tag.height)
            polygon = to_canvas(project_points(corners, intrinsics, extrinsics))
            cv2.fillConvexPoly(
                canvas, np.round(polygon * 16).astype(np.int32), float(backing_level), cv2.LINE_AA, shift=4
            )
        image = official_tag36h11_image(tag.tag_id, cell_px, tag.white_border_cells)
        pad = tag.white_border_cells * cell_px
        far = pad + TAG36H11_CELLS * cell_px - 0.5
        near = pad - 0.5
        # Black-square corners in the source image (x right, y down), order lb, rb, rt, lt.
        source_quad = np.array([[near, far], [far, far], [far, near], [near, near]])
        world = tag_corners_world(tag.x, tag.y, tag.yaw, tag.size, tag.height)
        target_quad = to_canvas(project_points(world, intrinsics, extrinsics))
        _warp_onto(canvas, image, source_quad, target_quad)

    frame = cv2.resize(canvas, (width, height), interpolation=cv2.INTER_AREA) if s > 1 else canvas
    if blur_sigma > 0:
        frame = cv2.GaussianBlur(frame, (0, 0), blur_sigma)
    if noise_std > 0:
        generator = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        frame = frame + generator.normal(0.0, noise_std, frame.shape).astype(np.float32)
    out = np.clip(np.round(frame), 0, 255).astype(np.uint8)
    return cv2.cvtColor(out, cv2.COLOR_GRAY2BGR) if bgr else out


class FrameSequence:
    """A stand-in for ``cv2.VideoCapture`` that plays a list of frames, then reports the end of the stream.

    :param frames: the frames ``read()`` returns, in order.
    """

    def __init__(self, frames: Sequence[np.ndarray]) -> None:
        self._frames = list(frames)
        self._index = 0
        self.released = False

    def read(self) -> tuple[bool, np.ndarray | None]:
        """``(True, frame)`` for the next frame, ``(False, None)`` after the last or after :meth:`release`."""
        if self.released or self._index >= len(self._frames):
            return False, None
        frame = self._frames[self._index]
        self._index += 1
        return True, frame

    def isOpened(self) -> bool:  # noqa: N802 (cv2.VideoCapture's name)
        """Whether frames remain to be read."""
        return not self.released and self._index < len(self._frames)

    def release(self) -> None:
        """Stop the stream."""
        self.released = True
