"""The tracking check (``sb3-maddpg deploy --fleet fleet.yaml --track-only``): robots connected, not driven.

For a few seconds it reads the camera as the control loop would and prints, about once a second, every
robot's tracked position, its tag's size in pixels, the detection time and the frame rate; at the end it
says plainly whether the configured arena can be tracked, and if not, why.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from sb3_maddpg.deploy.clock import Clock, MonotonicClock
from sb3_maddpg.deploy.fleet_config import FleetConfig, tag_budget
from sb3_maddpg.deploy.interfaces import FleetBackend, PoseSource

#: A robot must be seen in at least this fraction of the frames.
MIN_SEEN_FRACTION = 0.9


@dataclass
class RobotTrack:
    """What the check saw of one robot.

    :param name: the robot's name.
    :param seen: frames in which its tag was detected.
    :param pose: its latest tracked pose ``(x, y, yaw)``, NaN if never seen.
    :param tag_pixels: its tag's edge in the latest frame that showed it, pixels (``None``: the source
        does not report it, e.g. the simulated fleet).
    """

    name: str
    seen: int = 0
    pose: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    tag_pixels: float | None = None


@dataclass
class TrackReport:
    """The outcome of :func:`run_track_check`.

    :param duration: seconds the camera was read.
    :param frames: frames received.
    :param max_detection_time: the longest detection of a frame, seconds.
    :param robots: per robot, in the fleet YAML's order.
    :param problems: why the arena cannot be tracked, one sentence each; empty when it can.
    """

    duration: float
    frames: int
    max_detection_time: float
    robots: list[RobotTrack]
    problems: list[str]

    @property
    def frame_rate(self) -> float:
        """Frames received per second."""
        return self.frames / self.duration if self.duration > 0 else 0.0

    @property
    def trackable(self) -> bool:
        """No problem was found."""
        return not self.problems


def _robot_line(robot: RobotTrack, frames: int) -> str:
    x, y, yaw = robot.pose
    where = "not seen" if math.isnan(x) else f"x {x:+.3f} m, y {y:+.3f} m, yaw {math.degrees(yaw):+6.1f} deg"
    pixels = "" if robot.tag_pixels is None else f", tag {robot.tag_pixels:.1f} px"
    return f"  {robot.name:<12} {where}{pixels}, seen in {robot.seen}/{frames} frames"


def run_track_check(
    config: FleetConfig,
    source: PoseSource,
    backend: FleetBackend,
    duration: float = 10.0,
    clock: Clock | None = None,
    out: Callable[[str], None] = print,
    report_every: float = 1.0,
) -> TrackReport:
    """Connect the robots (no command is sent but stops), read the camera for ``duration`` s, report.

    :param config: the fleet configuration (robots, arena, camera, control period).
    :param source: the pose source (the camera); closed at the end.
    :param backend: the robots; connected so that their health is known, stopped and closed at the end.
    :param duration: seconds to read the camera.
    :param clock: time source (the wall clock by default).
    :param out: where the lines go.
    :param report_every: seconds between two progress reports.
    """
    clock = MonotonicClock() if clock is None else clock
    robots = [RobotTrack(r.name) for r in config.robots]
    by_tag = {r.tag_id: robots[i] for i, r in enumerate(config.robots)}
    period = config.control_period
    frames, max_detection = 0, 0.0
    try:
        backend.connect(config.connect_timeout)
        backend.stop_all()
        start = next_report = clock.now()
        while (now := clock.now()) - start < duration:
            frame = source.read(timeout=min(report_every, start + duration - now))
            if frame is not None:
                frames += 1
                max_detection = max(max_detection, frame.detection_time)
                pixels = getattr(getattr(source, "tracker", None), "tag_pixels", {})
                for tag, pose in frame.poses.items():
                    if (robot := by_tag.get(int(tag))) is not None:
                        robot.seen += 1
                        robot.pose = np.asarray(pose, dtype=float)
                        robot.tag_pixels = pixels.get(int(tag), robot.tag_pixels)
            if clock.now() >= next_report:
                next_report += report_every
                elapsed = max(clock.now() - start, 1e-9)
                out(f"{elapsed:5.1f} s: {frames / elapsed:.1f} fps, detection up to {max_detection * 1000:.0f} ms")
                for robot in robots:
                    out(_robot_line(robot, frames))
        elapsed = clock.now() - start
        health = backend.health()
    finally:
        backend.stop_all()
        backend.close()
        if source is not backend:
            source.close()
    report = TrackReport(elapsed, frames, max_detection, robots, [])
    report.problems = _problems(config, report, period, health)
    out(f"{report.frame_rate:.1f} fps over {elapsed:.1f} s, detection up to {max_detection * 1000:.0f} ms")
    for robot in robots:
        out(_robot_line(robot, frames))
    refused = getattr(source, "refused_settings", [])
    if refused:  # exposure or focus locking is not supported by every camera and backend
        out(f"note: the camera refused the settings {refused} (camera.fps / exposure / focus)")
    if report.trackable:
        out(f"the configured arena (radius {config.arena_radius} m) CAN be tracked")
    else:
        out(f"the configured arena (radius {config.arena_radius} m) CANNOT be tracked:")
        for problem in report.problems:
            out(f"  - {problem}")
    return report


def _problems(config: FleetConfig, report: TrackReport, period: float, health: dict) -> list[str]:
    problems = []
    if report.frame_rate < 1.0 / period:
        problems.append(
            f"the camera delivered {report.frame_rate:.1f} frames/s, fewer than the {1.0 / period:.1f} control ticks/s"
        )
    if report.max_detection_time > period:
        problems.append(
            f"tag detection took up to {report.max_detection_time:.3f} s, more than the control period "
            f"{period:.3f} s: lower the resolution or raise camera.decimate"
        )
    minimum = config.camera.min_tag_pixels
    centre = np.asarray(config.arena_centre)
    for robot in report.robots:
        if robot.seen < MIN_SEEN_FRACTION * max(report.frames, 1):
            problems.append(f"{robot.name} was seen in {robot.seen} of {report.frames} frames (needs 90%)")
        if robot.tag_pixels is not None and robot.tag_pixels < minimum:
            problems.append(f"{robot.name}'s tag is {robot.tag_pixels:.1f} px, below camera.min_tag_pixels {minimum:g}")
        if not math.isnan(robot.pose[0]) and np.hypot(*(robot.pose[:2] - centre)) > config.arena_radius:
            problems.append(f"{robot.name} is outside the arena (radius {config.arena_radius} m)")
    for robot in config.driven_robots:
        h = health.get(robot.name)
        if h is None or not h.ok:
            problems.append(f"{robot.name} is not ready to drive ({h})")
    budget = tag_budget(config)
    if budget is not None:
        problems += budget.problems(config.camera.tag_size, minimum)
    return problems
