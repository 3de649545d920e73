"""Lens calibration (the camera's intrinsics) from chessboard views, beside the floor calibration.

``python -m sb3_maddpg.deploy.lens_calibration --camera 0 --resolution 1920x1080 --out intrinsics.json``
captures views of a printed chessboard held in front of the camera (move and tilt it between views, cover
the whole image), solves OpenCV's pinhole + distortion model, writes the intrinsics file that
``python -m sb3_maddpg.deploy.calibration`` (the floor calibration) reads, and prints the RMS reprojection
error and whether it is acceptable. ``--image`` solves from saved frames instead.
"""

from __future__ import annotations

import argparse
import glob
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sb3_maddpg.deploy._camera_deps import import_cv2
from sb3_maddpg.deploy.calibration import CalibrationError, save_intrinsics
from sb3_maddpg.deploy.camera_model import CameraIntrinsics
from sb3_maddpg.deploy.detector import as_grey

#: A calibration whose RMS reprojection error is at most this many pixels is acceptable (0.2-0.5 px is
#: typical of a flat, well-lit printed board; more means a bent board, blur or too few views).
ACCEPTABLE_RMS_PX = 1.0
#: Fewest chessboard views the solver is given.
MIN_VIEWS = 8


@dataclass(frozen=True)
class LensCalibration:
    """The result of :func:`calibrate_lens`.

    :param intrinsics: camera matrix, distortion and image size.
    :param rms_px: RMS reprojection error of the chessboard corners, pixels.
    :param views: how many frames showed the whole board and were used.
    """

    intrinsics: CameraIntrinsics
    rms_px: float
    views: int

    @property
    def acceptable(self) -> bool:
        """The RMS error is at most :data:`ACCEPTABLE_RMS_PX`."""
        return self.rms_px <= ACCEPTABLE_RMS_PX


def chessboard_points(pattern: tuple[int, int], square: float) -> np.ndarray:
    """The board's inner corners ``(n, 3)`` in its own plane (``z = 0``), metres, in OpenCV's order.

    :param pattern: inner corners across and down, e.g. ``(9, 6)`` for a board of 10 x 7 squares.
    :param square: edge of one square, metres.
    """
    columns, rows = pattern
    points = np.zeros((columns * rows, 3), np.float32)
    points[:, :2] = np.mgrid[0:columns, 0:rows].T.reshape(-1, 2) * square
    return points


def find_chessboard(frame: np.ndarray, pattern: tuple[int, int]) -> np.ndarray | None:
    """The board's inner corners ``(n, 1, 2)`` refined to sub-pixel, or ``None`` if the whole board is not seen.

    :param frame: a ``uint8`` grey or BGR frame.
    :param pattern: inner corners across and down.
    """
    cv2 = import_cv2()
    grey = as_grey(frame)
    flags = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
    found, corners = cv2.findChessboardCorners(grey, pattern, flags)
    if not found:
        return None
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 1e-3)
    return cv2.cornerSubPix(grey, corners, (11, 11), (-1, -1), criteria)


def calibrate_lens(
    frames: Sequence[np.ndarray], pattern: tuple[int, int], square: float, min_views: int = MIN_VIEWS
) -> LensCalibration:
    """Solve the camera's intrinsics from frames of a chessboard.

    :param frames: ``uint8`` frames, all of the resolution the camera will stream; frames that do not show
        the whole board are skipped.
    :param pattern: inner corners across and down, e.g. ``(9, 6)``.
    :param square: edge of one square, metres (measure the print).
    :param min_views: fewest frames that must show the board.
    :raises CalibrationError: frames of different sizes, or fewer than ``min_views`` views of the board.
    """
    cv2 = import_cv2()
    if not frames:
        raise CalibrationError("no frames given")
    sizes = {(f.shape[1], f.shape[0]) for f in frames}
    if len(sizes) != 1:
        raise CalibrationError(f"frames must all have one size, got {sorted(sizes)}")
    size = sizes.pop()
    board = chessboard_points(pattern, square)
    image_points = [c for c in (find_chessboard(f, pattern) for f in frames) if c is not None]
    if len(image_points) < min_views:
        raise CalibrationError(
            f"the {pattern[0]}x{pattern[1]} chessboard was found in {len(image_points)} of {len(frames)} frames; "
            f"at least {min_views} are needed (check --pattern: it counts inner corners)"
        )
    rms, matrix, dist, _, _ = cv2.calibrateCamera([board] * len(image_points), image_points, size, None, None)
    return LensCalibration(CameraIntrinsics(matrix, dist.ravel(), size), float(rms), len(image_points))


