"""Overhead-camera robot tracking: the camera :class:`~sb3_maddpg.deploy.interfaces.PoseSource`.

Each robot carries a tag36h11 tag, face up at a known height. A robot's pose is found by
intersecting the rays through the four detected corners with the horizontal plane at the tag's height
(the camera-to-arena transform comes from a :class:`~sb3_maddpg.deploy.calibration.FloorCalibration`),
then fitting position and yaw to the tag's known corner layout by least squares. On synthetic frames
this is far more accurate than the detector's own per-tag pose estimate (see ``docs/hardware-tracking.md``).

OpenCV and apriltag-python (the ``[camera]`` extra) are imported only when a detector, a calibration or
a camera is actually used, so this module imports without them.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from sb3_maddpg.deploy._camera_deps import import_cv2
from sb3_maddpg.deploy.calibration import CalibrationError, FloorCalibration, FloorTag
from sb3_maddpg.deploy.camera_model import (
    finite_float,
    fit_planar_pose,
    pixels_to_plane,
    tag_corners_in_body,
    tag_id_value,
)
from sb3_maddpg.deploy.detector import AprilTagDetector, TagDetection, as_grey
from sb3_maddpg.deploy.interfaces import PoseFrame, PoseSource

__all__ = [
    "VECTOR_TAG_HEIGHT",
    "AprilTagDetector",
    "CalibrationError",
    "CameraPoseSource",
    "FloorCalibration",
    "FloorTag",
    "FrameCapture",
    "RobotTag",
    "TagDetection",
    "TagTracker",
    "TrackingStats",
    "estimate_tag_pose",
    "robot_tags_from_ids",
]

#: Height (m) above the floor of a tag stuck on top of an Anki Vector.
VECTOR_TAG_HEIGHT = 0.07


class FrameCapture(Protocol):
    """What :class:`CameraPoseSource` reads frames from: ``cv2.VideoCapture`` or any object like it."""

    def read(self) -> tuple[bool, np.ndarray | None]:
        """``(True, frame)`` or ``(False, None)`` when no frame could be read."""
        ...


@dataclass(frozen=True)
class RobotTag:
    """The tag mounted on one robot.

    :param tag_id: tag36h11 id; the key of the robot's pose in a
        :class:`~sb3_maddpg.deploy.interfaces.PoseFrame`.
    :param tag_size: edge of the black square, metres.
    :param height: height of the tag's face above the floor, metres (0.07 on top of a Vector).
    :param name: the robot's name (informational; the fleet config maps tag ids to robots).
    :param offset: position of the tag's centre in the robot frame (``x`` forward, ``y`` left), metres.
        Mount the tag on the robot's drive centre and leave this at zero.
    :param yaw_offset: direction of the tag's printed top edge in the robot frame (0 = forward), radians.
    """

    tag_id: int
    tag_size: float
    height: float = VECTOR_TAG_HEIGHT
    name: str | None = None
    offset: tuple[float, float] = (0.0, 0.0)
    yaw_offset: float = 0.0

    def __post_init__(self) -> None:
        tag_id = tag_id_value(self.tag_id, "RobotTag.tag_id")
        tag_size = finite_float(self.tag_size, f"RobotTag {tag_id}: tag_size")
        height = finite_float(self.height, f"RobotTag {tag_id}: height")
        if tag_size <= 0:
            raise ValueError(f"RobotTag {tag_id}: tag_size must be > 0 metres, got {self.tag_size!r}")
        if height < 0:
            raise ValueError(f"RobotTag {tag_id}: height must be >= 0 metres, got {self.height!r}")
        if isinstance(self.offset, str) or len(tuple(self.offset)) != 2:
            raise ValueError(f"RobotTag {tag_id}: offset must be two numbers (x, y) in metres, got {self.offset!r}")
        offset = tuple(finite_float(v, f"RobotTag {tag_id}: offset") for v in self.offset)
        yaw_offset = finite_float(self.yaw_offset, f"RobotTag {tag_id}: yaw_offset")
        if self.name is not None and not isinstance(self.name, str):
            raise ValueError(f"RobotTag {tag_id}: name must be a string or None, got {self.name!r}")
        for name, value in (
            ("tag_id", tag_id),
            ("tag_size", tag_size),
            ("height", height),
            ("offset", offset),
            ("yaw_offset", yaw_offset),
        ):
            object.__setattr__(self, name, value)

    def corners_in_body(self) -> np.ndarray:
        """The tag's corners ``(4, 2)`` in the robot frame, order ``(lb, rb, rt, lt)``."""
        return tag_corners_in_body(self.tag_size, self.offset, self.yaw_offset)


