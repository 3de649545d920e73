"""Overhead AprilTag tracking on synthetic frames: calibration, robot poses, the 180-degree trap, the source.

Frames are rendered through a tilted, distorted pinhole camera with sensor noise and blur, and run through
the real detector (apriltag-python). Tests that need OpenCV/apriltag skip without the ``[camera]`` extra.
"""

from __future__ import annotations

import json
import queue
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from pursuit_evasion.geometry import wrap_angle
from sb3_maddpg.deploy.calibration import (
    CALIBRATION_VERSION,
    CalibrationError,
    FloorCalibration,
    FloorTag,
    load_floor_tags,
)
from sb3_maddpg.deploy.camera_model import (
    CameraExtrinsics,
    CameraIntrinsics,
    fit_planar_pose,
    tag_corners_world,
    transform_points_2d,
)
from sb3_maddpg.deploy.interfaces import PoseFrame, PoseSource
from sb3_maddpg.deploy.tracking import RobotTag, robot_tags_from_ids

TAG_SIZE = 0.05  # robot tags: 5 cm black square
TAG_HEIGHT = 0.07  # on top of a Vector
NOISE_STD = 3.0  # grey levels
BLUR_SIGMA = 0.8  # pixels
FLOOR_TAGS = (
    FloorTag(100, -0.75, -0.5, 0.08, 0.0),
    FloorTag(101, 0.75, -0.5, 0.08, 1.0),
    FloorTag(102, 0.75, 0.5, 0.08, 2.0),
    FloorTag(103, -0.75, 0.5, 0.08, -1.5),
    FloorTag(104, 0.0, 0.6, 0.08, 0.3),
)
ROBOT_POSES = {  # spread to the image edges, where the lens distortion is strongest
    1: (-0.95, -0.7, 0.0),
    2: (0.0, -0.65, 1.2),
    3: (0.95, -0.7, 3.1),
    4: (-0.4, -0.2, -2.0),
    5: (0.4, -0.2, -0.7),
    6: (-0.95, 0.05, 2.5),
    7: (0.95, 0.05, -3.0),
    8: (-0.4, 0.35, 0.6),
    9: (0.4, 0.35, -1.6),
    10: (-0.9, 0.85, 1.9),
    11: (0.3, 0.9, -2.6),
}
POS_TOL = 0.002  # the 2 mm
YAW_TOL = np.radians(1.0)  # and 1 degree


