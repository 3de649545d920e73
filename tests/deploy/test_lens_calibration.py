"""Lens calibration on synthetic chessboard views rendered with OpenCV through a known camera."""

from __future__ import annotations

import numpy as np
import pytest

from sb3_maddpg.deploy.calibration import CalibrationError, load_intrinsics

cv2 = pytest.importorskip("cv2")

PATTERN, SQUARE = (9, 6), 0.025  # inner corners, metres
SIZE = (800, 600)
TRUE_K = np.array([[700.0, 0.0, 404.0], [0.0, 700.0, 296.0], [0.0, 0.0, 1.0]])
SQUARE_PX = 40  # squares in the board texture


def board_texture() -> np.ndarray:
    columns, rows = PATTERN[0] + 1, PATTERN[1] + 1
    squares = (np.add.outer(np.arange(rows), np.arange(columns)) % 2 * 255).astype(np.uint8)
    board = np.kron(squares, np.ones((SQUARE_PX, SQUARE_PX), np.uint8))
    return np.pad(board, SQUARE_PX, constant_values=255)  # a white margin, as on paper


def render_view(rvec, tvec, rng) -> np.ndarray:
    """The board seen by the camera ``TRUE_K`` (no distortion) at pose ``rvec, tvec``, with sensor noise."""
    texture = board_texture()
    # texture pixel (u, v) -> board point (metres): the first inner corner is at one square + the margin
    to_board = np.array([[SQUARE / SQUARE_PX, 0, -2 * SQUARE], [0, SQUARE / SQUARE_PX, -2 * SQUARE], [0, 0, 1]])
    rotation, _ = cv2.Rodrigues(np.asarray(rvec, float))
    board_to_image = TRUE_K @ np.column_stack([rotation[:, 0], rotation[:, 1], tvec])
    homography = board_to_image @ to_board
    image = cv2.warpPerspective(texture, homography, SIZE, flags=cv2.INTER_AREA, borderValue=128)
    noisy = image.astype(float) + rng.normal(0, 2.0, image.shape)
    return np.clip(noisy, 0, 255).astype(np.uint8)


def views(n: int = 12) -> list[np.ndarray]:
    rng = np.random.default_rng(0)
    frames = []
    for _ in range(n):
        tilt = np.radians([rng.uniform(-30, 30), rng.uniform(-30, 30), rng.uniform(-20, 20)])
        centre = np.array([0.1125, 0.0625, 0.0])  # the board's middle, board frame
        rotation, _ = cv2.Rodrigues(tilt)
        offset = np.array([rng.uniform(-0.06, 0.06), rng.uniform(-0.04, 0.04), rng.uniform(0.45, 0.6)])
        tvec = offset - rotation @ centre
        frames.append(render_view(tilt, tvec, rng))
    return frames


def test_recovers_the_camera_from_synthetic_views():
    from sb3_maddpg.deploy.lens_calibration import calibrate_lens

    result = calibrate_lens(views(), PATTERN, SQUARE)
    assert result.views == 12 and result.acceptable and result.rms_px < 0.5
    k = result.intrinsics.camera_matrix
    np.testing.assert_allclose([k[0, 0], k[1, 1]], [700.0, 700.0], rtol=0.01)
    np.testing.assert_allclose([k[0, 2], k[1, 2]], [404.0, 296.0], atol=4.0)
    assert result.intrinsics.image_size == SIZE
    assert np.all(np.abs(result.intrinsics.dist_coeffs[:2]) < 0.1)  # rendered without distortion


def test_command_line_writes_the_intrinsics_and_reports_the_rms(tmp_path, capsys):
    from sb3_maddpg.deploy.lens_calibration import main

    for i, frame in enumerate(views()):
        cv2.imwrite(str(tmp_path / f"board_{i:02d}.png"), frame)
    out = tmp_path / "intrinsics.json"
    assert main(["--image", str(tmp_path / "board_*.png"), "--pattern", "9x6", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "12 views" in printed and "RMS reprojection error" in printed and ": acceptable" in printed
    assert load_intrinsics(out).camera_matrix[0, 0] == pytest.approx(700.0, rel=0.01)


def test_too_few_views_and_a_wrong_pattern_are_named():
    from sb3_maddpg.deploy.lens_calibration import calibrate_lens

    frames = views(4)
    with pytest.raises(CalibrationError, match="found in 4 of 4 frames; at least 8"):
        calibrate_lens(frames, PATTERN, SQUARE)
    with pytest.raises(CalibrationError, match="found in 0 of 4 frames.*inner corners"):
        calibrate_lens(frames, (8, 6), SQUARE, min_views=1)
    with pytest.raises(CalibrationError, match="one size"):
        calibrate_lens([frames[0], frames[1][:-2]], PATTERN, SQUARE)