def robot_tags_from_ids(
    tag_ids: Mapping[int, str | None] | Iterable[int],
    tag_size: float,
    height: float = VECTOR_TAG_HEIGHT,
) -> dict[int, RobotTag]:
    """Identical tags on several robots: tag id -> :class:`RobotTag`.

    :param tag_ids: tag id -> robot name, or just the tag ids.
    :param tag_size: edge of the black square, metres.
    :param height: height of the tags above the floor, metres.
    """
    names = dict(tag_ids) if isinstance(tag_ids, Mapping) else dict.fromkeys(tag_ids)
    robots = [RobotTag(i, tag_size, height, name) for i, name in names.items()]
    return {r.tag_id: r for r in robots}


def estimate_tag_pose(corners: np.ndarray, calibration: FloorCalibration, robot: RobotTag) -> tuple[np.ndarray, float]:
    """A robot's arena pose from its tag's detected corners.

    The rays through the four corner pixels meet the plane ``z = robot.height``; the rigid 2-D transform
    that best maps the tag's corner layout in the robot frame onto those four points (least squares) is
    the robot's pose.

    :param corners: ``(4, 2)`` corner pixels, OpenCV convention, order ``(lb, rb, rt, lt)``.
    :param calibration: the camera calibration.
    :param robot: the robot's tag.
    :return: ``np.array([x, y, yaw])`` (metres, radians in ``[-pi, pi)``) and the RMS fit residual (metres);
        the pose is NaN if a corner ray does not meet the plane in front of the camera.
    """
    corners = np.asarray(corners, dtype=float)
    if corners.shape != (4, 2):
        raise ValueError(f"corners must have shape (4, 2), got {corners.shape}")
    on_plane = pixels_to_plane(corners, calibration.intrinsics, calibration.extrinsics, robot.height)
    if not np.all(np.isfinite(on_plane)):
        return np.full(3, np.nan), float("inf")
    return fit_planar_pose(robot.corners_in_body(), on_plane[:, :2])


def _as_robot_map(robots: Mapping[int, RobotTag] | Iterable[RobotTag]) -> dict[int, RobotTag]:
    items = list(robots.values()) if isinstance(robots, Mapping) else list(robots)
    if isinstance(robots, Mapping):
        wrong = [k for k, v in robots.items() if not isinstance(v, RobotTag) or v.tag_id != k]
        if wrong:
            raise ValueError(f"robots must map each tag id to the RobotTag with that id; wrong keys: {wrong}")
    if not items or not all(isinstance(r, RobotTag) for r in items):
        raise ValueError(f"robots must be a non-empty collection of RobotTag, got {robots!r}")
    ids = [r.tag_id for r in items]
    duplicates = sorted({i for i in ids if ids.count(i) > 1})
    if duplicates:
        raise ValueError(f"robot tag ids must be distinct, repeated: {duplicates}")
    return {r.tag_id: r for r in items}


