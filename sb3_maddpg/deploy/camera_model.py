"""Pinhole camera model and the small geometry functions of overhead tracking.

Conventions (used by :mod:`~sb3_maddpg.deploy.calibration`, :mod:`~sb3_maddpg.deploy.tracking` and
:mod:`~sb3_maddpg.deploy.synthetic`):

- Arena frame: right-handed, metres, ``z`` up, the floor is ``z = 0``; yaw is measured from ``+x``
  towards ``+y`` and wrapped to ``[-pi, pi)``.
- Camera frame (OpenCV): ``x`` right, ``y`` down, ``z`` along the optical axis. The extrinsics map an arena
  point to the camera frame: ``X_cam = R @ X_arena + t``.
- Pixels (OpenCV): the centre of pixel ``(col, row)`` is at ``(col, row)``. apriltag-python reports
  corners +0.5 px from this; :mod:`~sb3_maddpg.deploy.tracking` converts.
- A tag's own frame: ``x`` to the right and ``y`` to the top of the tag as printed from the official
  tag36h11 image (its first pixel row is the top), ``z`` out of the printed face. Corners are always in
  the order ``(left-bottom, right-bottom, right-top, left-top)``, i.e. at ``(-1, -1), (1, -1), (1, 1),
  (-1, 1)`` times half the tag size: the order of apriltag-python's ``"lb-rb-rt-lt"``.
- The yaw of a tag lying face up is the arena direction its top edge points to.
- The tag size is the edge of the black square (the outer corners that the detector finds), not of
  the white border around it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pursuit_evasion.geometry import wrap_angle
from sb3_maddpg.deploy._camera_deps import import_cv2

_VALID_DIST_LENGTHS = (0, 4, 5, 8, 12, 14)


def finite_float(value: object, what: str) -> float:
    """``value`` as a finite ``float``; ``ValueError`` naming ``what`` if it is not a finite real number."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ValueError(f"{what} must be a finite number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(f"{what} must be a finite number, got {value!r}")
    return number


def tag_id_value(value: object, what: str) -> int:
    """``value`` as a tag id (an ``int >= 0``); ``ValueError`` naming ``what`` otherwise."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
        raise ValueError(f"{what} must be an integer >= 0, got {value!r}")
    return int(value)


def rotation_2d(angle: float) -> np.ndarray:
    """The 2x2 matrix of a counter-clockwise rotation by ``angle`` radians."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def tag_corners_local(tag_size: float) -> np.ndarray:
    """Corners ``(4, 2)`` of a tag in its own frame, order ``(lb, rb, rt, lt)``.

    :param tag_size: edge of the black square in metres.
    """
    if not (np.isfinite(tag_size) and tag_size > 0):
        raise ValueError(f"tag_size must be a positive number of metres, got {tag_size!r}")
    h = 0.5 * float(tag_size)
    return np.array([[-h, -h], [h, -h], [h, h], [-h, h]])


def tag_corners_in_body(
    tag_size: float, offset: tuple[float, float] = (0.0, 0.0), yaw_offset: float = 0.0
) -> np.ndarray:
    """Corners ``(4, 2)`` of a tag in the frame of the body that carries it (``x`` forward, ``y`` left).

    With no offsets the tag's centre is the body's origin and its top edge points forward.

    :param tag_size: edge of the black square in metres.
    :param offset: position of the tag's centre in the body frame, metres.
    :param yaw_offset: direction of the tag's top edge in the body frame (0 = forward), radians.
    """
    local = tag_corners_local(tag_size)
    # Tag frame (x right, y top) -> body frame with the top forward: (tx, ty) -> (ty, -tx).
    forward = np.stack([local[:, 1], -local[:, 0]], axis=1)
    return forward @ rotation_2d(yaw_offset).T + np.asarray(offset, dtype=float)


