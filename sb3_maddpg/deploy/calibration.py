"""Floor calibration: the camera-to-arena transform from tags fixed on the floor at known positions.

Tags lie face up on the floor (``z = 0``) at surveyed arena positions; their detected corners and known
arena corners go through ``cv2.solvePnP`` (IPPE for the planar start, then Levenberg-Marquardt), over
every frame given. The result is saved to a versioned JSON file and reused by
:class:`~sb3_maddpg.deploy.tracking.CameraPoseSource`.

Command line (see ``docs/hardware-tracking.md``)::

    python -m sb3_maddpg.deploy.calibration --camera 0 --intrinsics intrinsics.json \\
        --floor-tags floor_tags.yaml --out calibration.json
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sb3_maddpg.deploy._camera_deps import import_cv2
from sb3_maddpg.deploy.camera_model import (
    CameraExtrinsics,
    CameraIntrinsics,
    finite_float,
    project_points,
    tag_corners_world,
    tag_id_value,
)
from sb3_maddpg.deploy.detector import AprilTagDetector, as_grey

#: ``format`` field of a calibration file.
CALIBRATION_FORMAT = "sb3-maddpg/floor-calibration"
#: ``version`` field of the calibration files this code writes and reads.
CALIBRATION_VERSION = 1
#: ``format`` field of an intrinsics file.
INTRINSICS_FORMAT = "sb3-maddpg/camera-intrinsics"


class CalibrationError(ValueError):
    """A calibration could not be computed, or a calibration/intrinsics/floor-tag file is invalid."""


@dataclass(frozen=True)
class FloorTag:
    """A tag fixed face up on the floor at a surveyed arena position.

    :param tag_id: tag36h11 id (must differ from every robot's tag).
    :param x: arena x of the tag's centre, metres.
    :param y: arena y of the tag's centre, metres.
    :param size: edge of the black square, metres.
    :param yaw: arena direction of the tag's top edge, radians.
    """

    tag_id: int
    x: float
    y: float
    size: float
    yaw: float = 0.0

    def __post_init__(self) -> None:
        tag_id = tag_id_value(self.tag_id, "FloorTag.tag_id")
        object.__setattr__(self, "tag_id", tag_id)
        for name in ("x", "y", "size", "yaw"):
            object.__setattr__(self, name, finite_float(getattr(self, name), f"FloorTag {tag_id}: {name}"))
        if self.size <= 0:
            raise ValueError(f"FloorTag {tag_id}: size must be > 0 metres, got {self.size!r}")

    def corners(self) -> np.ndarray:
        """Arena corners ``(4, 3)``, order ``(lb, rb, rt, lt)``, on the floor."""
        return tag_corners_world(self.x, self.y, self.yaw, self.size, 0.0)

    def to_dict(self) -> dict[str, float | int]:
        """JSON-ready representation."""
        return {
            "id": int(self.tag_id),
            "x": float(self.x),
            "y": float(self.y),
            "size": float(self.size),
            "yaw": float(self.yaw),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, object]) -> FloorTag:
        """From ``{"id", "x", "y", "size"[, "yaw"]}``; ``yaw_deg`` may replace ``yaw``."""
        if not isinstance(data, Mapping):
            raise CalibrationError(f"a floor tag must be a mapping with id, x, y, size, got {data!r}")
        unknown = set(data) - {"id", "x", "y", "size", "yaw", "yaw_deg"}
        missing = {"id", "x", "y", "size"} - set(data)
        if unknown or missing or ("yaw" in data and "yaw_deg" in data):
            raise CalibrationError(
                f"floor tag {dict(data)!r}: expected keys id, x, y, size and yaw or yaw_deg"
                f" (missing {sorted(missing)}, unknown {sorted(unknown)})"
            )
        yaw = math.radians(float(data["yaw_deg"])) if "yaw_deg" in data else float(data.get("yaw", 0.0))
        try:
            return cls(int(data["id"]), float(data["x"]), float(data["y"]), float(data["size"]), yaw)
        except (TypeError, ValueError) as exc:
            raise CalibrationError(f"floor tag {dict(data)!r}: {exc}") from exc


def check_floor_tags(floor_tags: Sequence[FloorTag]) -> tuple[FloorTag, ...]:
    """Validate a floor-tag layout: at least one tag, distinct ids. Returns it as a tuple."""
    tags = tuple(floor_tags)
    if not tags or not all(isinstance(t, FloorTag) for t in tags):
        raise CalibrationError(f"floor_tags must be a non-empty sequence of FloorTag, got {floor_tags!r}")
    ids = [t.tag_id for t in tags]
    duplicates = sorted({i for i in ids if ids.count(i) > 1})
    if duplicates:
        raise CalibrationError(f"floor tag ids must be distinct, repeated: {duplicates}")
    return tags


@dataclass(frozen=True, eq=False)
class FloorCalibration:
    """Everything needed to turn pixels into arena coordinates.

    :param intrinsics: the camera's intrinsics (at the resolution it streams).
    :param extrinsics: the camera's pose in the arena (arena to camera).
    :param floor_tags: the floor tags it was computed from.
    :param reprojection_rms_px: RMS reprojection error of the floor-tag corners, pixels.
    :param created: when it was computed (ISO 8601, local time), informational.
    """

    intrinsics: CameraIntrinsics
    extrinsics: CameraExtrinsics
    floor_tags: tuple[FloorTag, ...] = ()
    reprojection_rms_px: float = float("nan")
    created: str = field(default_factory=lambda: time.strftime("%Y-%m-%dT%H:%M:%S%z"))

    @property
    def floor_tag_ids(self) -> frozenset[int]:
        """Ids of the floor tags (never robots)."""
        return frozenset(t.tag_id for t in self.floor_tags)

    def to_dict(self) -> dict[str, object]:
        """JSON-ready representation, with the file format and version."""
        return {
            "format": CALIBRATION_FORMAT,
            "version": CALIBRATION_VERSION,
            "created": self.created,
            "intrinsics": self.intrinsics.to_dict(),
            "extrinsics": self.extrinsics.to_dict(),
            "camera_centre": self.extrinsics.camera_centre.tolist(),
            "reprojection_rms_px": float(self.reprojection_rms_px),
            "floor_tags": [t.to_dict() for t in self.floor_tags],
        }

    @classmethod
    def from_dict(cls, data: object, source: str = "calibration") -> FloorCalibration:
        """Inverse of :meth:`to_dict`; raise :class:`CalibrationError` naming ``source`` on bad content."""
        if not isinstance(data, Mapping):
            raise CalibrationError(f"{source}: expected a JSON object, got {type(data).__name__}")
        if data.get("format") != CALIBRATION_FORMAT:
            raise CalibrationError(
                f"{source}: not a floor calibration file (format {data.get('format')!r}, "
                f"expected {CALIBRATION_FORMAT!r})"
            )
        if data.get("version") != CALIBRATION_VERSION:
            raise CalibrationError(
                f"{source}: calibration format version {data.get('version')!r} is not supported "
                f"(this code reads version {CALIBRATION_VERSION}); recalibrate"
            )
        try:
            intrinsics = CameraIntrinsics.from_dict(data["intrinsics"])
            extrinsics = CameraExtrinsics.from_dict(data["extrinsics"])
            floor_tags = tuple(FloorTag.from_dict(t) for t in data.get("floor_tags", []))
            rms = float(data.get("reprojection_rms_px", float("nan")))
            created = str(data.get("created", ""))
        except (KeyError, TypeError, ValueError) as exc:
            detail = f"missing key {exc}" if isinstance(exc, KeyError) else str(exc)
            raise CalibrationError(f"{source}: invalid calibration: {detail}") from exc
        if extrinsics.camera_centre[2] <= 0:
            raise CalibrationError(
                f"{source}: the camera centre {extrinsics.camera_centre.tolist()} is not above the floor"
            )
        return cls(intrinsics, extrinsics, floor_tags, rms, created)

    def save(self, path: str | Path) -> Path:
        """Write the calibration as JSON; returns the path."""
        path = Path(path)
        path.write_text(json.dumps(self.to_dict(), indent=2) + "\n")
        return path

    @classmethod
    def load(cls, path: str | Path) -> FloorCalibration:
        """Read a file written by :meth:`save`; :class:`CalibrationError` if it is not a valid one."""
        return cls.from_dict(_read_json(path, "calibration"), source=str(path))


def _read_json(path: str | Path, what: str) -> object:
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{what} file {str(path)!r} does not exist")
    try:
        return json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise CalibrationError(f"{path}: not a valid JSON {what} file: {exc}") from exc


def save_intrinsics(intrinsics: CameraIntrinsics, path: str | Path) -> Path:
    """Write camera intrinsics as JSON (``format``, ``camera_matrix``, ``dist_coeffs``, ``image_size``)."""
    path = Path(path)
    path.write_text(json.dumps({"format": INTRINSICS_FORMAT, **intrinsics.to_dict()}, indent=2) + "\n")
    return path


def load_intrinsics(path: str | Path) -> CameraIntrinsics:
    """Read a JSON intrinsics file: ``camera_matrix``, ``dist_coeffs``, ``image_size`` (width, height)."""
    data = _read_json(path, "intrinsics")
    if not isinstance(data, Mapping):
        raise CalibrationError(f"{path}: expected a JSON object, got {type(data).__name__}")
    if data.get("format", INTRINSICS_FORMAT) != INTRINSICS_FORMAT:
        raise CalibrationError(f"{path}: format {data.get('format')!r}, expected {INTRINSICS_FORMAT!r}")
    try:
        return CameraIntrinsics.from_dict(data)  # type: ignore[arg-type]
    except (KeyError, TypeError, ValueError) as exc:
        detail = f"missing key {exc}" if isinstance(exc, KeyError) else str(exc)
        raise CalibrationError(f"{path}: invalid intrinsics: {detail}") from exc


def load_floor_tags(path: str | Path) -> tuple[FloorTag, ...]:
    """Read a floor-tag layout: YAML or JSON, a list of ``{id, x, y, size, yaw | yaw_deg}``.

    The list may also sit under a top-level ``floor_tags`` key.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"floor-tag file {str(path)!r} does not exist")
    import yaml

    try:
        data = yaml.safe_load(path.read_text())  # JSON is YAML too
    except yaml.YAMLError as exc:
        raise CalibrationError(f"{path}: not valid YAML/JSON: {exc}") from exc
    if isinstance(data, Mapping) and "floor_tags" in data:
        data = data["floor_tags"]
    if not isinstance(data, list):
        raise CalibrationError(f"{path}: expected a list of floor tags, got {type(data).__name__}")
    return check_floor_tags([FloorTag.from_dict(item) for item in data])