class TagTracker:
    """Frame -> poses of the tagged robots, without any camera I/O.

    Detections of floor tags and of unknown ids are ignored. A robot is left out of the result when its
    tag is not detected, when its id is detected more than once in the frame (ambiguous), or when its
    corners do not fit the tag's square at its height (RMS residual above ``max_residual`` times the tag
    size: a misdetection, or a tag not at its configured height).

    :param calibration: the camera calibration, or the path of a calibration file.
    :param robots: the robots' tags, as a collection or a tag id -> :class:`RobotTag` mapping.
    :param detector: the detector to use (keep one for the process); a new :class:`AprilTagDetector`
        if ``None``.
    :param max_residual: rejection threshold, as a fraction of the tag size.
    """

    def __init__(
        self,
        calibration: FloorCalibration | str | Path,
        robots: Mapping[int, RobotTag] | Iterable[RobotTag],
        detector: AprilTagDetector | None = None,
        max_residual: float = 0.1,
    ) -> None:
        self.calibration = (
            calibration if isinstance(calibration, FloorCalibration) else FloorCalibration.load(calibration)
        )
        self.robots = _as_robot_map(robots)
        clash = sorted(set(self.robots) & self.calibration.floor_tag_ids)
        if clash:
            raise ValueError(f"tag ids {clash} are both floor tags of the calibration and robot tags")
        if not (math.isfinite(max_residual) and max_residual > 0):
            raise ValueError(f"max_residual must be a positive fraction of the tag size, got {max_residual!r}")
        self.max_residual = float(max_residual)
        self.detector = AprilTagDetector() if detector is None else detector
        self.rejected = 0
        #: tag id -> mean edge of its black square in the latest frame that showed it, pixels
        self.tag_pixels: dict[int, float] = {}

    @property
    def names(self) -> dict[int, str | None]:
        """Tag id -> robot name."""
        return {i: r.name for i, r in self.robots.items()}

    def poses_from_detections(self, detections: Iterable[TagDetection]) -> dict[int, np.ndarray]:
        """Tag id -> arena pose ``np.array([x, y, yaw])`` of every robot reliably seen in ``detections``."""
        by_id: dict[int, list[TagDetection]] = {}
        for detection in detections:
            if detection.tag_id in self.robots:
                by_id.setdefault(detection.tag_id, []).append(detection)
        poses: dict[int, np.ndarray] = {}
        for tag_id, found in by_id.items():
            robot = self.robots[tag_id]
            if len(found) != 1:
                self.rejected += len(found)
                continue
            corners = np.asarray(found[0].corners, dtype=float)
            self.tag_pixels[tag_id] = float(np.linalg.norm(np.roll(corners, -1, axis=0) - corners, axis=1).mean())
            pose, residual = estimate_tag_pose(found[0].corners, self.calibration, robot)
            if not (np.all(np.isfinite(pose)) and residual <= self.max_residual * robot.tag_size):
                self.rejected += 1
                continue
            poses[tag_id] = pose
        return poses

    def poses(self, image: np.ndarray) -> dict[int, np.ndarray]:
        """Detect the tags in a frame and return tag id -> arena pose of every robot reliably seen."""
        grey = as_grey(image)
        expected = self.calibration.intrinsics.image_size
        if (grey.shape[1], grey.shape[0]) != expected:
            raise ValueError(
                f"frame is {grey.shape[1]}x{grey.shape[0]} but the calibration is for "
                f"{expected[0]}x{expected[1]}: set the camera to that resolution or recalibrate"
            )
        return self.poses_from_detections(self.detector.detect(grey))


def apply_capture_settings(capture: Any, settings: Mapping[str, float]) -> list[str]:
    """Set ``cv2.CAP_PROP_<NAME> = value`` on an opened ``cv2.VideoCapture``, in order.

    :param capture: the opened capture.
    :param settings: property name without the ``CAP_PROP_`` prefix (``"FPS"``, ``"AUTO_EXPOSURE"``...) ->
        value. An unknown name raises ``ValueError``.
    :return: the names the driver refused (``set`` returned False); OpenCV supports exposure and focus
        control only on some backends and cameras, so a refusal is reported, not raised.
    """
    cv2 = import_cv2()
    refused = []
    for name, value in settings.items():
        prop = getattr(cv2, f"CAP_PROP_{name}", None)
        if prop is None:
            raise ValueError(f"unknown capture property {name!r}; expected a cv2.CAP_PROP_* name such as 'FPS'")
        if not capture.set(prop, float(value)):
            refused.append(name)
    return refused


