"""A fake overhead camera for the deploy tests: a paced capture and a detector that sleeps.

The four robots' tags (``e`` = tag 0, ``p0..p2`` = tags 1-3) sit at :data:`IDLE`, seen by a 640x480
camera 2.5 m above the floor looking straight down.
"""

from __future__ import annotations

import time

import numpy as np

from sb3_maddpg.deploy.camera_model import CameraExtrinsics, CameraIntrinsics, project_points, tag_corners_world
from sb3_maddpg.deploy.detector import TagDetection

NAMES = ("p0", "p1", "p2")
#: far apart and circling in place
IDLE = {"p0": (0.6, 0.0, 0.0), "p1": (-0.3, 0.5, 0.0), "p2": (-0.3, -0.5, 0.0), "e": (0.0, 0.0, 0.0)}
INTRINSICS = CameraIntrinsics.pinhole((640, 480), 400.0)
EXTRINSICS = CameraExtrinsics.look_at([0.0, 0.0, 2.5], [0.0, 0.0, 0.0])
TAG_SIZE, TAG_HEIGHT = 0.05, 0.07


class PacedCapture:
    """A fake ``cv2.VideoCapture`` delivering a blank frame every ``1 / fps`` s, for ``duration`` s."""

    def __init__(self, fps: float, duration: float = 4.0) -> None:
        self.period = 1.0 / fps
        self.start = time.monotonic()
        self.duration = duration
        self.next = self.start
        self.image = np.zeros((480, 640), np.uint8)

    def read(self):
        now = time.monotonic()
        if now - self.start > self.duration:
            time.sleep(0.01)
            return False, None
        if self.next > now:
            time.sleep(self.next - now)
        self.next = max(self.next + self.period, time.monotonic() - self.period)
        return True, self.image


class SleepingDetector:
    """A fake detector: ``detection_time`` s of sleep, then every robot's tag where ``IDLE`` puts it."""

    def __init__(self, detection_time: float, tag_size: float = TAG_SIZE) -> None:
        self.detection_time = detection_time
        self.detections = []
        for tag_id, name in enumerate(("e", *NAMES)):
            x, y, yaw = IDLE[name]
            pixels = project_points(tag_corners_world(x, y, yaw, tag_size, TAG_HEIGHT), INTRINSICS, EXTRINSICS)
            self.detections.append(TagDetection(tag_id, pixels))

    def detect(self, image):
        time.sleep(self.detection_time)
        return list(self.detections)


def require_a_steady_wall_clock(samples: int = 20, slack: float = 0.03) -> None:
    """Skip a wall-clock timing test when this machine cannot wake a sleeping thread on time.

    On a machine saturated by other work (the tests run at idle priority beside training runs) a 10 ms
    sleep can last seconds; a test of the control loop's period would then measure the scheduler.
    """
    import pytest

    worst = 0.0
    for _ in range(samples):
        start = time.monotonic()
        time.sleep(0.01)
        worst = max(worst, time.monotonic() - start - 0.01)
    if worst > slack:
        pytest.skip(f"the wall clock is not steady here: a 10 ms sleep overshot by {worst * 1000:.0f} ms")