def calibrate_floor(
    frames: np.ndarray | Sequence[np.ndarray],
    floor_tags: Sequence[FloorTag],
    intrinsics: CameraIntrinsics,
    detector: AprilTagDetector | None = None,
    min_tags: int = 3,
    max_rms_px: float = 2.0,
) -> FloorCalibration:
    """Compute the camera's pose in the arena from frames showing the floor tags.

    Every detection of a floor tag in every frame contributes its four corners (several frames of a
    still camera average out sensor noise).

    :param frames: one frame (an array) or a list of frames, ``uint8`` grey or BGR, of
        ``intrinsics.image_size``.
    :param floor_tags: the surveyed floor tags.
    :param intrinsics: the camera's intrinsics.
    :param detector: the detector to use; a new :class:`AprilTagDetector` if ``None``.
    :param min_tags: fewest distinct floor tags that must be seen (spread them over the arena).
    :param max_rms_px: raise if the RMS reprojection error exceeds this many pixels (a wrong layout,
        tag size or intrinsics).
    :return: the calibration.
    """
    cv2 = import_cv2()
    tags = {t.tag_id: t for t in check_floor_tags(floor_tags)}
    if not (isinstance(min_tags, int) and min_tags >= 1):
        raise ValueError(f"min_tags must be an integer >= 1, got {min_tags!r}")
    frame_list = [frames] if isinstance(frames, np.ndarray) else list(frames)
    if not frame_list:
        raise CalibrationError("calibrate_floor needs at least one frame, got none")
    detector = AprilTagDetector(decimate=1.0) if detector is None else detector
    object_points: list[np.ndarray] = []
    image_points: list[np.ndarray] = []
    seen: set[int] = set()
    for index, frame in enumerate(frame_list):
        grey = as_grey(frame)
        if (grey.shape[1], grey.shape[0]) != intrinsics.image_size:
            raise CalibrationError(
                f"frame {index} is {grey.shape[1]}x{grey.shape[0]}, the intrinsics are for "
                f"{intrinsics.image_size[0]}x{intrinsics.image_size[1]}"
            )
        for detection in detector.detect(grey):
            tag = tags.get(detection.tag_id)
            if tag is not None:
                seen.add(tag.tag_id)
                object_points.append(tag.corners())
                image_points.append(detection.corners)
    if len(seen) < min_tags:
        raise CalibrationError(
            f"saw {len(seen)} floor tag(s) {sorted(seen)} of {sorted(tags)}; at least {min_tags} are needed"
        )
    obj = np.concatenate(object_points).astype(np.float64)
    img = np.concatenate(image_points).astype(np.float64)
    k, dist = intrinsics.camera_matrix, intrinsics.dist_coeffs
    ok, rvec, tvec = cv2.solvePnP(obj, img, k, dist, flags=cv2.SOLVEPNP_IPPE)
    if not ok:
        raise CalibrationError(f"cv2.solvePnP failed on {len(obj)} floor-tag corners")
    rvec, tvec = cv2.solvePnPRefineLM(obj, img, k, dist, rvec, tvec)
    extrinsics = CameraExtrinsics.from_rvec_tvec(rvec, tvec)
    if extrinsics.camera_centre[2] <= 0:
        raise CalibrationError(
            f"the fitted camera centre {np.round(extrinsics.camera_centre, 3).tolist()} is below the floor: "
            "the floor-tag layout is probably mirrored (check the x/y axes and tag positions)"
        )
    residual = project_points(obj, intrinsics, extrinsics) - img
    rms = float(np.sqrt(np.mean(np.sum(residual**2, axis=1))))
    if rms > max_rms_px:
        raise CalibrationError(
            f"floor-tag reprojection RMS {rms:.2f} px exceeds {max_rms_px} px: check the surveyed tag "
            "positions, sizes and yaws, and the intrinsics"
        )
    used = tuple(tags[i] for i in sorted(seen))
    return FloorCalibration(intrinsics, extrinsics, used, rms)