def pose_errors(estimate: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    d = np.asarray(estimate) - np.asarray(truth)
    return float(np.hypot(d[0], d[1])), abs(float(wrap_angle(float(d[2]))))


# ---------------------------------------------------------------- pure geometry (no camera extra needed)


def test_fit_planar_pose_recovers_a_rigid_transform() -> None:
    rng = np.random.default_rng(0)
    body = rng.normal(size=(4, 2))
    for truth in (np.array([0.3, -1.2, 2.9]), np.array([-2.0, 0.5, -3.0]), np.array([0.0, 0.0, 0.0])):
        pose, residual = fit_planar_pose(body, transform_points_2d(body, truth))
        np.testing.assert_allclose(pose, truth, atol=1e-12)
        assert residual < 1e-12
    with pytest.raises(ValueError, match=r"\(n, 2\)"):
        fit_planar_pose(body, body[:3])


def test_wrap_angle_range() -> None:
    angles = np.array([-np.pi, np.pi, 3 * np.pi, -7.0, 0.0, 10.0])
    wrapped = wrap_angle(angles)
    assert np.all(wrapped >= -np.pi) and np.all(wrapped < np.pi)
    np.testing.assert_allclose(np.cos(wrapped), np.cos(angles), atol=1e-12)
    assert wrap_angle(np.pi) == -np.pi


def test_tag_corner_convention() -> None:
    # A tag whose top points to +y: its top edge (rt, lt) is the +y edge, its right side (rb, rt) is +x.
    lb, rb, rt, lt = tag_corners_world(1.0, 2.0, np.pi / 2, 0.1, z=0.07)
    assert rt[1] == pytest.approx(2.05) and lt[1] == pytest.approx(2.05) and lb[1] == pytest.approx(1.95)
    assert rb[0] == pytest.approx(1.05) and rt[0] == pytest.approx(1.05) and lt[0] == pytest.approx(0.95)
    assert np.all(np.array([lb, rb, rt, lt])[:, 2] == 0.07)


def test_import_without_camera_extra() -> None:
    code = (
        "import sys; sys.modules['cv2'] = None; sys.modules['apriltag'] = None\n"
        "import sb3_maddpg.deploy.tracking as t, sb3_maddpg.deploy.testing, sb3_maddpg.deploy.calibration\n"
        "t.RobotTag(1, 0.05)\n"
        "for make in (t.AprilTagDetector, lambda: sb3_maddpg.deploy.testing.official_tag36h11_image(0)):\n"
        "    try:\n"
        "        make()\n"
        "    except ImportError as exc:\n"
        "        assert 'pip install sb3-maddpg[camera]' in str(exc), exc\n"
        "    else:\n"
        "        raise SystemExit('no ImportError')\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr


def test_bad_values_are_named() -> None:
    with pytest.raises(ValueError, match="tag_size must be > 0"):
        RobotTag(3, -0.05)
    with pytest.raises(ValueError, match="height must be a finite number"):
        RobotTag(3, 0.05, height=float("nan"))
    with pytest.raises(ValueError, match="name must be a string"):
        robot_tags_from_ids({1: (0.0, 0.0, 0.0)}, 0.05)  # a pose where a name belongs
    with pytest.raises(ValueError, match="tag_id must be an integer >= 0"):
        RobotTag(True, 0.05)
    assert RobotTag(np.int64(2), np.float32(0.05)).tag_size == pytest.approx(0.05)
    with pytest.raises(ValueError, match="camera_matrix"):
        CameraIntrinsics(np.eye(3) * -1.0, np.zeros(5), (640, 480))
    with pytest.raises(ValueError, match="dist_coeffs"):
        CameraIntrinsics.pinhole((640, 480), 500.0, np.zeros(3))
    with pytest.raises(ValueError, match="size must be > 0"):
        FloorTag(1, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="proper rotation"):
        CameraExtrinsics(np.diag([1.0, 1.0, -1.0]), np.zeros(3))


# ---------------------------------------------------------------- calibration files (no camera extra needed)


def _calibration_dict() -> dict:
    extrinsics = CameraExtrinsics.look_at([0.1, -1.0, 2.0], [0.0, 0.0, 0.0])
    intrinsics = CameraIntrinsics.pinhole((1280, 960), 1100.0, np.array([-0.08, 0.02, 0.0, 0.0, 0.0]))
    return FloorCalibration(intrinsics, extrinsics, FLOOR_TAGS, 0.05).to_dict()


def test_calibration_save_load_roundtrip(tmp_path) -> None:
    calibration = FloorCalibration.from_dict(_calibration_dict())
    path = calibration.save(tmp_path / "calibration.json")
    on_disk = json.loads(path.read_text())
    assert on_disk["format"] == "sb3-maddpg/floor-calibration" and on_disk["version"] == CALIBRATION_VERSION
    loaded = FloorCalibration.load(path)
    np.testing.assert_array_equal(loaded.intrinsics.camera_matrix, calibration.intrinsics.camera_matrix)
    np.testing.assert_array_equal(loaded.intrinsics.dist_coeffs, calibration.intrinsics.dist_coeffs)
    np.testing.assert_array_equal(loaded.extrinsics.rotation, calibration.extrinsics.rotation)
    np.testing.assert_array_equal(loaded.extrinsics.translation, calibration.extrinsics.translation)
    assert loaded.intrinsics.image_size == (1280, 960)
    assert loaded.floor_tags == FLOOR_TAGS and loaded.reprojection_rms_px == 0.05
    assert loaded.created == calibration.created


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda text, d: text[: len(text) // 2], "not a valid JSON calibration file"),
        (lambda text, d: json.dumps({**d, "version": 99}), "version 99 is not supported"),
        (lambda text, d: json.dumps({**d, "format": "something-else"}), "not a floor calibration file"),
        (
            lambda text, d: json.dumps({k: v for k, v in d.items() if k != "extrinsics"}),
            "missing key 'extrinsics'",
        ),
        (
            lambda text, d: json.dumps({**d, "extrinsics": {**d["extrinsics"], "rotation": [[1, 0, 0]] * 3}}),
            "proper rotation",
        ),
        (
            lambda text, d: json.dumps({**d, "intrinsics": {**d["intrinsics"], "camera_matrix": [[1, 2], [3, 4]]}}),
            r"camera_matrix must have shape \(3, 3\)",
        ),
        (lambda text, d: "[1, 2, 3]", "expected a JSON object"),
    ],
)
def test_corrupted_calibration_file_gives_a_clear_error(tmp_path, mutate, message) -> None:
    data = _calibration_dict()
    path = tmp_path / "calibration.json"
    path.write_text(mutate(json.dumps(data, indent=2), data))
    with pytest.raises(CalibrationError, match=message) as info:
        FloorCalibration.load(path)
    assert str(path) in str(info.value)


def test_missing_calibration_file(tmp_path) -> None:
    with pytest.raises(FileNotFoundError, match="does not exist"):
        FloorCalibration.load(tmp_path / "nope.json")


def test_floor_tag_file(tmp_path) -> None:
    path = tmp_path / "floor.yaml"
    path.write_text("floor_tags:\n  - {id: 100, x: -0.75, y: -0.5, size: 0.08, yaw_deg: 90}\n")
    (tag,) = load_floor_tags(path)
    assert tag == FloorTag(100, -0.75, -0.5, 0.08, np.pi / 2)
    path.write_text("- {id: 100, x: 0, y: 0, size: 0.08}\n- {id: 100, x: 1, y: 0, size: 0.08}\n")
    with pytest.raises(CalibrationError, match=r"repeated: \[100\]"):
        load_floor_tags(path)
    path.write_text("- {id: 100, x: 0, size: 0.08}\n")
    with pytest.raises(CalibrationError, match=r"missing \['y'\]"):
        load_floor_tags(path)


# ---------------------------------------------------------------- synthetic frames through the real detector


@pytest.fixture(scope="module")
def scene():
    """A tilted, distorted 1280x960 camera 2 m above the floor, its floor calibration, one detector."""
    pytest.importorskip("cv2")
    pytest.importorskip("apriltag")
    from sb3_maddpg.deploy.calibration import calibrate_floor
    from sb3_maddpg.deploy.detector import AprilTagDetector
    from sb3_maddpg.deploy.testing import SyntheticTag, render_overhead_frame

    intrinsics = CameraIntrinsics.pinhole((1280, 960), 1100.0, np.array([-0.08, 0.02, 0.0, 0.0, 0.0]))
    extrinsics = CameraExtrinsics.look_at([0.15, -1.0, 2.0], [0.0, 0.0, 0.0])  # ~27 degrees off vertical
    floor = [SyntheticTag(t.tag_id, t.x, t.y, t.yaw, t.size, white_border_cells=2) for t in FLOOR_TAGS]
    frames = [
        render_overhead_frame(intrinsics, extrinsics, floor, noise_std=NOISE_STD, blur_sigma=BLUR_SIGMA, rng=i)
        for i in range(2)
    ]
    detector = AprilTagDetector(decimate=1.0)  # the far robots' tags are 17-18 px: too small for 1.5
    calibration = calibrate_floor(frames, FLOOR_TAGS, intrinsics, AprilTagDetector(decimate=1.0))
    return {
        "intrinsics": intrinsics,
        "extrinsics": extrinsics,
        "floor": floor,
        "calibration": calibration,
        "detector": detector,
        "calibration_frame": frames[0],
    }


def render_robots(scene, poses, seed, tag_ids=None, **kwargs):
    from sb3_maddpg.deploy.testing import render_overhead_frame, robot_tag

    tags = list(scene["floor"])
    for tag_id, pose in poses.items():
        tags.append(
            robot_tag(tag_id if tag_ids is None else tag_ids[tag_id], pose, TAG_SIZE, TAG_HEIGHT, backing_size=0.075)
        )
    kwargs = {"noise_std": NOISE_STD, "blur_sigma": BLUR_SIGMA, **kwargs}
    return render_overhead_frame(scene["intrinsics"], scene["extrinsics"], tags, rng=seed, **kwargs)


def make_tracker(scene, height: float = TAG_HEIGHT):
    from sb3_maddpg.deploy.tracking import TagTracker

    robots = robot_tags_from_ids({i: f"vector-{i}" for i in ROBOT_POSES}, TAG_SIZE, height)
    return TagTracker(scene["calibration"], robots, scene["detector"])


def jittered_poses(seed: int) -> dict[int, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {
        i: np.array(p) + np.array([*rng.uniform(-0.05, 0.05, 2), rng.uniform(-0.5, 0.5)])
        for i, p in ROBOT_POSES.items()
    }


def test_floor_calibration_recovers_the_camera(scene) -> None:
    calibration = scene["calibration"]
    truth = scene["extrinsics"]
    assert np.linalg.norm(calibration.extrinsics.camera_centre - truth.camera_centre) < 0.005
    angle = np.arccos(np.clip((np.trace(calibration.extrinsics.rotation @ truth.rotation.T) - 1) / 2, -1, 1))
    assert np.degrees(angle) < 0.1
    assert calibration.reprojection_rms_px < 0.3
    assert calibration.floor_tag_ids == {t.tag_id for t in FLOOR_TAGS}


def test_robot_poses_within_2mm_and_1deg(scene) -> None:
    tracker = make_tracker(scene)
    worst_pos = worst_yaw = 0.0
    for seed in range(3):
        truth = jittered_poses(seed)
        poses = tracker.poses(render_robots(scene, truth, seed=100 + seed, bgr=seed == 0))
        assert set(poses) == set(truth)  # floor tags are not robots
        for tag_id, pose in poses.items():
            assert -np.pi <= pose[2] < np.pi
            pos_err, yaw_err = pose_errors(pose, truth[tag_id])
            worst_pos, worst_yaw = max(worst_pos, pos_err), max(worst_yaw, yaw_err)
    assert worst_pos < POS_TOL, f"worst position error {worst_pos * 1000:.2f} mm"
    assert worst_yaw < YAW_TOL, f"worst yaw error {np.degrees(worst_yaw):.2f} deg"
    assert tracker.names[1] == "vector-1"


def test_detector_corners_follow_the_opencv_pixel_convention(scene) -> None:
    # apriltag-python reports corners +0.5 px from OpenCV's convention; the wrapper removes the offset.
    from sb3_maddpg.deploy.camera_model import project_points
    from sb3_maddpg.deploy.testing import robot_tag

    truth = jittered_poses(8)
    errors = []
    for detection in scene["detector"].detect(render_robots(scene, truth, seed=8)):
        if detection.tag_id in truth:
            tag = robot_tag(detection.tag_id, truth[detection.tag_id], TAG_SIZE, TAG_HEIGHT)
            world = tag_corners_world(tag.x, tag.y, tag.yaw, tag.size, tag.height)
            errors.append(detection.corners - project_points(world, scene["intrinsics"], scene["extrinsics"]))
    errors = np.concatenate(errors)
    assert len(errors) == 4 * len(truth)
    assert np.all(np.abs(errors.mean(axis=0)) < 0.1), errors.mean(axis=0)  # no half-pixel bias
    assert np.abs(errors).max() < 0.6


def test_tag_mounted_off_centre(scene) -> None:
    # Tag 20 mm behind the robot origin, printed top to the robot's left: the robot's pose comes out.
    from sb3_maddpg.deploy.testing import render_overhead_frame, robot_tag
    from sb3_maddpg.deploy.tracking import TagTracker

    mount = {"offset": (-0.02, 0.0), "yaw_offset": np.pi / 2}
    truth = {i: p for i, p in jittered_poses(9).items() if i < 6}
    tags = [*scene["floor"], *(robot_tag(i, p, TAG_SIZE, TAG_HEIGHT, **mount) for i, p in truth.items())]
    frame = render_overhead_frame(
        scene["intrinsics"], scene["extrinsics"], tags, noise_std=NOISE_STD, blur_sigma=BLUR_SIGMA, rng=9
    )
    robots = [RobotTag(i, TAG_SIZE, TAG_HEIGHT, **mount) for i in truth]
    poses = TagTracker(scene["calibration"], robots, scene["detector"]).poses(frame)
    assert set(poses) == set(truth)
    for tag_id, pose in poses.items():
        pos_err, yaw_err = pose_errors(pose, truth[tag_id])
        assert pos_err < POS_TOL and yaw_err < YAW_TOL


def test_tag_height_matters(scene) -> None:
    # The same frame read as if the tags lay on the floor: off by centimetres near the image edges.
    truth = jittered_poses(7)
    frame = render_robots(scene, truth, seed=7)
    poses = make_tracker(scene, height=0.0).poses(frame)
    worst = max(pose_errors(poses[i], truth[i])[0] for i in poses)
    assert worst > 0.02


def test_rotated_marker_trap(scene) -> None:
    """OpenCV's tag36h11 image is the official layout turned 180 degrees; the renderer turns it back."""
    import apriltag
    import cv2

    from sb3_maddpg.deploy import testing

    # The official detector reads the rendered image upright: left-bottom corner at the bottom left.
    detector = apriltag.apriltag("tag36h11", decimate=1.0)
    canvas = np.full((200, 200), 255, np.uint8)
    canvas[50:150, 50:150] = testing.official_tag36h11_image(7, cell_px=10)
    (detection,) = detector.detect(canvas)
    lb, rb, rt, lt = detection["lb-rb-rt-lt"] - 0.5
    assert detection["id"] == 7 and lb[0] < rb[0] and lb[1] > lt[1] and rt[0] > lt[0]  # x right, y down
    raw = cv2.aruco.generateImageMarker(cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11), 7, 80)
    canvas[60:140, 60:140] = raw
    (detection,) = detector.detect(canvas)
    lb_raw = detection["lb-rb-rt-lt"][0] - 0.5
    assert detection["id"] == 7 and lb_raw[0] > 120 and lb_raw[1] < 80  # lb at the top right: turned 180

    # End to end: with an unrotated (raw OpenCV) tag image the heading comes out off by pi.
    truth = jittered_poses(3)
    tracker = make_tracker(scene)
    official = tracker.poses(render_robots(scene, truth, seed=3))
    original = testing.official_tag36h11_image
    try:
        testing.official_tag36h11_image = lambda *args: np.ascontiguousarray(np.rot90(original(*args), 2))
        unrotated = tracker.poses(render_robots(scene, truth, seed=3))
    finally:
        testing.official_tag36h11_image = original
    for tag_id in truth:
        assert pose_errors(official[tag_id], truth[tag_id])[1] < YAW_TOL
        assert pose_errors(unrotated[tag_id], truth[tag_id])[1] > np.radians(179)


def test_missing_and_ambiguous_tags(scene) -> None:
    truth = jittered_poses(4)
    tracker = make_tracker(scene)
    del truth[3]  # robot 3 not in view
    poses = tracker.poses(render_robots(scene, truth, seed=4))
    assert set(poses) == set(truth)
    for tag_id in poses:
        assert pose_errors(poses[tag_id], truth[tag_id])[0] < POS_TOL
    # Two tags with id 5 in one frame: which robot is which is unknown, so neither is reported.
    ids = {i: i for i in truth} | {4: 5}
    before = tracker.rejected
    poses = tracker.poses(render_robots(scene, truth, seed=5, tag_ids=ids))
    assert set(poses) == set(truth) - {4, 5}
    assert tracker.rejected == before + 2
    # A frame with no robot at all.
    assert tracker.poses(scene["calibration_frame"]) == {}


def test_tracker_rejects_wrong_frame_size_and_clashing_ids(scene) -> None:
    from sb3_maddpg.deploy.tracking import TagTracker

    tracker = make_tracker(scene)
    with pytest.raises(ValueError, match="frame is 640x480 but the calibration is for 1280x960"):
        tracker.poses(np.zeros((480, 640), np.uint8))
    with pytest.raises(ValueError, match=r"tag ids \[100\] are both floor tags"):
        TagTracker(scene["calibration"], [RobotTag(100, TAG_SIZE)], scene["detector"])


def test_calibration_errors(scene) -> None:
    from sb3_maddpg.deploy.calibration import calibrate_floor
    from sb3_maddpg.deploy.testing import render_overhead_frame

    intrinsics, extrinsics = scene["intrinsics"], scene["extrinsics"]
    one_tag = render_overhead_frame(intrinsics, extrinsics, scene["floor"][:1], noise_std=2.0, rng=0)
    with pytest.raises(CalibrationError, match=r"saw 1 floor tag\(s\) \[100\].*at least 3"):
        calibrate_floor(one_tag, FLOOR_TAGS, intrinsics, scene["detector"])
    wrong = list(FLOOR_TAGS)
    wrong[1] = FloorTag(101, 0.95, -0.5, 0.08, 1.0)  # surveyed 20 cm off
    with pytest.raises(CalibrationError, match="reprojection RMS"):
        calibrate_floor(scene["calibration_frame"], wrong, intrinsics, scene["detector"])


def test_calibration_command_line(scene, tmp_path) -> None:
    import cv2

    from sb3_maddpg.deploy.calibration import main, save_intrinsics

    image = tmp_path / "arena.png"
    cv2.imwrite(str(image), scene["calibration_frame"])
    save_intrinsics(scene["intrinsics"], tmp_path / "intrinsics.json")
    (tmp_path / "floor.json").write_text(json.dumps([t.to_dict() for t in FLOOR_TAGS]))
    out = tmp_path / "calibration.json"
    argv = ["--image", str(image), "--intrinsics", str(tmp_path / "intrinsics.json")]
    assert main([*argv, "--floor-tags", str(tmp_path / "floor.json"), "--out", str(out)]) == 0
    loaded = FloorCalibration.load(out)
    assert np.linalg.norm(loaded.extrinsics.camera_centre - scene["extrinsics"].camera_centre) < 0.01


# ---------------------------------------------------------------- CameraPoseSource over fake captures


def test_camera_pose_source_unthreaded(scene, tmp_path) -> None:
    from sb3_maddpg.deploy.testing import FrameSequence
    from sb3_maddpg.deploy.tracking import CameraPoseSource

    truths = [jittered_poses(s) for s in (10, 11)]
    del truths[1][2]  # robot 2 missed in the second frame
    frames = [render_robots(scene, t, seed=i, bgr=True) for i, t in enumerate(truths)]
    capture = FrameSequence(frames)
    ticks = iter([10.0, 10.5, 11.0])
    path = scene["calibration"].save(tmp_path / "calibration.json")
    source = CameraPoseSource.from_config(
        capture,
        path,
        TAG_SIZE,
        TAG_HEIGHT,
        {i: f"vector-{i}" for i in ROBOT_POSES},
        detector=scene["detector"],
        threaded=False,
        clock=lambda: next(ticks),
    )
    assert isinstance(source, PoseSource)
    with source:
        for expected_time, truth in zip((10.0, 10.5), truths, strict=True):
            frame = source.read(timeout=1.0)
            assert isinstance(frame, PoseFrame) and frame.timestamp == expected_time
            assert set(frame.poses) == set(truth)
            for tag_id, pose in frame.poses.items():
                assert pose_errors(pose, truth[tag_id])[0] < POS_TOL
        assert source.read(timeout=0.1) is None  # end of the stream
        stats = source.stats
        assert (stats.frames_captured, stats.frames_processed, stats.capture_failures) == (2, 2, 1)
        assert "delivered no frame" in stats.last_error
    assert capture.released
    source.close()  # idempotent
    with pytest.raises(RuntimeError, match="after close"):
        source.read(timeout=0.1)


class QueueCapture:
    """A capture whose frames the test pushes; ``read`` blocks like a camera waiting for the next frame."""

    def __init__(self) -> None:
        self.frames: queue.Queue = queue.Queue()
        self.delivered_at: list[float] = []
        self.released = threading.Event()

    def read(self):
        try:
            frame = self.frames.get(timeout=0.02)
        except queue.Empty:
            return False, None
        self.delivered_at.append(time.monotonic())
        return True, frame

    def release(self) -> None:
        self.released.set()


def test_camera_pose_source_threaded_returns_the_newest_frame(scene) -> None:
    from sb3_maddpg.deploy.tracking import CameraPoseSource

    truth_a, truth_b = jittered_poses(20), jittered_poses(21)
    del truth_b[6]
    frame_a, frame_b = render_robots(scene, truth_a, seed=20), render_robots(scene, truth_b, seed=21)
    capture = QueueCapture()
    robots = robot_tags_from_ids(list(ROBOT_POSES), TAG_SIZE, TAG_HEIGHT)
    source = CameraPoseSource(capture, scene["calibration"], robots, scene["detector"], retry_interval=0.0)
    try:
        start = time.monotonic()
        assert source.read(timeout=0.2) is None  # no frame came
        assert 0.19 <= time.monotonic() - start < 1.0

        capture.frames.put(frame_a)
        frame = source.read(timeout=2.0)
        assert frame is not None and set(frame.poses) == set(truth_a)
        assert frame.timestamp == pytest.approx(capture.delivered_at[0], abs=0.02)  # stamped at capture

        capture.frames.put(frame_a)
        capture.frames.put(frame_b)
        deadline = time.monotonic() + 2.0
        while source.stats.frames_captured < 3 and time.monotonic() < deadline:
            time.sleep(0.005)
        frame = source.read(timeout=2.0)
        assert frame is not None and set(frame.poses) == set(truth_b)  # the newest, robot 6 absent
        assert frame.timestamp == pytest.approx(capture.delivered_at[2], abs=0.02)
        assert source.read(timeout=0.05) is None  # nothing new since
        stats = source.stats
        assert (stats.frames_captured, stats.frames_returned, stats.frames_skipped) == (3, 2, 1)
        assert stats.frames_processed in (2, 3)  # the detector may or may not have taken the older one
        assert 0 < stats.last_detection_time <= stats.max_detection_time
        assert stats.capture_failures > 0  # the empty reads in between
    finally:
        source.close()
    assert capture.released.is_set()
    assert not any(thread.is_alive() for thread in threading.enumerate() if thread.name.startswith("CameraPose"))


def test_camera_pose_source_rejects_a_non_capture(scene) -> None:
    from sb3_maddpg.deploy.tracking import CameraPoseSource

    with pytest.raises(TypeError, match="object with read"):
        CameraPoseSource(object(), scene["calibration"], [RobotTag(1, TAG_SIZE)], scene["detector"])
