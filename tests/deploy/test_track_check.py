"""``deploy --track-only``: the tracking check with robots connected but not driven (fakes)."""

from __future__ import annotations

import re

import numpy as np
import pytest
from fake_camera import EXTRINSICS, IDLE, INTRINSICS, PacedCapture, SleepingDetector, require_a_steady_wall_clock

from sb3_maddpg.deploy.calibration import FloorCalibration
from sb3_maddpg.deploy.clock import MonotonicClock
from sb3_maddpg.deploy.fleet_config import build_simulated_fleet, fleet_config_from_dict
from sb3_maddpg.deploy.track_check import run_track_check

pytest.importorskip("cv2")

NAMES = ("p0", "p1", "p2")


def make_config(tag_size: float, radius: float = 1.0):
    robots = [{"name": n, "tag_id": i + 1, "role": "pursuer"} for i, n in enumerate(NAMES)]
    robots.append({"name": "e", "tag_id": 0, "role": "evader", "evader_mode": "tracked"})
    data = {
        "robots": robots,
        "arena": {"radius": radius},
        "control": {"rate": 10},
        "camera": {"tag_size": tag_size},
        "simulation": {"preset": "ideal"},
    }
    return fleet_config_from_dict(data)


def check(config, detection_time=0.01, duration=1.0, missing=()):
    from sb3_maddpg.deploy.tracking import CameraPoseSource, robot_tags_from_ids

    require_a_steady_wall_clock()
    detector = SleepingDetector(detection_time, tag_size=config.camera.tag_size)
    detector.detections = [d for d in detector.detections if d.tag_id not in missing]
    robots = robot_tags_from_ids(range(4), config.camera.tag_size, config.camera.tag_height)
    source = CameraPoseSource(PacedCapture(30.0), FloorCalibration(INTRINSICS, EXTRINSICS), robots, detector)
    fleet = build_simulated_fleet(config, clock=MonotonicClock())
    fleet.reset(IDLE)
    lines: list[str] = []
    report = run_track_check(config, source, fleet, duration, out=lines.append, report_every=0.5)
    return report, fleet, "\n".join(lines)


def test_a_trackable_arena_is_reported_as_such_and_nothing_drives():
    report, fleet, text = check(make_config(tag_size=0.15))
    assert report.trackable, report.problems
    assert 20 <= report.frame_rate <= 32
    assert all(r.seen >= 0.9 * report.frames for r in report.robots)
    p0 = report.robots[0]
    np.testing.assert_allclose(p0.pose[:2], IDLE["p0"][:2], atol=1e-6)
    assert p0.tag_pixels == pytest.approx(400 * 0.15 / (2.5 - 0.07), rel=0.02)  # f * size / depth
    assert "CAN be tracked" in text and "p0" in text and "px" in text and "fps" in text and "detection" in text
    assert all(r.stop or (r.left == 0 and r.right == 0) for r in fleet.command_log)  # connected, not driven


def test_small_tags_a_slow_detector_and_a_hidden_robot_are_named():
    report, _, text = check(make_config(tag_size=0.05), detection_time=0.15, missing=(2,))
    assert not report.trackable
    joined = " | ".join(report.problems)
    assert "tag is 8.2 px, below camera.min_tag_pixels 22" in joined
    # a sleeping fake detector: 0.15 s and whatever a loaded machine adds to the sleep
    assert re.search(r"detection took up to 0\.(1[5-9]|[2-9])\d* s", joined) and "control period 0.100 s" in joined
    assert "p1 was seen in 0 of" in joined
    assert "CANNOT be tracked" in text
