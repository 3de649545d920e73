"""The two hardware seams of the deploy layer, shared by real and simulated implementations.

Modelled on Robotarium's ``rps`` split: one interface that both the simulated fleet and the real
testbed implement, so the control loop (:mod:`sb3_maddpg.deploy.runner`) cannot tell them apart.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np


@dataclass(frozen=True)
class PoseFrame:
    """Poses of every tracked robot seen in one camera frame.

    :param timestamp: ``time.monotonic()`` seconds at which the frame was captured (not processed).
    :param poses: tag id -> ``np.array([x, y, yaw])`` in arena coordinates (metres, radians in [-pi, pi)).
        A robot whose tag was not detected in this frame is absent.
    :param detection_time: seconds the tag detector spent on this frame (0 for a source without a
        detector). The control loop stops the fleet when it exceeds the control period: such a detector
        cannot keep the poses fresh.
    """

    timestamp: float
    poses: Mapping[int, np.ndarray] = field(default_factory=dict)
    detection_time: float = 0.0


@runtime_checkable
class PoseSource(Protocol):
    """Anything that reports robot poses: an overhead camera, a motion-capture system, a simulation."""

    def read(self, timeout: float) -> PoseFrame | None:
        """The newest frame not returned before, waiting at most ``timeout`` s; ``None`` if none came.

        The control loop calls this between ticks; a source must return within ``timeout`` (do slow work
        such as tag detection in a thread of its own), or the loop's ticks start late.
        """
        ...

    def close(self) -> None:
        """Release the device. Idempotent."""
        ...


@dataclass(frozen=True)
class RobotHealth:
    """What a backend knows about one robot.

    :param connected: the link to the robot is up.
    :param has_control: the SDK holds behaviour control (the robot obeys wheel commands).
    :param battery_volts: last battery reading, ``None`` if unknown.
    :param battery_low: the robot reports a low battery.
    :param last_error: text of the last error seen on this robot, ``None`` if none.
    """

    connected: bool
    has_control: bool
    battery_volts: float | None = None
    battery_low: bool = False
    last_error: str | None = None

    @property
    def ok(self) -> bool:
        """Safe to drive."""
        return self.connected and self.has_control and not self.battery_low


class FleetError(RuntimeError):
    """A robot command failed (timeout, disconnect, lost control, SDK exception).

    :param message: what went wrong.
    :param robot: name of the robot concerned, ``None`` when the whole fleet is affected.
    """

    def __init__(self, message: str, robot: str | None = None) -> None:
        super().__init__(message if robot is None else f"{robot}: {message}")
        self.robot = robot


@runtime_checkable
class FleetBackend(Protocol):
    """A set of differential-drive robots addressed by name.

    Tread speeds are in mm/s, ``(left, right)``. A robot keeps its last tread speeds until told otherwise
    (as a Vector does), which is why ``stop_all`` must always reach it.
    """

    @property
    def robot_names(self) -> tuple[str, ...]:
        """Names of the robots, in the order the controller uses them."""
        ...

    def connect(self, timeout: float) -> None:
        """Connect to every robot and take control; raise :class:`FleetError` on failure."""
        ...

    def send(self, treads: Mapping[str, tuple[float, float]], timeout: float) -> None:
        """Set tread speeds of the named robots, all within ``timeout`` s; raise :class:`FleetError`."""
        ...

    def stop_all(self) -> dict[str, str]:
        """Send a stop to every robot, healthy or not. Never raises.

        :return: robot name -> why its stop was not confirmed (unreachable, no reply, control lost), for
            every robot that may still be moving; empty when every robot confirmed its stop.
        """
        ...

    def health(self) -> Mapping[str, RobotHealth]:
        """Current health of every robot."""
        ...

    def close(self) -> None:
        """Stop, release control and disconnect. Idempotent; never raises."""
        ...