def _pattern(text: str) -> tuple[int, int]:
    try:
        columns, rows = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected inner corners as COLSxROWS such as 9x6, got {text!r}") from None
    if columns < 2 or rows < 2:
        raise argparse.ArgumentTypeError(f"a chessboard needs at least 2x2 inner corners, got {text!r}")
    return columns, rows


def _resolution(text: str) -> tuple[int, int]:
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        message = f"expected a resolution WIDTHxHEIGHT such as 1920x1080, got {text!r}"
        raise argparse.ArgumentTypeError(message) from None
    return width, height


def _capture_views(camera: str, resolution: tuple[int, int], pattern: tuple[int, int], views: int) -> list:
    """Frames of the camera that show the board, at least 0.5 s apart (move the board in between)."""
    cv2 = import_cv2()
    capture = cv2.VideoCapture(int(camera) if camera.isdigit() else camera)
    if not capture.isOpened():
        raise CalibrationError(f"could not open camera {camera!r} with cv2.VideoCapture")
    capture.set(cv2.CAP_PROP_FRAME_WIDTH, resolution[0])
    capture.set(cv2.CAP_PROP_FRAME_HEIGHT, resolution[1])
    frames: list[np.ndarray] = []
    last = -1.0
    deadline = time.monotonic() + 60.0 * max(views, 1) / 10.0
    try:
        while len(frames) < views and time.monotonic() < deadline:
            ok, frame = capture.read()
            if not ok:
                raise CalibrationError(f"camera {camera!r} stopped delivering frames")
            if time.monotonic() - last < 0.5 or find_chessboard(frame, pattern) is None:
                continue
            last = time.monotonic()
            frames.append(frame)
            print(f"view {len(frames)}/{views}: board found; move or tilt it", flush=True)
    finally:
        capture.release()
    return frames


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: capture or read chessboard views, solve, write the intrinsics file, print the RMS.

    Returns 0 when the calibration is acceptable, 1 when the RMS is too high (the file is written anyway).
    """
    parser = argparse.ArgumentParser(
        prog="python -m sb3_maddpg.deploy.lens_calibration",
        description="Calibrate the camera's lens (intrinsics) from views of a printed chessboard.",
    )
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--camera", help="camera index (0, 1, ...) or stream URL for cv2.VideoCapture")
    source.add_argument("--image", action="append", help="chessboard image file or glob (repeatable)")
    parser.add_argument("--pattern", type=_pattern, default=(9, 6), help="inner corners COLSxROWS (default 9x6)")
    parser.add_argument("--square", type=float, default=0.025, help="square edge in metres (default 0.025)")
    parser.add_argument("--resolution", type=_resolution, default=(1920, 1080), help="WxH with --camera")
    parser.add_argument("--views", type=int, default=20, help="views to capture with --camera (default 20)")
    parser.add_argument("--out", required=True, help="intrinsics file to write (JSON)")
    args = parser.parse_args(argv)
    if not (args.square > 0):
        parser.error(f"--square must be > 0 metres, got {args.square!r}")
    cv2 = import_cv2()
    if args.camera is not None:
        frames = _capture_views(args.camera, args.resolution, args.pattern, args.views)
    else:
        names = sorted({name for pattern in args.image for name in (glob.glob(pattern) or [pattern])})
        frames = []
        for name in names:
            frame = cv2.imread(name, cv2.IMREAD_GRAYSCALE)
            if frame is None:
                raise CalibrationError(f"could not read image {name!r}")
            frames.append(frame)
    result = calibrate_lens(frames, args.pattern, args.square)
    save_intrinsics(result.intrinsics, args.out)
    k = result.intrinsics.camera_matrix
    verdict = "acceptable"
    if not result.acceptable:
        verdict = f"too high (> {ACCEPTABLE_RMS_PX} px): flatten the board, light it evenly, add views"
    print(
        f"wrote {args.out}: {result.views} views, focal {k[0, 0]:.1f} x {k[1, 1]:.1f} px, "
        f"RMS reprojection error {result.rms_px:.3f} px: {verdict}"
    )
    return 0 if result.acceptable else 1


if __name__ == "__main__":
    raise SystemExit(main())