@dataclass(frozen=True)
class TrackingStats:
    """Counters of a :class:`CameraPoseSource`.

    :param frames_captured: frames delivered by the capture.
    :param frames_processed: frames run through the detector.
    :param frames_returned: frames returned by ``read``.
    :param frames_skipped: captured frames never returned by ``read``, because a newer frame replaced them
        before the detector or ``read`` took them (stale frames are dropped, never queued).
    :param capture_failures: ``read()`` calls of the capture that gave no frame.
    :param detections_rejected: robot-tag detections dropped (duplicate id or bad fit).
    :param last_detection_time: seconds the detector spent on the latest frame (0 before the first).
    :param max_detection_time: the longest detection so far, seconds.
    :param last_error: text of the last capture or detection failure, ``None`` if none.
    """

    frames_captured: int
    frames_processed: int
    frames_returned: int
    frames_skipped: int
    capture_failures: int
    detections_rejected: int
    last_detection_time: float
    max_detection_time: float
    last_error: str | None


class CameraPoseSource(PoseSource):
    """Poses of the tagged robots seen by an overhead camera: a :class:`~.interfaces.PoseSource`.

    Each frame is stamped with ``time.monotonic()`` the moment the capture delivers it. In threaded mode
    (the default, and the only mode for the control loop) one background thread keeps reading the camera
    so that its driver buffer never goes stale, and a second one runs the tag detector on the newest
    captured frame whenever it is free; frames captured while it is busy are dropped. :meth:`read` only
    waits for a newer detected frame, so it returns within its timeout however slow the detector is: a
    detector slower than the control period shows in :attr:`PoseFrame.detection_time`, and the runner
    stops the fleet on it. A robot whose tag is not reliably detected is absent from that frame's poses.
    The source owns the capture: :meth:`close` releases it.

    :param camera: a camera index or stream URL/path for ``cv2.VideoCapture``, or an opened capture (any
        object with ``read() -> (ok, frame)``, optionally ``release()`` and ``set(prop, value)``).
    :param calibration: the floor calibration, or the path of its file.
    :param robots: the robots' tags, as a collection or a tag id -> :class:`RobotTag` mapping.
    :param detector: the detector (keep one per process); a new :class:`AprilTagDetector` if ``None``.
    :param threaded: capture and detect in background threads (real cameras, the control loop).
        ``False`` reads the capture and detects in :meth:`read` itself, one frame per call, blocking the
        caller for the detection (tests and offline use only).
    :param max_residual: see :class:`TagTracker`.
    :param retry_interval: seconds the capture thread waits after a failed read before trying again.
    :param clock: the timestamp clock (``time.monotonic``).
    :param capture_settings: ``cv2.CAP_PROP_*`` name (without the prefix, e.g. ``"FPS"``) -> value, applied
        to a capture opened from an index or URL (see :func:`camera_capture_settings`); a setting the
        driver refuses is reported in :attr:`refused_settings`, not raised.
    """

    def __init__(
        self,
        camera: int | str | FrameCapture,
        calibration: FloorCalibration | str | Path,
        robots: Mapping[int, RobotTag] | Iterable[RobotTag],
        detector: AprilTagDetector | None = None,
        threaded: bool = True,
        max_residual: float = 0.1,
        retry_interval: float = 0.05,
        clock: Callable[[], float] = time.monotonic,
        capture_settings: Mapping[str, float] | None = None,
    ) -> None:
        self.tracker = TagTracker(calibration, robots, detector, max_residual)
        if not (math.isfinite(retry_interval) and retry_interval >= 0):
            raise ValueError(f"retry_interval must be >= 0 seconds, got {retry_interval!r}")
        self._retry_interval = float(retry_interval)
        self._clock = clock
        self.refused_settings: list[str] = []
        self._capture = self._open(camera, dict(capture_settings or {}))
        self._camera = camera if isinstance(camera, int | str) else type(camera).__name__
        self._threaded = bool(threaded)
        self._cond = threading.Condition()
        self._latest: tuple[int, float, np.ndarray] | None = None  # newest captured frame
        self._seq = 0  # frames captured
        self._detected_seq = 0  # sequence number of the newest frame the detector took
        self._result: tuple[int, PoseFrame] | None = None  # newest detected frame
        self._returned_seq = 0
        self._captured = self._processed = self._returned = self._failures = self._skipped = 0
        self._last_detection = self._max_detection = 0.0
        self._last_error: str | None = None
        self._detector_error: str | None = None
        self._stop = threading.Event()
        self._closed = False
        self._threads: list[threading.Thread] = []
        if self._threaded:
            for target, name in ((self._capture_loop, "capture"), (self._detect_loop, "detect")):
                thread = threading.Thread(target=target, name=f"CameraPoseSource-{name}", daemon=True)
                thread.start()
                self._threads.append(thread)

    @classmethod
    def from_config(
        cls,
        camera: int | str | FrameCapture,
        calibration_file: str | Path,
        tag_size: float,
        tag_height: float = VECTOR_TAG_HEIGHT,
        tag_ids: Mapping[int, str | None] | Iterable[int] = (),
        **kwargs: Any,
    ) -> CameraPoseSource:
        """Build from the fields of a fleet config: identical tags of ``tag_size`` m at ``tag_height`` m.

        :param camera: camera index, stream URL, or a digit string such as ``"0"`` (YAML).
        :param calibration_file: path of the floor calibration file.
        :param tag_size: edge of the black square of the robots' tags, metres.
        :param tag_height: height of the tags above the floor, metres.
        :param tag_ids: tag id -> robot name (or just the ids) of the tracked robots.
        :param kwargs: the other :class:`CameraPoseSource` parameters.
        """
        if isinstance(camera, str) and camera.strip().isdigit():
            camera = int(camera)
        return cls(camera, calibration_file, robot_tags_from_ids(tag_ids, tag_size, tag_height), **kwargs)

    def _open(self, camera: int | str | FrameCapture, settings: dict[str, float]) -> FrameCapture:
        if isinstance(camera, bool) or not isinstance(camera, int | str):
            if not callable(getattr(camera, "read", None)):
                raise TypeError(
                    f"camera must be an index, a URL/path, or an object with read() -> (ok, frame), got {camera!r}"
                )
            return camera
        cv2 = import_cv2()
        capture = cv2.VideoCapture(camera)
        if not capture.isOpened():
            raise OSError(f"cv2.VideoCapture could not open camera {camera!r}")
        if isinstance(camera, int):
            width, height = self.tracker.calibration.intrinsics.image_size
            settings = {"FRAME_WIDTH": width, "FRAME_HEIGHT": height, "BUFFERSIZE": 1, **settings}
        self.refused_settings = apply_capture_settings(capture, settings)
        return capture

    def _grab(self) -> tuple[float, np.ndarray] | None:
        """One capture read, stamped; ``None`` (and counted) on failure."""
        try:
            ok, frame = self._capture.read()
            error = None if ok and frame is not None else f"camera {self._camera!r} delivered no frame"
        except Exception as exc:  # cv2.error or a stream library's error; the loop must survive it
            ok, frame, error = False, None, f"camera {self._camera!r}: {type(exc).__name__}: {exc}"
        stamp = self._clock()
        if error is not None:
            with self._cond:
                self._failures += 1
                self._last_error = error
            return None
        with self._cond:
            self._captured += 1
        return stamp, frame  # type: ignore[return-value]

    def _detect(self, stamp: float, frame: np.ndarray) -> PoseFrame:
        """Run the tracker on one frame and count it; the frame carries the detection's duration."""
        started = time.perf_counter()
        poses = self.tracker.poses(frame)
        spent = time.perf_counter() - started
        with self._cond:
            self._processed += 1
            self._last_detection = spent
            self._max_detection = max(self._max_detection, spent)
        return PoseFrame(timestamp=stamp, poses=poses, detection_time=spent)

    def _capture_loop(self) -> None:
        while not self._stop.is_set():
            grabbed = self._grab()
            if grabbed is None:
                self._stop.wait(self._retry_interval)
                continue
            with self._cond:
                if self._latest is not None and self._latest[0] > self._detected_seq:
                    self._skipped += 1  # the detector was busy: drop the older frame, never queue it
                self._seq += 1
                self._latest = (self._seq, grabbed[0], grabbed[1])
                self._cond.notify_all()

    def _detect_loop(self) -> None:
        """Detect on the newest captured frame whenever the detector is free (older ones are dropped)."""
        while True:
            with self._cond:
                while not self._closed and (self._latest is None or self._latest[0] <= self._detected_seq):
                    self._cond.wait()
                if self._closed:
                    return
                seq, stamp, frame = self._latest  # type: ignore[misc]
                self._detected_seq = seq
            try:
                result = self._detect(stamp, frame)
            except Exception as exc:  # a frame of the wrong size, a detector error: read() reports it
                with self._cond:
                    self._detector_error = self._last_error = f"tag detection failed: {type(exc).__name__}: {exc}"
                    self._cond.notify_all()
                return
            with self._cond:
                if self._result is not None and self._result[0] > self._returned_seq:
                    self._skipped += 1  # read() did not take the previous result: it is stale now
                self._result = (seq, result)
                self._cond.notify_all()

    def read(self, timeout: float) -> PoseFrame | None:
        """The newest detected frame not returned before, waiting at most ``timeout`` s; ``None`` if none came.

        In threaded mode this never runs the detector, so it returns within ``timeout``. Raises
        ``RuntimeError`` after :meth:`close`, or once the detector thread has failed (the message says why).
        """
        if self._closed:
            raise RuntimeError("CameraPoseSource.read() after close()")
        if not self._threaded:
            grabbed = self._grab()
            if grabbed is None:
                return None
            with self._cond:
                self._seq += 1
                self._detected_seq = self._returned_seq = self._seq
                self._returned += 1
            return self._detect(*grabbed)
        deadline = time.monotonic() + max(float(timeout), 0.0)
        with self._cond:
            while self._result is None or self._result[0] <= self._returned_seq:
                if self._detector_error is not None:
                    raise RuntimeError(self._detector_error)
                remaining = deadline - time.monotonic()
                if remaining <= 0 or self._closed:
                    return None
                self._cond.wait(remaining)
            seq, frame = self._result
            self._returned_seq = seq
            self._returned += 1
        return frame

    @property
    def stats(self) -> TrackingStats:
        """Counters since construction."""
        with self._cond:
            return TrackingStats(
                frames_captured=self._captured,
                frames_processed=self._processed,
                frames_returned=self._returned,
                frames_skipped=self._skipped,
                capture_failures=self._failures,
                detections_rejected=self.tracker.rejected,
                last_detection_time=self._last_detection,
                max_detection_time=self._max_detection,
                last_error=self._last_error,
            )

    def close(self) -> None:
        """Stop the capture and detector threads and release the capture. Idempotent."""
        if self._closed:
            return
        self._stop.set()
        with self._cond:
            self._closed = True
            self._cond.notify_all()
        for thread in self._threads:
            thread.join(timeout=2.0)
        release = getattr(self._capture, "release", None)
        if callable(release):
            release()

    def __enter__(self) -> CameraPoseSource:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def __del__(self) -> None:
        if getattr(self, "_closed", True) is False:
            self._stop.set()
