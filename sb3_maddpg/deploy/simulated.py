"""A simulated fleet of differential-drive robots under an overhead camera: the sim-to-real bench.

:class:`SimulatedFleet` implements both :class:`~sb3_maddpg.deploy.interfaces.PoseSource` and
:class:`~sb3_maddpg.deploy.interfaces.FleetBackend`, so :class:`~sb3_maddpg.deploy.runner.DeployRunner`
drives it exactly as it drives real Vectors under a real camera. It models what separates the real
testbed from the simulator: tracking noise, camera latency and jitter, dropped frames and missed tags,
command latency, the tread speed limit, tread slip (robots turn less than their treads say) and speed
errors, battery drain, and injected faults (disconnect, SDK exception, control lost, hang, slow link,
occluded tag, frozen camera, low battery). Physics is exact arc integration of the held tread speeds
between events (commands arriving, frames captured); time comes from a shared :class:`Clock`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from pursuit_evasion.geometry import wrap_angle
from sb3_maddpg.deploy.clock import Clock, VirtualClock
from sb3_maddpg.deploy.drive import DriveLimits, integrate_treads, validate_treads
from sb3_maddpg.deploy.interfaces import FleetError, PoseFrame, RobotHealth

FAULT_KINDS: tuple[str, ...] = (
    "disconnect",  # link down: commands raise, health.connected False; the robot keeps its last treads
    "sdk_exception",  # every command to the robot raises (an SDK error)
    "control_lost",  # behaviour control taken back: commands raise, the robot's own behaviour stops it
    "hang",  # commands block until their timeout, then raise; stops do not reach the robot
    "slow",  # commands take ``delay`` seconds, then succeed (a congested link)
    "occluded",  # the robot's tag is not detected by the camera
    "camera_freeze",  # the camera delivers no frames at all (robot = None)
    "battery_low",  # the robot reports a low battery
)


@dataclass(frozen=True)
class Fault:
    """A fault injected into a :class:`SimulatedFleet`.

    :param kind: one of :data:`FAULT_KINDS`.
    :param robot: robot name it affects; ``None`` for all robots (required for ``camera_freeze``).
    :param start: seconds after the fleet's last :meth:`SimulatedFleet.reset` at which it begins.
    :param duration: how long it lasts, seconds (``inf``: until the end of the episode).
    :param delay: for ``slow``: how long each command takes, seconds.
    """

    kind: str
    robot: str | None = None
    start: float = 0.0
    duration: float = math.inf
    delay: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in FAULT_KINDS:
            raise ValueError(f"unknown fault kind {self.kind!r}; expected one of {list(FAULT_KINDS)}")
        if not (math.isfinite(self.start) and self.start >= 0):
            raise ValueError(f"Fault.start must be a finite number >= 0, got {self.start!r}")
        if not self.duration > 0:
            raise ValueError(f"Fault.duration must be > 0, got {self.duration!r}")
        if not (math.isfinite(self.delay) and self.delay >= 0):
            raise ValueError(f"Fault.delay must be a finite number >= 0, got {self.delay!r}")

    def active(self, elapsed: float, robot: str | None) -> bool:
        """Whether the fault is in effect at ``elapsed`` seconds for ``robot``."""
        hits = self.robot is None or robot is None or self.robot == robot
        return hits and self.start <= elapsed < self.start + self.duration


@dataclass(frozen=True)
class SimulationParams:
    """Imperfections of the simulated testbed (all zero: a perfect camera and perfect robots).

    :param camera_fps: camera frame rate, Hz.
    :param position_noise: standard deviation of the tracked x and y, metres.
    :param yaw_noise: standard deviation of the tracked yaw, radians.
    :param tracking_latency: capture-to-delivery delay of every frame, seconds.
    :param latency_jitter: extra delay drawn uniformly in ``[0, latency_jitter]`` per frame, seconds.
    :param drop_rate: probability that a whole frame is lost.
    :param miss_rate: probability that one robot's tag is missed in a delivered frame.
    :param command_latency: send-to-wheels delay of every command, seconds.
    :param wheel_slip: fraction of the kinematic turn rate lost to tread slip (0 = none).
    :param speed_error: standard deviation of each robot's tread speed gain (drawn once per robot).
    :param battery_volts: battery voltage at start, volts.
    :param battery_drain: voltage lost per second of driving, volts/s.
    :param battery_low_volts: the robot reports ``battery_low`` below this voltage.
    :param wall_radius: radius of a physical wall around the arena centre that robots cannot cross
        (they slide along it); ``None``: no wall, robots can leave.
    :param wall_centre: centre of that wall in the tracking frame, metres.
    """

    camera_fps: float = 30.0
    position_noise: float = 0.0
    yaw_noise: float = 0.0
    tracking_latency: float = 0.0
    latency_jitter: float = 0.0
    drop_rate: float = 0.0
    miss_rate: float = 0.0
    command_latency: float = 0.0
    wheel_slip: float = 0.0
    speed_error: float = 0.0
    battery_volts: float = 4.1
    battery_drain: float = 0.0
    battery_low_volts: float = 3.6
    wall_radius: float | None = None
    wall_centre: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.camera_fps) and self.camera_fps > 0):
            raise ValueError(f"camera_fps must be a finite number > 0, got {self.camera_fps!r}")
        for name in (
            "position_noise",
            "yaw_noise",
            "tracking_latency",
            "latency_jitter",
            "command_latency",
            "speed_error",
            "battery_drain",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        for name in ("drop_rate", "miss_rate", "wheel_slip"):
            value = getattr(self, name)
            if not (0.0 <= value < 1.0):
                raise ValueError(f"{name} must be in [0, 1), got {value!r}")
        if self.wall_radius is not None and not (math.isfinite(self.wall_radius) and self.wall_radius > 0):
            raise ValueError(f"wall_radius must be None or a finite number > 0, got {self.wall_radius!r}")

    @classmethod
    def realistic(cls, **overrides: float) -> SimulationParams:
        """A plausible lab: 30 fps camera, 2 mm / 1 deg noise, 80 ms camera + 30 ms command latency with
        20 ms jitter, 2% dropped frames, 2% missed tags, 15% turn slip, 3% speed error."""
        values: dict = dict(
            camera_fps=30.0,
            position_noise=0.002,
            yaw_noise=math.radians(1.0),
            tracking_latency=0.08,
            latency_jitter=0.02,
            drop_rate=0.02,
            miss_rate=0.02,
            command_latency=0.03,
            wheel_slip=0.15,
            speed_error=0.03,
        )
        values.update(overrides)
        return cls(**values)


@dataclass(frozen=True)
class SimRobot:
    """One simulated robot.

    :param name: robot name (the key of tread commands and health).
    :param tag_id: id of the AprilTag on it (the key of its pose in a :class:`PoseFrame`).
    :param pose: initial pose (x, y, yaw) in the tracking frame, metres and radians.
    """

    name: str
    tag_id: int
    pose: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class CommandRecord:
    """One tread command as the fleet received it (for tests and logs).

    :param time: clock time at which the command left the link (the ``send`` or ``stop_all`` call, after
        any ``slow`` or ``hang`` delay); the robot applies it ``command_latency`` later.
    :param robot: robot name.
    :param left: left tread speed, mm/s.
    :param right: right tread speed, mm/s.
    :param delivered: whether it reaches the robot (False when the robot is unreachable).
    :param stop: it came from ``stop_all``.
    """

    time: float
    robot: str
    left: float
    right: float
    delivered: bool
    stop: bool = False


@dataclass
class _PendingFrame:
    available: float
    frame: PoseFrame


@dataclass
class _State:
    poses: np.ndarray
    treads: np.ndarray
    battery: np.ndarray
    t: float
    t_reset: float
    next_frame: float
    pending_commands: list[tuple[float, np.ndarray, np.ndarray]] = field(default_factory=list)
    frames: list[_PendingFrame] = field(default_factory=list)
    last_returned: float = -math.inf


class SimulatedFleet:
    """Differential-drive robots under a simulated camera; a ``PoseSource`` and a ``FleetBackend``.

    :param robots: the robots (names and tag ids unique).
    :param params: the testbed's imperfections.
    :param limits: tread geometry and limits (commands beyond the tread limit are refused with
        ``ValueError``, as ``VectorFleet`` refuses them).
    :param clock: the time source shared with the runner (a :class:`VirtualClock` by default).
    :param seed: seed of the fleet's ``numpy.random.Generator`` (noise, drops, speed errors).
    :param faults: faults to inject (see :class:`Fault`); more with :meth:`inject`.
    """

    def __init__(
        self,
        robots: Sequence[SimRobot],
        params: SimulationParams | None = None,
        limits: DriveLimits | None = None,
        clock: Clock | None = None,
        seed: int | None = None,
        faults: Sequence[Fault] = (),
    ) -> None:
        if len(robots) == 0:
            raise ValueError("SimulatedFleet needs at least one robot")
        names = [r.name for r in robots]
        tags = [r.tag_id for r in robots]
        if len(set(names)) != len(names):
            raise ValueError(f"robot names must be unique, got {names}")
        if len(set(tags)) != len(tags):
            raise ValueError(f"tag ids must be unique, got {tags}")
        self._robots = tuple(robots)
        self._index = {name: i for i, name in enumerate(names)}
        self.params = SimulationParams() if params is None else params
        self.limits = DriveLimits() if limits is None else limits
        self.clock: Clock = VirtualClock() if clock is None else clock
        self._rng = np.random.default_rng(seed)
        self._faults: list[Fault] = list(faults)
        self._gain = 1.0 + self.params.speed_error * self._rng.standard_normal(len(robots))
        self._connected = False
        self._last_error: list[str | None] = [None] * len(robots)
        self.command_log: list[CommandRecord] = []
        self.frames_delivered = 0
        now = self.clock.now()
        self._state = _State(
            poses=np.array([r.pose for r in robots], dtype=np.float64),
            treads=np.zeros((len(robots), 2)),
            battery=np.full(len(robots), self.params.battery_volts),
            t=now,
            t_reset=now,
            next_frame=now,
        )

    # --- FleetBackend --------------------------------------------------------------------------------
    @property
    def robot_names(self) -> tuple[str, ...]:
        """Robot names in construction order."""
        return tuple(r.name for r in self._robots)

    @property
    def tag_ids(self) -> dict[str, int]:
        """Robot name -> tag id."""
        return {r.name: r.tag_id for r in self._robots}

    def connect(self, timeout: float) -> None:
        """Connect and take control (also after :meth:`close`); :class:`FleetError` if a robot is down."""
        self._advance()
        down = [n for n in self.robot_names if self._fault("disconnect", n)]
        if down:
            raise FleetError(f"cannot connect within {timeout} s", robot=down[0])
        self._connected = True

    def send(self, treads: Mapping[str, tuple[float, float]], timeout: float) -> None:
        """Set the named robots' tread speeds (mm/s); raise :class:`FleetError` for unreachable ones.

        Robots that can be reached get their command even when another one fails.
        """
        treads = self._validate(treads)
        self._advance()
        if not self._connected:
            raise FleetError("send() before connect() (or after close())")
        failures: list[tuple[str, str]] = []
        commands: list[tuple[str, float, float, bool]] = []
        delay = 0.0
        for name, (left, right) in treads.items():
            hung = self._fault("hang", name)
            slow = max((f.delay for f in self._active("slow", name)), default=0.0)
            if hung or slow > timeout:
                delay = max(delay, timeout)
                failures.append((name, f"command timed out after {timeout} s"))
                commands.append((name, float(left), float(right), False))
                continue
            delay = max(delay, slow)
            error = self._command_error(name)
            if error is not None:
                failures.append((name, error))
            commands.append((name, float(left), float(right), error is None))
        if delay > 0:
            # the command reaches the robots when the slow call completes
            self.clock.sleep(delay)
            self._advance()
        self._queue(commands)
        for name, message in failures:
            self._last_error[self._index[name]] = message
        if failures:
            others = "; ".join(f"{n}: {m}" for n, m in failures[1:])
            raise FleetError(failures[0][1] + (f"; also {others}" if others else ""), robot=failures[0][0])

    def _validate(self, treads: Mapping[str, tuple[float, float]]) -> dict[str, tuple[float, float]]:
        """The backend contract (as ``VectorFleet``): :func:`~sb3_maddpg.deploy.drive.validate_treads`."""
        return validate_treads(treads, self.robot_names, self.limits.tread_limit)

    def stop_all(self) -> dict[str, str]:
        """Zero every reachable robot's treads (after the command latency). Never raises.

        :return: robot name -> why its stop did not reach it (a robot that keeps its treads).
        """
        unreached: dict[str, str] = {}
        try:
            self._advance()
            commands = []
            for name in self.robot_names:
                if not self._connected:
                    unreached[name] = "not connected"
                elif self._fault("hang", name):
                    unreached[name] = "stop: no reply"
                elif (error := self._command_error(name)) is not None:
                    unreached[name] = error
                commands.append((name, 0.0, 0.0, name not in unreached))
            self._queue(commands, stop=True)
        except Exception as exc:  # stop_all must never raise
            self._last_error = [f"stop_all failed: {exc}"] * len(self._robots)
            unreached = dict.fromkeys(self.robot_names, f"stop_all failed: {exc}")
        return unreached

    def health(self) -> Mapping[str, RobotHealth]:
        """Connection, control, battery and last error of every robot."""
        self._advance(exact=True)
        out = {}
        for i, name in enumerate(self.robot_names):
            volts = float(self._state.battery[i])
            out[name] = RobotHealth(
                connected=self._connected and not self._fault("disconnect", name),
                has_control=self._connected and not self._fault("control_lost", name),
                battery_volts=volts,
                battery_low=volts < self.params.battery_low_volts or self._fault("battery_low", name),
                last_error=self._last_error[i],
            )
        return out

    def close(self) -> None:
        """Stop every robot and disconnect. Idempotent; never raises."""
        if not self._connected:
            return
        self.stop_all()
        self._connected = False

    # --- PoseSource ----------------------------------------------------------------------------------
    def read(self, timeout: float) -> PoseFrame | None:
        """The newest delivered frame not returned before, waiting up to ``timeout`` s for one."""
        deadline = self.clock.now() + max(timeout, 0.0)
        while True:
            self._advance()
            frame = self._pop_newest()
            if frame is not None:
                return frame
            now = self.clock.now()
            if now >= deadline:
                return None
            self.clock.sleep(min(deadline - now, self._next_delivery() - now))

    # --- simulation control --------------------------------------------------------------------------
    def reset(self, poses: Mapping[str, Sequence[float]] | None = None) -> None:
        """Start a new episode: place robots (tracking frame), zero treads, clear frames and queues.

        Fault start times count from here. Robots not in ``poses`` keep their place. The battery keeps
        its charge (call :meth:`recharge`).
        """
        state = self._state
        if poses is not None:
            for name, pose in poses.items():
                if name not in self._index:
                    raise ValueError(f"unknown robot {name!r}; fleet robots are {list(self.robot_names)}")
                p = np.asarray(pose, dtype=np.float64)
                if p.shape != (3,) or not np.all(np.isfinite(p)):
                    raise ValueError(f"pose of {name!r} must be 3 finite numbers (x, y, yaw), got {pose!r}")
                state.poses[self._index[name]] = p
        now = self.clock.now()
        state.treads[:] = 0.0
        state.pending_commands.clear()
        state.frames.clear()
        state.t = state.t_reset = state.next_frame = now
        state.last_returned = -math.inf
        self._last_error = [None] * len(self._robots)
        self.command_log.clear()
        self.frames_delivered = 0

    def recharge(self) -> None:
        """Refill every battery to ``params.battery_volts``."""
        self._state.battery[:] = self.params.battery_volts

    def inject(self, fault: Fault) -> None:
        """Add a fault (``fault.start`` counts from the last :meth:`reset`)."""
        if fault.robot is not None and fault.robot not in self._index:
            raise ValueError(f"unknown robot {fault.robot!r}; fleet robots are {list(self.robot_names)}")
        self._faults.append(fault)

    def clear_faults(self) -> None:
        """Remove every injected fault."""
        self._faults.clear()

    @property
    def elapsed(self) -> float:
        """Seconds since the last :meth:`reset` (or construction)."""
        return self.clock.now() - self._state.t_reset

    def true_poses(self) -> dict[str, np.ndarray]:
        """Exact (noise-free, latency-free) poses now, tracking frame."""
        self._advance(exact=True)
        return {name: self._state.poses[i].copy() for i, name in enumerate(self.robot_names)}

    def tread_speeds(self) -> dict[str, np.ndarray]:
        """Tread speeds (left, right) the robots are executing now, mm/s."""
        self._advance(exact=True)
        return {name: self._state.treads[i].copy() for i, name in enumerate(self.robot_names)}

    # --- internals -----------------------------------------------------------------------------------
    def _active(self, kind: str, robot: str | None) -> list[Fault]:
        elapsed = self.clock.now() - self._state.t_reset
        return [f for f in self._faults if f.kind == kind and f.active(elapsed, robot)]

    def _fault(self, kind: str, robot: str | None) -> bool:
        return bool(self._active(kind, robot))

    def _command_error(self, name: str) -> str | None:
        if self._fault("disconnect", name):
            return "robot disconnected"
        if self._fault("control_lost", name):
            return "behavior control lost"
        if self._fault("sdk_exception", name):
            return "SDK exception: simulated gRPC error"
        return None

    def _queue(self, commands: list[tuple[str, float, float, bool]], stop: bool = False) -> None:
        """Log ``(name, left, right, delivered)`` commands and schedule the delivered ones as one event."""
        now = self.clock.now()
        index, treads = [], []
        for name, left, right, delivered in commands:
            self.command_log.append(CommandRecord(now, name, left, right, delivered, stop))
            if delivered:
                index.append(self._index[name])
                treads.append((left, right))
        if not index:
            return
        apply_at = now + self.params.command_latency
        self._state.pending_commands.append((apply_at, np.array(index), np.array(treads, dtype=np.float64)))
        self._state.pending_commands.sort(key=lambda c: c[0])
        if self.params.command_latency == 0:
            self._advance()

    def _next_delivery(self) -> float:
        pending = [f.available for f in self._state.frames]
        nxt = self._state.next_frame + self.params.tracking_latency
        return min([*pending, nxt]) if pending else nxt

    def _pop_newest(self) -> PoseFrame | None:
        state = self._state
        now = self.clock.now()
        ready = [f for f in state.frames if f.available <= now and f.frame.timestamp > state.last_returned]
        if not ready:
            return None
        newest = max(ready, key=lambda f: f.frame.timestamp)
        state.last_returned = newest.frame.timestamp
        state.frames = [f for f in state.frames if f.frame.timestamp > state.last_returned]
        self.frames_delivered += 1
        return newest.frame

    def _advance(self, exact: bool = False) -> None:
        """Apply commands and capture frames in time order up to the clock's time.

        Poses are integrated lazily, from event to event (tread speeds are constant in between); with
        ``exact`` (or a wall, which needs regular projection) they are brought up to the clock's time too.
        """
        state = self._state
        target = self.clock.now()
        period = 1.0 / self.params.camera_fps
        while True:
            t_cmd = state.pending_commands[0][0] if state.pending_commands else math.inf
            t_fault = self._next_physics_fault(state.t)
            t_event = min(t_cmd, state.next_frame, t_fault)
            if t_event > target:
                if exact or self.params.wall_radius is not None:
                    self._integrate(target - state.t)
                    state.t = max(state.t, target)
                return
            self._integrate(t_event - state.t)
            state.t = max(state.t, t_event)
            if t_fault == t_event and t_fault < min(t_cmd, state.next_frame):
                continue  # a fault that changes the motion begins or ends: integrate up to it only
            if t_cmd <= state.next_frame:
                _, index, treads = state.pending_commands.pop(0)  # index: robot rows, treads: [k, 2]
                state.treads[index] = treads
            else:
                self._capture(state.next_frame)
                state.next_frame += period

    def _next_physics_fault(self, t: float) -> float:
        """Clock time of the next start or end (after ``t``) of a fault that changes the motion."""
        base = self._state.t_reset
        times = [
            edge
            for f in self._faults
            if f.kind == "control_lost"
            for edge in (base + f.start, base + f.start + f.duration)
            if edge > t
        ]
        return min(times, default=math.inf)

    def _integrate(self, dt: float) -> None:
        if dt <= 0:
            return
        state = self._state
        if self._faults:
            lost = np.array([self._fault_at("control_lost", n, state.t) for n in self.robot_names])
            state.treads[lost] = 0.0  # the robot's own behaviour takes over: modelled as standing still
        treads = state.treads * self._gain[:, None]
        state.poses = integrate_treads(
            state.poses, treads[:, 0], treads[:, 1], dt, self.limits.track_width, 1.0 - self.params.wheel_slip
        )
        moving = np.any(state.treads != 0.0, axis=-1)
        state.battery = state.battery - self.params.battery_drain * dt * moving
        wall = self.params.wall_radius
        if wall is not None:
            c = np.asarray(self.params.wall_centre)
            rel = state.poses[:, :2] - c
            r = np.hypot(rel[:, 0], rel[:, 1])
            out = r > wall
            state.poses[out, :2] = c + rel[out] * (wall / r[out])[:, None]

    def _capture(self, t: float) -> None:
        p = self.params
        rng = self._rng
        if self._fault_at("camera_freeze", None, t) or rng.random() < p.drop_rate:
            return
        n = len(self._robots)
        noise = rng.standard_normal((n, 3)) * np.array([p.position_noise, p.position_noise, p.yaw_noise])
        seen = rng.random(n) >= p.miss_rate
        measured = self._state.poses + noise
        measured[:, 2] = wrap_angle(measured[:, 2])
        poses = {
            r.tag_id: measured[i]
            for i, r in enumerate(self._robots)
            if seen[i] and not self._fault_at("occluded", r.name, t)
        }
        latency = p.tracking_latency + (rng.uniform(0.0, p.latency_jitter) if p.latency_jitter > 0 else 0.0)
        self._state.frames.append(_PendingFrame(available=t + latency, frame=PoseFrame(timestamp=t, poses=poses)))

    def _fault_at(self, kind: str, robot: str | None, t: float) -> bool:
        elapsed = t - self._state.t_reset
        return any(f.kind == kind and f.active(elapsed, robot) for f in self._faults)
