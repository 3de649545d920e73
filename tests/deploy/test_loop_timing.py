"""The control loop keeps its period whatever the camera and the tag detector do.

Every driven robot must receive a command or a stop at least once per ``period x (1 + max_tick_overrun)``
from the first tick to the end of the episode, with a camera at 30 or 60 fps and a detector taking 10, 50
or 150 ms a frame; when that budget cannot be met the episode ends with every robot stopped. Two set-ups:

- a simulated clock on which the detector runs in the control loop's own thread (its time is charged to
  the clock, as ``CameraPoseSource(threaded=False)`` would charge it), and
- the wall clock with the real :class:`~sb3_maddpg.deploy.tracking.CameraPoseSource` (capture and
  detection threads) over a paced fake capture and a fake detector that sleeps.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fake_camera import (
    EXTRINSICS,
    IDLE,
    INTRINSICS,
    TAG_HEIGHT,
    TAG_SIZE,
    PacedCapture,
    SleepingDetector,
    require_a_steady_wall_clock,
)

from sb3_maddpg.deploy.calibration import FloorCalibration
from sb3_maddpg.deploy.clock import MonotonicClock, VirtualClock
from sb3_maddpg.deploy.fleet_config import FleetConfig, build_simulated_fleet, fleet_config_from_dict
from sb3_maddpg.deploy.interfaces import PoseFrame
from sb3_maddpg.deploy.runner import DeployRunner
from sb3_maddpg.deploy.simulated import SimulatedFleet

EPS = 1e-9
NAMES = ("p0", "p1", "p2")
PERIOD = 0.1  # control.rate 10 Hz: detection at 150 ms is slower than the period, 10 and 50 ms are not
DETECTION_TIMES = (0.010, 0.050, 0.150)


def make_config(**safety: float) -> FleetConfig:
    robots = [{"name": n, "tag_id": i + 1, "role": "pursuer"} for i, n in enumerate(NAMES)]
    robots.append({"name": "e", "tag_id": 0, "role": "evader", "evader_mode": "tracked"})
    data = {
        "robots": robots,
        "arena": {"radius": 1.0},
        "control": {"rate": 1.0 / PERIOD},
        "simulation": {"preset": "ideal"},
        "safety": safety,
    }
    return fleet_config_from_dict(data)


class CirclePolicy:
    """Every pursuer turns at full rate (circles in place)."""

    name = "circle"
    observation = None

    def check_pursuer_count(self, n_pursuers):
        pass

    def act(self, observations, pursuer_poses, evader_pose, config):
        return np.ones(pursuer_poses.shape[:2])


def assert_commanded_every_period(fleet: SimulatedFleet, result, episode_end: float, budget: float) -> None:
    """Each robot's commands and stops, from the episode's start (its first tick is due then) to
    ``episode_end``, are at most ``budget`` apart, and the last one is a stop."""
    names = NAMES
    start = float(result.log["deploy_clock_start"])
    for name in names:
        times = [r.time for r in fleet.command_log if r.robot == name and r.time >= start - EPS]
        assert times, f"{name} received nothing"
        gaps = np.diff([start, *times, episode_end])
        assert gaps.max() <= budget + EPS, f"{name}: {gaps.max():.3f} s without a command (budget {budget:.3f} s)"
    for name in names:
        last = [r for r in fleet.command_log if r.robot == name][-1]
        assert last.stop, f"{name}: the episode did not end with a stop"


def assert_never_driven(fleet: SimulatedFleet) -> None:
    """No robot got a non-zero tread command, and every one was sent a stop."""
    assert all(r.stop or (r.left == 0 and r.right == 0) for r in fleet.command_log)
    assert {r.robot for r in fleet.command_log if r.stop} >= set(NAMES)


# --- a simulated clock that also advances for detection -----------------------------------------------
class SlowDetectorCamera:
    """A :class:`~sb3_maddpg.deploy.interfaces.PoseSource` on a :class:`VirtualClock`: a camera at ``fps``
    whose detector runs in the caller's thread and costs ``detection_time`` seconds of clock time per frame.

    Poses are the fleet's true poses. No frame is captured after ``stop_after`` (clock time), so a loop that
    never lets go of the camera ends eventually instead of hanging the test.
    """

    def __init__(self, clock: VirtualClock, fleet: SimulatedFleet, fps: float, detection_time: float) -> None:
        self.clock, self.fleet, self.fps, self.detection_time = clock, fleet, fps, detection_time
        self.stop_after = clock.now() + 8.0
        self.last_capture = -math.inf
        self.reads = 0

    def _newest_capture(self, now: float) -> float:
        return min(math.floor(now * self.fps + 1e-9) / self.fps, self.stop_after)

    def read(self, timeout: float) -> PoseFrame | None:
        self.reads += 1
        deadline = self.clock.now() + max(timeout, 0.0)
        while self._newest_capture(self.clock.now()) <= self.last_capture:
            now = self.clock.now()
            if now >= deadline or now >= self.stop_after:
                return None
            next_capture = (math.floor(now * self.fps + 1e-9) + 1) / self.fps
            self.clock.sleep(min(deadline, next_capture) - now)
        self.last_capture = self._newest_capture(self.clock.now())
        tags = self.fleet.tag_ids
        poses = {tags[name]: pose for name, pose in self.fleet.true_poses().items()}
        self.clock.advance(self.detection_time)  # the detection, in this thread
        return PoseFrame(self.last_capture, poses, detection_time=self.detection_time)

    def close(self) -> None:
        pass


@pytest.mark.parametrize("fps", [30.0, 60.0])
@pytest.mark.parametrize("detection_time", DETECTION_TIMES)
def test_a_detector_in_the_loop_thread_never_starves_the_robots(fps, detection_time):
    config = make_config()
    clock = VirtualClock()
    fleet = build_simulated_fleet(config, clock=clock)
    fleet.reset(IDLE)
    camera = SlowDetectorCamera(clock, fleet, fps, detection_time)
    with DeployRunner(config, CirclePolicy(), camera, fleet, clock=clock) as runner:
        result = runner.run_episode(max_steps=30)
        episode_end = clock.now()
    assert camera.reads <= 30 * 64 + 64  # bounded work per tick
    if detection_time > PERIOD:  # refused before driving: the tracker cannot keep up
        assert result.status == "aborted" and result.event_kinds() == ["slow_detector"]
        assert "0.150 s > control period 0.100 s" in result.events[0].message
        assert_never_driven(fleet)
        return
    assert_commanded_every_period(fleet, result, episode_end, PERIOD * (1.0 + config.safety.max_tick_overrun))
    if detection_time > PERIOD * config.safety.max_tick_overrun:  # ticks start too late: a safe stop
        assert result.status == "aborted" and result.event_kinds()[-1] == "tick_overrun"
        assert "started" in result.events[-1].message
    else:
        assert result.status == "timeout" and result.steps == 30


# --- the wall clock and the real CameraPoseSource -------------------------------------------------------
@pytest.mark.timeout(60)
@pytest.mark.parametrize("fps", [30.0, 60.0])
@pytest.mark.parametrize("detection_time", DETECTION_TIMES)
def test_camera_pose_source_never_starves_the_robots_on_the_wall_clock(fps, detection_time):
    pytest.importorskip("cv2")
    require_a_steady_wall_clock()
    from sb3_maddpg.deploy.tracking import CameraPoseSource, robot_tags_from_ids

    config = make_config(max_tick_overrun=0.5)  # room for a loaded test machine's scheduling
    clock = MonotonicClock()
    fleet = build_simulated_fleet(config, clock=clock)
    fleet.reset(IDLE)
    calibration = FloorCalibration(INTRINSICS, EXTRINSICS)
    robots = robot_tags_from_ids(range(4), TAG_SIZE, TAG_HEIGHT)
    source = CameraPoseSource(PacedCapture(fps), calibration, robots, SleepingDetector(detection_time))
    with DeployRunner(config, CirclePolicy(), source, fleet, clock=clock, handle_signals=False) as runner:
        result = runner.run_episode(max_steps=15)
        episode_end = clock.now()
        stats = source.stats
    if detection_time > PERIOD:
        assert result.status == "aborted" and result.event_kinds() == ["slow_detector"]
        assert_never_driven(fleet)
        return
    assert_commanded_every_period(fleet, result, episode_end, PERIOD * (1.0 + config.safety.max_tick_overrun))
    assert result.status == "timeout", result.events
    if detection_time > 1.0 / fps:  # the detector is slower than the camera: stale frames dropped
        assert stats.frames_skipped > 0
    ages = result.log["deploy_pose_age"][:, :3]
    assert np.nanmax(ages) <= detection_time + 2.0 / fps + PERIOD  # never a backlog of old frames


@pytest.mark.timeout(60)
def test_a_detector_that_becomes_slow_stops_the_fleet_within_the_budget():
    """A detector in the loop's thread could hold the loop for its whole detection; off it, the robots keep
    their period while it is slow, and its first slow frame stops them."""
    pytest.importorskip("cv2")
    require_a_steady_wall_clock()
    from sb3_maddpg.deploy.tracking import CameraPoseSource, robot_tags_from_ids

    config = make_config(max_tick_overrun=0.5)
    clock = MonotonicClock()
    fleet = build_simulated_fleet(config, clock=clock)
    fleet.reset(IDLE)
    detector = SleepingDetector(0.010)
    robots = robot_tags_from_ids(range(4), TAG_SIZE, TAG_HEIGHT)
    source = CameraPoseSource(PacedCapture(30.0), FloorCalibration(INTRINSICS, EXTRINSICS), robots, detector)

    class SlowsDown(CirclePolicy):
        calls = 0

        def act(self, *args):
            self.calls += 1
            if self.calls == 5:
                detector.detection_time = 0.150  # e.g. the lights changed and the detector sees noise
            return super().act(*args)

    with DeployRunner(config, SlowsDown(), source, fleet, clock=clock, handle_signals=False) as runner:
        result = runner.run_episode(max_steps=30)
        episode_end = clock.now()
    assert result.status == "aborted" and result.event_kinds()[-1] == "slow_detector", result.events
    assert 5 <= result.steps <= 8
    assert_commanded_every_period(fleet, result, episode_end, PERIOD * (1.0 + config.safety.max_tick_overrun))