def _grab_frames(camera: str, count: int, intrinsics: CameraIntrinsics) -> list[np.ndarray]:
    cv2 = import_cv2()
    source: int | str = int(camera) if camera.isdigit() else camera
    capture = cv2.VideoCapture(source)
    if not capture.isOpened():
        raise CalibrationError(f"could not open camera {camera!r} with cv2.VideoCapture")
    try:
        width, height = intrinsics.image_size
        capture.set(cv2.CAP_PROP_FRAME_WIDTH, width)
        capture.set(cv2.CAP_PROP_FRAME_HEIGHT, height)
        for _ in range(5):  # let exposure settle
            capture.read()
        frames = []
        for _ in range(count):
            ok, frame = capture.read()
            if not ok:
                raise CalibrationError(f"camera {camera!r} stopped delivering frames")
            frames.append(frame)
        return frames
    finally:
        capture.release()


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: calibrate the floor from a camera or image files and write the calibration file."""
    parser = argparse.ArgumentParser(
        prog="python -m sb3_maddpg.deploy.calibration",
        description="Compute the camera-to-arena transform from tags fixed on the floor at known positions.",
    )
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--camera", help="camera index (0, 1, ...) or stream URL for cv2.VideoCapture")
    source.add_argument("--image", action="append", help="an image file of the arena (repeatable)")
    parser.add_argument("--intrinsics", required=True, help="JSON: camera_matrix, dist_coeffs, image_size")
    parser.add_argument("--floor-tags", required=True, help="YAML/JSON list of {id, x, y, size, yaw_deg}")
    parser.add_argument("--out", required=True, help="calibration file to write (JSON)")
    parser.add_argument("--frames", type=int, default=10, help="frames to average with --camera")
    parser.add_argument("--min-tags", type=int, default=3, help="fewest floor tags that must be seen")
    parser.add_argument("--max-rms-px", type=float, default=2.0, help="largest acceptable reprojection RMS")
    args = parser.parse_args(argv)
    cv2 = import_cv2()
    intrinsics = load_intrinsics(args.intrinsics)
    floor_tags = load_floor_tags(args.floor_tags)
    if args.camera is not None:
        frames = _grab_frames(args.camera, args.frames, intrinsics)
    else:
        frames = []
        for name in args.image:
            frame = cv2.imread(name, cv2.IMREAD_GRAYSCALE)
            if frame is None:
                raise CalibrationError(f"could not read image {name!r}")
            frames.append(frame)
    calibration = calibrate_floor(frames, floor_tags, intrinsics, min_tags=args.min_tags, max_rms_px=args.max_rms_px)
    calibration.save(args.out)
    centre = calibration.extrinsics.camera_centre
    print(
        f"wrote {args.out}: {len(calibration.floor_tags)} floor tags, reprojection RMS "
        f"{calibration.reprojection_rms_px:.3f} px, camera at "
        f"({centre[0]:.3f}, {centre[1]:.3f}, {centre[2]:.3f}) m"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