def tag_corners_world(x: float, y: float, yaw: float, tag_size: float, z: float = 0.0) -> np.ndarray:
    """Arena corners ``(4, 3)``, order ``(lb, rb, rt, lt)``, of a face-up tag whose top points along ``yaw``.

    :param x: arena x of the tag's centre, metres.
    :param y: arena y of the tag's centre, metres.
    :param yaw: arena direction of the tag's top edge, radians.
    :param tag_size: edge of the black square in metres.
    :param z: height of the tag's plane above the floor, metres.
    """
    xy = transform_points_2d(tag_corners_in_body(tag_size), np.array([x, y, yaw]))
    return np.column_stack([xy, np.full(4, float(z))])


def transform_points_2d(points: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """Map body-frame points ``(n, 2)`` to the arena through the body pose ``(x, y, yaw)``."""
    pose = np.asarray(pose, dtype=float)
    return np.asarray(points, dtype=float) @ rotation_2d(pose[2]).T + pose[:2]


def fit_planar_pose(body_points: np.ndarray, arena_points: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares rigid 2-D fit: the pose ``(x, y, yaw)`` that maps ``body_points`` onto ``arena_points``.

    Closed form (2-D Kabsch): the yaw is the angle of the summed cross-covariance of the centred point
    sets, the position aligns the centroids.

    :param body_points: ``(n, 2)`` points in the body frame, ``n >= 2``.
    :param arena_points: ``(n, 2)`` the same points observed in the arena.
    :return: the pose ``np.array([x, y, yaw])`` (yaw in ``[-pi, pi)``) and the RMS residual in metres.
    """
    body = np.asarray(body_points, dtype=float)
    arena = np.asarray(arena_points, dtype=float)
    if body.shape != arena.shape or body.ndim != 2 or body.shape[1] != 2 or body.shape[0] < 2:
        raise ValueError(f"expected two (n, 2) point arrays with n >= 2, got shapes {body.shape} and {arena.shape}")
    body_c = body - body.mean(axis=0)
    arena_c = arena - arena.mean(axis=0)
    dot = float(np.sum(body_c * arena_c))
    cross = float(np.sum(body_c[:, 0] * arena_c[:, 1] - body_c[:, 1] * arena_c[:, 0]))
    yaw = float(np.arctan2(cross, dot))
    position = arena.mean(axis=0) - rotation_2d(yaw) @ body.mean(axis=0)
    pose = np.array([position[0], position[1], wrap_angle(yaw)])
    residual = transform_points_2d(body, pose) - arena
    return pose, float(np.sqrt(np.mean(np.sum(residual**2, axis=1))))


def _as_matrix(value: object, shape: tuple[int, ...], name: str) -> np.ndarray:
    array = np.array(value, dtype=float)
    if array.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite, got {array.tolist()}")
    return array


@dataclass(frozen=True, eq=False)
class CameraIntrinsics:
    """Intrinsics of a pinhole camera with OpenCV's distortion model.

    Measure them once per camera and resolution with OpenCV's chessboard calibration
    (``cv2.calibrateCamera``); :meth:`pinhole` builds an ideal camera for synthetic frames.

    :param camera_matrix: ``K``, 3x3, ``[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`` in pixels.
    :param dist_coeffs: OpenCV distortion coefficients ``(k1, k2, p1, p2[, k3[, ...]])``: 0, 4, 5, 8, 12
        or 14 numbers.
    :param image_size: ``(width, height)`` in pixels of the frames these intrinsics belong to.
    """

    camera_matrix: np.ndarray
    dist_coeffs: np.ndarray
    image_size: tuple[int, int]

    def __post_init__(self) -> None:
        k = _as_matrix(self.camera_matrix, (3, 3), "camera_matrix")
        if not (k[0, 0] > 0 and k[1, 1] > 0 and np.allclose(k[2], [0.0, 0.0, 1.0]) and k[1, 0] == 0):
            raise ValueError(
                f"camera_matrix must be [[fx, s, cx], [0, fy, cy], [0, 0, 1]] with fx, fy > 0, got {k.tolist()}"
            )
        dist = np.array(self.dist_coeffs, dtype=float).reshape(-1)
        if dist.size not in _VALID_DIST_LENGTHS or not np.all(np.isfinite(dist)):
            raise ValueError(f"dist_coeffs must be {_VALID_DIST_LENGTHS} finite numbers long, got {dist.tolist()}")
        size = tuple(int(v) for v in np.asarray(self.image_size).reshape(-1))
        if len(size) != 2 or min(size) <= 0 or not np.allclose(size, np.asarray(self.image_size, dtype=float)):
            raise ValueError(f"image_size must be (width, height) in whole pixels > 0, got {self.image_size!r}")
        k.setflags(write=False)
        dist.setflags(write=False)
        object.__setattr__(self, "camera_matrix", k)
        object.__setattr__(self, "dist_coeffs", dist)
        object.__setattr__(self, "image_size", size)

    @classmethod
    def pinhole(
        cls, image_size: tuple[int, int], focal_px: float, dist_coeffs: np.ndarray | None = None
    ) -> CameraIntrinsics:
        """An ideal camera: square pixels, principal point at the image centre.

        :param image_size: ``(width, height)`` in pixels.
        :param focal_px: focal length in pixels (``width / (2 tan(hfov / 2))``).
        :param dist_coeffs: distortion coefficients, none by default.
        """
        width, height = image_size
        k = np.array([[focal_px, 0.0, (width - 1) / 2.0], [0.0, focal_px, (height - 1) / 2.0], [0.0, 0.0, 1.0]])
        return cls(k, np.zeros(0) if dist_coeffs is None else np.asarray(dist_coeffs, dtype=float), (width, height))

    def to_dict(self) -> dict[str, object]:
        """JSON-ready representation."""
        return {
            "camera_matrix": self.camera_matrix.tolist(),
            "dist_coeffs": self.dist_coeffs.tolist(),
            "image_size": list(self.image_size),
        }

    @classmethod
    def from_dict(cls, data: dict[str, object]) -> CameraIntrinsics:
        """Inverse of :meth:`to_dict`."""
        return cls(
            np.asarray(data["camera_matrix"], dtype=float),
            np.asarray(data["dist_coeffs"], dtype=float),
            tuple(data["image_size"]),
        )  # type: ignore[arg-type]


@dataclass(frozen=True, eq=False)
class CameraExtrinsics:
    """Pose of the camera relative to the arena: ``X_cam = rotation @ X_arena + translation``.

    :param rotation: 3x3 rotation matrix, arena to camera.
    :param translation: 3-vector in metres, the arena origin in the camera frame.
    """

    rotation: np.ndarray
    translation: np.ndarray

    def __post_init__(self) -> None:
        r = _as_matrix(self.rotation, (3, 3), "rotation")
        if not (np.allclose(r @ r.T, np.eye(3), atol=1e-6) and np.linalg.det(r) > 0):
            raise ValueError(f"rotation must be a proper rotation matrix (R R^T = I, det 1), got {r.tolist()}")
        t = _as_matrix(np.asarray(self.translation, dtype=float).reshape(-1), (3,), "translation")
        r.setflags(write=False)
        t.setflags(write=False)
        object.__setattr__(self, "rotation", r)
        object.__setattr__(self, "translation", t)

    @classmethod
    def from_rvec_tvec(cls, rvec: np.ndarray, tvec: np.ndarray) -> CameraExtrinsics:
        """From OpenCV's Rodrigues vector and translation (e.g. the output of ``cv2.solvePnP``)."""
        cv2 = import_cv2()
        rotation, _ = cv2.Rodrigues(np.asarray(rvec, dtype=float).reshape(3, 1))
        return cls(rotation, np.asarray(tvec, dtype=float).reshape(3))

    @classmethod
    def look_at(cls, eye: np.ndarray, target: np.ndarray, image_up: np.ndarray = (0.0, 1.0, 0.0)) -> CameraExtrinsics:
        """A camera at ``eye`` whose optical axis goes through ``target``.

        :param eye: camera centre in the arena, metres.
        :param target: arena point on the optical axis.
        :param image_up: arena direction that should appear towards the top of the image (projected onto
            the image plane; must not be parallel to the optical axis).
        """
        eye = np.asarray(eye, dtype=float)
        z_axis = np.asarray(target, dtype=float) - eye
        if np.linalg.norm(z_axis) < 1e-9:
            raise ValueError(f"target must differ from eye, both are {eye.tolist()}")
        z_axis /= np.linalg.norm(z_axis)
        down = -np.asarray(image_up, dtype=float)
        y_axis = down - z_axis * float(down @ z_axis)
        if np.linalg.norm(y_axis) < 1e-9:
            raise ValueError(f"image_up {np.asarray(image_up).tolist()} is parallel to the optical axis")
        y_axis /= np.linalg.norm(y_axis)
        x_axis = np.cross(y_axis, z_axis)
        rotation = np.stack([x_axis, y_axis, z_axis])
        return cls(rotation, -rotation @ eye)

    @property
    def rvec(self) -> np.ndarray:
        """OpenCV Rodrigues vector of :attr:`rotation`."""
        cv2 = import_cv2()
        return cv2.Rodrigues(np.ascontiguousarray(self.rotation))[0].reshape(3)

    @property
    def camera_centre(self) -> np.ndarray:
        """Camera centre in arena coordinates, metres."""
        return -self.rotation.T @ self.translation

    def to_dict(self) -> dict[str, object]:
        """JSON-ready representation."""
        return {"rotation": self.rotation.tolist(), "translation": self.translation.tolist()}

    @classmethod
    def from_dict(cls, data: dict[str, object]) -> CameraExtrinsics:
        """Inverse of :meth:`to_dict`."""
        return cls(np.asarray(data["rotation"], dtype=float), np.asarray(data["translation"], dtype=float))


def project_points(points: np.ndarray, intrinsics: CameraIntrinsics, extrinsics: CameraExtrinsics) -> np.ndarray:
    """Pixels ``(n, 2)`` (OpenCV convention) of arena points ``(n, 3)``, distortion included."""
    cv2 = import_cv2()
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    depth = points @ extrinsics.rotation[2] + extrinsics.translation[2]
    if np.any(depth <= 0):
        raise ValueError(f"points {points[depth <= 0].tolist()} are behind the camera")
    pixels, _ = cv2.projectPoints(
        points, extrinsics.rvec, extrinsics.translation, intrinsics.camera_matrix, intrinsics.dist_coeffs
    )
    return pixels.reshape(-1, 2)


def pixel_rays(pixels: np.ndarray, intrinsics: CameraIntrinsics, extrinsics: CameraExtrinsics) -> np.ndarray:
    """Arena directions ``(n, 3)`` (not normalised) of the rays through pixels ``(n, 2)``, undistorted."""
    cv2 = import_cv2()
    pixels = np.asarray(pixels, dtype=float).reshape(-1, 1, 2)
    normalised = cv2.undistortPoints(pixels, intrinsics.camera_matrix, intrinsics.dist_coeffs).reshape(-1, 2)
    rays_cam = np.column_stack([normalised, np.ones(len(normalised))])
    return rays_cam @ extrinsics.rotation  # row-wise R^T @ d


def intersect_rays_with_plane(origin: np.ndarray, directions: np.ndarray, height: float) -> np.ndarray:
    """Points ``(n, 3)`` where rays from ``origin`` along ``directions`` ``(n, 3)`` meet ``z = height``.

    A ray parallel to the plane or meeting it behind the origin gives a row of NaN.
    """
    origin = np.asarray(origin, dtype=float).reshape(3)
    directions = np.asarray(directions, dtype=float).reshape(-1, 3)
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = (float(height) - origin[2]) / directions[:, 2]
    points = origin + scale[:, None] * directions
    points[~(np.isfinite(scale) & (scale > 0))] = np.nan
    return points


def pixels_to_plane(
    pixels: np.ndarray, intrinsics: CameraIntrinsics, extrinsics: CameraExtrinsics, height: float
) -> np.ndarray:
    """Arena points ``(n, 3)`` on the plane ``z = height`` seen at pixels ``(n, 2)``."""
    return intersect_rays_with_plane(extrinsics.camera_centre, pixel_rays(pixels, intrinsics, extrinsics), height)
