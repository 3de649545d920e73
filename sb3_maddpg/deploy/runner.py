"""The deploy control loop: tracked poses -> each actor on its own observation -> tread commands.

:class:`DeployRunner` runs fixed-rate ticks. Between ticks it takes the frames the pose source delivers
until the next tick is due (so it can count the frames in which a tag was missing), and never past it:
after every frame it checks the clock, and it reads at most :data:`MAX_READS_PER_TICK` times, so a fast
camera or a slow detector cannot keep it from the next tick. A frame whose detection took longer than the
control period, or a tick that starts later than ``safety.max_tick_overrun`` periods after it was due,
stops every robot and ends the episode. At each tick it:

1. checks the fleet's health (connection, behaviour control, battery) and the poses' freshness;
2. converts the tracked poses to simulation units (:class:`~sb3_maddpg.deploy.scaling.ScaleMap`) and
   checks capture;
3. builds every pursuer's observation with the simulator's own function
   (``pursuit_evasion.observations.observe``) and runs the policy (actor ``i`` on observation ``i``);
4. validates the actions, turns them into tread speeds (:mod:`~sb3_maddpg.deploy.drive`), applies the
   geofence, drives the scripted evader if there is one, and sends the commands;
5. logs everything, and stops the robots on any safety event.

Every safety stop happens in the tick that detects it, so robots are stopped within one control period
of the cause. ``stop_all`` is always sent on exit (``with`` block, signal handlers restored after).
"""

from __future__ import annotations

import math
import signal
import threading
from dataclasses import dataclass, field
from pathlib import Path
from types import FrameType, TracebackType
from typing import Any

import numpy as np

from pursuit_evasion import evaders as evader_mod
from pursuit_evasion import observations as obs_mod
from pursuit_evasion.core import sample_start
from pursuit_evasion.dynamics import project_into_arena
from pursuit_evasion.episode_log import make_episode_log, save_episode_log
from sb3_maddpg.application.policies import PursuerPolicy
from sb3_maddpg.deploy.clock import Clock, MonotonicClock, VirtualClock
from sb3_maddpg.deploy.drive import integrate_treads, unicycle_to_treads
from sb3_maddpg.deploy.fleet_config import FleetConfig, build_simulated_fleet
from sb3_maddpg.deploy.interfaces import FleetBackend, FleetError, PoseFrame, PoseSource

#: Kinds of :class:`SafetyEvent`.
EVENT_KINDS: tuple[str, ...] = (
    "not_visible",  # a robot was not seen before the episode could start
    "out_of_arena",  # a robot starts outside the arena
    "stale_pose",  # a pose went stale: robots stopped and held
    "stale_abort",  # poses stayed stale for longer than safety.stale_abort_after
    "resume",  # poses fresh again after a hold
    "disconnect",  # a robot's link is down
    "control_lost",  # behaviour control lost
    "battery_low",  # a battery below the threshold
    "fleet_error",  # a command failed (timeout, SDK exception, disconnect)
    "bad_action",  # NaN or out-of-range action
    "tick_overrun",  # a tick started or ended later than its period allows (the loop was starved)
    "slow_detector",  # the tag detector took longer than the control period on a frame
    "geofence",  # a robot about to leave the arena was stopped (or pivoted)
    "keyboard_interrupt",
    "sigterm",
    "exception",  # any other error inside the loop
)
#: Tolerance on actions outside [-1, 1] (float32 rounding of a tanh output).
ACTION_TOLERANCE = 1e-5
#: Most ``PoseSource.read`` calls between two ticks: bounds the loop's work per tick even for a source
#: that returns frames at once and forever (a camera delivers a few per period).
MAX_READS_PER_TICK = 64


class DeployInterrupted(KeyboardInterrupt):
    """Raised inside the control loop by the SIGTERM handler.

    :param signum: the signal number received.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(f"received signal {signal.Signals(signum).name}")
        self.signum = signum


@dataclass(frozen=True)
class SafetyEvent:
    """Something the safety layer reacted to.

    :param tick: index of the control tick (-1 before the first tick).
    :param time: seconds since the episode started.
    :param kind: one of :data:`EVENT_KINDS`.
    :param robot: robot concerned, ``None`` for the whole fleet.
    :param message: details.
    """

    tick: int
    time: float
    kind: str
    robot: str | None
    message: str


@dataclass
class EpisodeResult:
    """Outcome of one episode.

    :param status: ``"captured"``, ``"timeout"``, ``"aborted"`` (a safety stop) or ``"interrupted"``.
    :param steps: control ticks run.
    :param time_to_capture: real seconds to capture, ``None`` if not captured.
    :param time_to_capture_sim: the same in simulated seconds.
    :param saturation_events: tread saturation events (robot-ticks) over the episode.
    :param events: safety events in order.
    :param log: the per-tick log: the simulator's episode log (``pursuit_evasion.episode_log``, simulation
        units) plus ``deploy_*`` keys.
    :param log_path: where the log was written, if it was.
    :param unreached: robots whose stop at the end of the episode was not confirmed -> why (they may
        still be moving: stop them by hand).
    """

    status: str
    steps: int
    time_to_capture: float | None
    time_to_capture_sim: float | None
    saturation_events: int
    events: list[SafetyEvent] = field(default_factory=list)
    log: dict[str, np.ndarray] = field(default_factory=dict)
    log_path: Path | None = None
    unreached: dict[str, str] = field(default_factory=dict)

    @property
    def captured(self) -> bool:
        """The pursuers captured the evader."""
        return self.status == "captured"

    @property
    def aborted(self) -> bool:
        """A safety event ended the episode."""
        return self.status in ("aborted", "interrupted")

    def event_kinds(self) -> list[str]:
        """Kinds of the events, in order."""
        return [e.kind for e in self.events]


class _Abort(Exception):
    """Internal: a safety event ends the episode."""

    def __init__(self, kind: str, robot: str | None, message: str) -> None:
        super().__init__(message)
        self.kind, self.robot, self.message = kind, robot, message


@dataclass
class _Tracks:
    """Latest pose of every robot and how fresh it is."""

    poses: np.ndarray  # [R, 3] tracking frame, NaN until seen
    seen_at: np.ndarray  # [R] capture timestamp of the pose
    missed: np.ndarray  # [R] consecutive received frames without the robot
    latest_frame: float = -math.inf
    frames: int = 0


class DeployRunner:
    """Runs a policy on a fleet, safely.

    Use it as a context manager; :meth:`run_episode` inside::

        with DeployRunner(config, policy, camera, fleet) as runner:
            result = runner.run_episode(log_path="episode.npz")

    :param config: the fleet configuration (robots, arena, speeds, rate, safety thresholds).
    :param policy: the pursuers' policy (a :class:`~sb3_maddpg.application.policies.PursuerPolicy`: a trained model
        or a scripted controller); one that cannot drive the fleet's number of pursuers is refused here, before
        anything connects or moves.
    :param pose_source: where poses come from (camera, or the simulated fleet).
    :param backend: the robots (Vector fleet, or the simulated fleet); must contain every driven robot.
    :param clock: time source (the wall clock by default; share a ``VirtualClock`` with a simulated fleet).
    :param handle_signals: install SIGINT/SIGTERM handlers while inside the ``with`` block (main thread
        only; restored on exit).
    """

    def __init__(
        self,
        config: FleetConfig,
        policy: PursuerPolicy,
        pose_source: PoseSource,
        backend: FleetBackend,
        clock: Clock | None = None,
        handle_signals: bool = True,
    ) -> None:
        policy.check_pursuer_count(len(config.pursuers))
        missing = [r.name for r in config.driven_robots if r.name not in backend.robot_names]
        if missing:
            raise ValueError(
                f"robots {missing} are driven by the controller but not in the backend "
                f"(backend robots: {list(backend.robot_names)})"
            )
        self.config = config
        self.policy = policy
        self.pose_source = pose_source
        self.backend = backend
        self.clock: Clock = MonotonicClock() if clock is None else clock
        self.handle_signals = handle_signals
        self.scale = config.scale_map()
        self.arena = config.arena_config()
        self.period = config.control_period
        self.observation_kind = policy.observation or config.observation
        # what an episode reads of the fleet: robots in file order and the index of each role
        #: the scripted evader's turn function when the evader robot is driven, else ``None``
        self.evader_policy = evader_mod.make_evader(config.evader_policy) if config.evader.driven else None
        self.evader_context = evader_mod.evader_context(self.arena)
        self.robots = config.robots
        self.pursuer_index = np.array([i for i, r in enumerate(self.robots) if r.role == "pursuer"])
        self.evader_index = next(i for i, r in enumerate(self.robots) if r.role == "evader")
        self.driven_index = np.array([i for i, r in enumerate(self.robots) if r.driven])
        #: tag id -> row of the robot in :attr:`robots`
        self.tag_index = {r.tag_id: i for i, r in enumerate(self.robots)}
        self._entered = False
        self._saved_handlers: dict[int, Any] = {}
        self.last_result: EpisodeResult | None = None
        #: robots whose stop on leaving the ``with`` block was not confirmed -> why (see :meth:`stop_every_robot`)
        self.unreached_on_exit: dict[str, str] = {}

    # --- context manager -----------------------------------------------------------------------------
    def __enter__(self) -> DeployRunner:
        if self.handle_signals and threading.current_thread() is threading.main_thread():
            for signum in (signal.SIGINT, signal.SIGTERM):
                self._saved_handlers[signum] = signal.signal(signum, _raise_interrupt)
        try:
            self.backend.connect(self.config.connect_timeout)
        except BaseException:
            self._shutdown()
            raise
        self._entered = True
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self._shutdown()

    def stop_every_robot(self) -> dict[str, str]:
        """Send a stop to every robot of the backend, healthy or not.

        :return: robot name -> why its stop was not confirmed (it may still be moving); empty if none.
        """
        return dict(self.backend.stop_all() or {})

    def _shutdown(self) -> None:
        """Stop and close everything with signals masked, then restore the previous handlers."""
        for signum in self._saved_handlers:
            signal.signal(signum, signal.SIG_IGN)
        try:
            self.unreached_on_exit = self.stop_every_robot()
            self.backend.close()
        finally:
            try:
                if self.pose_source is not self.backend:
                    self.pose_source.close()
            finally:
                self._restore_handlers()

    def _restore_handlers(self) -> None:
        for signum, handler in self._saved_handlers.items():
            signal.signal(signum, handler)
        self._saved_handlers.clear()
        self._entered = False

    # --- the episode ---------------------------------------------------------------------------------
    def run_episode(self, max_steps: int | None = None, log_path: str | Path | None = None) -> EpisodeResult:
        """Run one episode until capture, the time limit, or a safety stop.

        :param max_steps: tick limit; default: the scenario's time limit in real time / control period.
        :param log_path: write the episode log (``.npz``) there.
        :return: the result; also kept as :attr:`last_result`. A KeyboardInterrupt or SIGTERM stops the
            robots, writes the log, and is re-raised (:class:`DeployInterrupted` for SIGTERM).
        """
        if not self._entered:
            raise RuntimeError("run_episode() must be called inside `with DeployRunner(...) as runner:`")
        limit = self.scale.time_to_real(self.arena.max_steps * self.arena.dt)
        ticks = int(round(limit / self.period)) if max_steps is None else int(max_steps)
        episode = _Episode(self)
        interrupt: BaseException | None = None
        try:
            episode.run(ticks)
        except _Abort as abort:
            episode.event(abort.kind, abort.robot, abort.message)
            episode.status = "aborted"
        except KeyboardInterrupt as exc:
            kind = (
                "sigterm"
                if isinstance(exc, DeployInterrupted) and exc.signum == signal.SIGTERM
                else "keyboard_interrupt"
            )
            episode.event(kind, None, str(exc) or "KeyboardInterrupt")
            episode.status = "interrupted"
            interrupt = exc
        except Exception as exc:
            episode.event("exception", None, f"{type(exc).__name__}: {exc}")
            episode.status = "aborted"
            interrupt = exc
        finally:  # every way out of an episode ends with a stop sent to every robot
            episode.unreached = self.stop_every_robot()
        result = episode.result()
        if log_path is not None:
            result.log_path = save_episode_log(log_path, result.log)
        self.last_result = result
        if interrupt is not None:
            raise interrupt
        return result


def _raise_interrupt(signum: int, frame: FrameType | None) -> None:
    if signum == signal.SIGINT:
        raise KeyboardInterrupt
    raise DeployInterrupted(signum)


class _Episode:
    """State and per-tick logic of one episode of a :class:`DeployRunner` (its public attributes only).

    :param runner: the runner whose fleet, policy, clock and configuration the episode uses.
    """

    def __init__(self, runner: DeployRunner) -> None:
        self.r = runner
        n_robots = len(runner.robots)
        self.tracks = _Tracks(
            poses=np.full((n_robots, 3), np.nan),
            seen_at=np.full(n_robots, -math.inf),
            missed=np.zeros(n_robots, int),
        )
        self.events: list[SafetyEvent] = []
        self.status = "timeout"
        self.tick = -1
        self.t0 = runner.clock.now()
        self.capture_time: float | None = None
        self.saturation = 0
        self.holding_since: float | None = None
        self.fenced: set[str] = set()
        self.rows: list[dict[str, Any]] = []
        self.unreached: dict[str, str] = {}

    # --- helpers -------------------------------------------------------------------------------------
    def now(self) -> float:
        return self.r.clock.now() - self.t0

    def event(self, kind: str, robot: str | None, message: str) -> None:
        self.events.append(SafetyEvent(self.tick, self.now(), kind, robot, message))

    def ingest(self, frame: PoseFrame) -> None:
        """Update the tracks from one frame (an older frame than the newest seen is dropped).

        A frame whose detection took longer than the control period is a fault: the tracker cannot keep
        up with the loop, so the episode ends (before it starts, when this happens while waiting for poses).
        """
        tracks = self.tracks
        if frame.detection_time > self.r.period:
            raise _Abort(
                "slow_detector",
                None,
                f"tag detection took {frame.detection_time:.3f} s > control period {self.r.period:.3f} s "
                "(lower the camera resolution or raise camera.decimate)",
            )
        if frame.timestamp <= tracks.latest_frame:
            return
        tracks.latest_frame = frame.timestamp
        tracks.frames += 1
        seen = np.zeros(len(tracks.missed), bool)
        for tag, pose in frame.poses.items():
            i = self.r.tag_index.get(int(tag))
            if i is None:
                continue
            p = np.asarray(pose, dtype=np.float64)
            if p.shape == (3,) and np.all(np.isfinite(p)):
                tracks.poses[i] = p
                tracks.seen_at[i] = frame.timestamp
                seen[i] = True
        tracks.missed = np.where(seen, 0, tracks.missed + 1)

    def pump(self, until: float) -> None:
        """Take the frames that arrive until clock time ``until``, but never run past it.

        At least one read (non-blocking when ``until`` has passed), then more while time is left, at most
        :data:`MAX_READS_PER_TICK`. The clock is checked after every frame: a source whose frames keep
        coming (a camera faster than its detector) can delay the tick by one read at most.
        """
        clock, source = self.r.clock, self.r.pose_source
        for _ in range(MAX_READS_PER_TICK):
            before = clock.now()
            frame = source.read(timeout=max(until - before, 0.0))
            if frame is not None:
                self.ingest(frame)
            now = clock.now()
            if now >= until:
                return
            if frame is None and now == before:  # a source that returns at once: wait out the rest ourselves
                break
        clock.sleep(until - clock.now())

    def stale(self) -> list[tuple[str, str]]:
        s = self.r.config.safety
        now = self.r.clock.now()
        out = []
        for i, robot in enumerate(self.r.robots):
            age = now - self.tracks.seen_at[i]
            if self.tracks.missed[i] >= s.stale_frames:
                out.append((robot.name, f"tag {robot.tag_id} missing from {self.tracks.missed[i]} frames"))
            elif age > s.max_pose_age:
                out.append((robot.name, f"pose is {age:.3f} s old (> {s.max_pose_age} s)"))
        return out

    def check_health(self) -> None:
        r = self.r
        try:
            health = r.backend.health()
        except FleetError as exc:
            raise _Abort("fleet_error", exc.robot, f"health check failed: {exc}") from exc
        for robot in r.config.driven_robots:
            h = health.get(robot.name)
            if h is None:
                raise _Abort("disconnect", robot.name, "no health reported (robot missing from the backend)")
            if not h.connected:
                raise _Abort("disconnect", robot.name, f"robot disconnected ({h.last_error})")
            if not h.has_control:
                raise _Abort("control_lost", robot.name, "behavior control lost")
            low = h.battery_volts is not None and h.battery_volts < r.config.safety.min_battery_volts
            if h.battery_low or low:
                raise _Abort("battery_low", robot.name, f"battery low ({h.battery_volts} V)")

    # --- the loop ------------------------------------------------------------------------------------
    def wait_for_poses(self) -> None:
        r = self.r
        deadline = r.clock.now() + r.config.first_pose_timeout
        while np.any(np.isnan(self.tracks.poses[:, 0])):
            remaining = deadline - r.clock.now()
            if remaining <= 0:
                break
            frame = r.pose_source.read(timeout=remaining)
            if frame is not None:
                self.ingest(frame)
        unseen = [rb.name for i, rb in enumerate(r.robots) if np.isnan(self.tracks.poses[i, 0])]
        if unseen:
            raise _Abort("not_visible", unseen[0], f"robots {unseen} not seen within {r.config.first_pose_timeout} s")
        radius = r.scale.radius_from_centre(self.tracks.poses)
        outside = [rb.name for i, rb in enumerate(r.robots) if radius[i] > r.scale.arena_radius]
        if outside:
            raise _Abort("out_of_arena", outside[0], f"robots {outside} start outside the arena")

    def run(self, ticks: int) -> None:
        r = self.r
        self.wait_for_poses()
        self.t0 = r.clock.now()
        for k in range(ticks):
            self.tick = k
            scheduled = self.t0 + k * r.period
            self.pump(scheduled)
            if self.step(scheduled):
                return
        self.tick = ticks
        self.status = "timeout"

    def step(self, scheduled: float) -> bool:
        """One tick; True when the episode is over (captured)."""
        r, cfg, tracks = self.r, self.r.config, self.tracks
        start = r.clock.now()
        row: dict[str, Any] = {"time": start - self.t0, "late": start - scheduled}
        allowed_late = r.period * cfg.safety.max_tick_overrun
        if start - scheduled > allowed_late:  # the robots have held their last command too long already
            self.log(row, hold=True)
            raise _Abort(
                "tick_overrun", None, f"tick started {start - scheduled:.3f} s late (allowed {allowed_late:.3f} s)"
            )
        self.check_health()
        stale = self.stale()
        row["pose_age"] = start - tracks.seen_at
        if stale:
            if self.holding_since is None:
                r.backend.stop_all()
                self.holding_since = start
                for name, why in stale:
                    self.event("stale_pose", name, why)
            elif start - self.holding_since > cfg.safety.stale_abort_after:
                raise _Abort("stale_abort", stale[0][0], f"poses stale for more than {cfg.safety.stale_abort_after} s")
            else:
                r.backend.stop_all()
            self.log(row, hold=True)
            return False
        if self.holding_since is not None:
            self.event("resume", None, f"poses fresh again after {start - self.holding_since:.3f} s")
            self.holding_since = None

        sim = r.scale.pose_to_sim(tracks.poses)
        # The simulator's functions assume agents inside the arena (its dynamics project them onto the
        # edge); a tracked robot can be a little outside: project as the simulator would.
        inside = sim.copy()
        inside[:, :2] = project_into_arena(sim[:, :2], r.arena.arena_radius)
        pursuers, evader = inside[r.pursuer_index], inside[r.evader_index]
        gaps = np.hypot(*(tracks.poses[r.pursuer_index, :2] - tracks.poses[r.evader_index, :2]).T)
        row.update(sim=sim, real=tracks.poses.copy())
        if np.any(gaps <= r.scale.capture_distance):
            r.backend.stop_all()
            self.status = "captured"
            self.capture_time = start - self.t0
            self.log(row, hold=True)
            return True

        obs = obs_mod.observe(r.observation_kind, pursuers[None], evader[None], r.arena)[0]
        t_policy = r.clock.now()
        actions = np.asarray(r.policy.act(obs[None], pursuers[None], evader[None], r.arena), dtype=np.float64)[0]
        row.update(obs=obs, policy_latency=r.clock.now() - t_policy)
        try:
            self.check_actions(actions)
        except _Abort:
            if actions.shape == (len(r.pursuer_index),):
                row["actions"] = actions  # keep the offending values in the log
            self.log(row, hold=True)
            raise
        row["actions"] = actions
        turns = np.zeros(len(r.robots))
        turns[r.pursuer_index] = actions
        speeds = np.zeros(len(r.robots))
        speeds[r.pursuer_index] = r.scale.pursuer_speed * 1000.0
        rates = turns * r.scale.pursuer_turn_rate
        if r.evader_policy is not None:
            e_turn = float(np.clip(r.evader_policy(evader[None], pursuers[None], r.evader_context)[0], -1.0, 1.0))
            row["evader_turn"] = e_turn
            speeds[r.evader_index] = r.scale.evader_speed * 1000.0
            rates[r.evader_index] = e_turn * r.scale.evader_turn_rate
        d = r.driven_index
        cmd = unicycle_to_treads(speeds[d], rates[d], cfg.drive)
        self.saturation += cmd.n_saturated
        treads = self.geofence(cmd.treads, speeds[d], cmd.turn_rate, row["pose_age"][d])
        names = [r.robots[i].name for i in d]
        t_send = r.clock.now()
        # a reply may take the rest of the period (capped by control.command_timeout): a robot that does
        # not answer is then stopped within the period of the command it missed
        deadline = scheduled + r.period - t_send
        if cfg.command_timeout is not None:
            deadline = min(cfg.command_timeout, deadline)
        try:
            r.backend.send(
                {n: (float(t[0]), float(t[1])) for n, t in zip(names, treads, strict=True)},
                timeout=max(deadline, 1e-3),
            )
        except FleetError as exc:
            raise _Abort("fleet_error", exc.robot, str(exc)) from exc
        end = r.clock.now()
        row.update(treads=treads, saturated=cmd.saturated, turn_clipped=cmd.turn_clipped, send_latency=end - t_send)
        self.log(row, hold=False)
        allowed = r.period * (1.0 + cfg.safety.max_tick_overrun)
        if end - scheduled > allowed:
            message = f"tick ended {end - scheduled:.3f} s after it was due (allowed {allowed:.3f} s)"
            raise _Abort("tick_overrun", None, message)
        return False

    def check_actions(self, actions: np.ndarray) -> None:
        r = self.r
        n = len(r.pursuer_index)
        if actions.shape != (n,):
            raise _Abort("bad_action", None, f"policy returned shape {actions.shape}, expected ({n},)")
        for i, a in enumerate(actions):
            name = r.robots[r.pursuer_index[i]].name
            if not math.isfinite(a):
                raise _Abort("bad_action", name, f"action {a!r} is not finite")
            if abs(a) > 1.0 + ACTION_TOLERANCE:
                raise _Abort("bad_action", name, f"action {a!r} is outside [-1, 1]")

    def geofence(self, treads: np.ndarray, speeds: np.ndarray, rates: np.ndarray, ages: np.ndarray) -> np.ndarray:
        """Stop (or pivot) driven robots predicted to cross ``radius - margin`` within the horizon."""
        r, s = self.r, self.r.config.safety
        d = r.driven_index
        poses = self.tracks.poses[d]
        # the robot has moved for the pose's age already and this command holds for one period
        horizon = r.period + np.maximum(ages, 0.0)
        out = treads.copy()
        fence = r.scale.arena_radius - s.geofence_margin
        r_now = r.scale.radius_from_centre(poses)
        predicted = integrate_treads(poses, out[:, 0], out[:, 1], horizon, r.config.drive.track_width)
        r_pred = r.scale.radius_from_centre(predicted)
        half = r.config.drive.half_track
        w_max = r.config.drive.tread_limit / half
        for j, i in enumerate(d):
            name = r.robots[i].name
            if r_pred[j] > fence and r_pred[j] > r_now[j]:
                if s.geofence_mode == "pivot":
                    w = float(np.clip(rates[j], -w_max, w_max))
                    out[j] = (-w * half, w * half)
                else:
                    out[j] = (0.0, 0.0)
                if name not in self.fenced:
                    self.fenced.add(name)
                    self.event("geofence", name, f"predicted at {r_pred[j]:.3f} m from centre (fence {fence:.3f} m)")
            else:
                self.fenced.discard(name)
        limit = r.config.drive.tread_limit
        return np.clip(out, -limit, limit)  # float rounding only: a backend may reject 220.00000000000003

    def log(self, row: dict[str, Any], hold: bool) -> None:
        row["hold"] = hold
        row.setdefault("real", self.tracks.poses.copy())
        row.setdefault("sim", self.r.scale.pose_to_sim(self.tracks.poses))
        self.rows.append(row)

    # --- result --------------------------------------------------------------------------------------
    def result(self) -> EpisodeResult:
        r = self.r
        t_cap = self.capture_time
        return EpisodeResult(
            status=self.status,
            steps=len(self.rows),
            time_to_capture=t_cap,
            time_to_capture_sim=None if t_cap is None else float(r.scale.time_to_sim(t_cap)),
            saturation_events=self.saturation,
            events=list(self.events),
            log=self.build_log(),
            unreached=dict(self.unreached),
        )

    def build_log(self) -> dict[str, np.ndarray]:
        r = self.r
        rows = self.rows
        n_r, n_p, n_d = len(r.robots), len(r.pursuer_index), len(r.driven_index)
        obs_dim = next((row["obs"].shape[-1] for row in rows if "obs" in row), 0)

        def col(key: str, shape: tuple[int, ...], dtype: Any = np.float64, fill: Any = np.nan) -> np.ndarray:
            out = np.full((len(rows), *shape), fill, dtype=dtype)
            for t, row in enumerate(rows):
                if key in row:
                    out[t] = row[key]
            return out

        sim = col("sim", (n_r, 3))
        real = col("real", (n_r, 3))
        if not rows:  # aborted before the first tick: one frame of whatever was tracked (NaN if unseen)
            real = self.tracks.poses[None].copy()
            sim = r.scale.pose_to_sim(real)
        names = np.array([rb.name for rb in r.robots])
        ev = self.events
        # one log frame per control tick: in simulated time, a tick lasts the control period / time scale
        frame_config = r.arena.replace(dt=float(r.scale.time_to_sim(r.period)))
        deploy = {
            "deploy_time": col("time", ()),
            "deploy_clock_start": np.array(self.t0),
            "deploy_tick_late": col("late", ()),
            "deploy_pursuer_poses_real": real[:, r.pursuer_index],
            "deploy_evader_pose_real": real[:, r.evader_index],
            "deploy_pose_age": col("pose_age", (n_r,)),
            "deploy_observations": col("obs", (n_p, obs_dim)),
            "deploy_actions": col("actions", (n_p,)),
            "deploy_evader_turn": col("evader_turn", ()),
            "deploy_treads": col("treads", (n_d, 2)),
            "deploy_saturated": col("saturated", (n_d,), bool, False),
            "deploy_turn_clipped": col("turn_clipped", (n_d,), bool, False),
            "deploy_policy_latency": col("policy_latency", ()),
            "deploy_send_latency": col("send_latency", ()),
            "deploy_hold": col("hold", (), bool, False),
            "deploy_robot_names": names,
            "deploy_pursuer_names": names[r.pursuer_index],
            "deploy_driven_names": names[r.driven_index],
            "deploy_status": np.array(self.status),
            "deploy_observation_kind": np.array(r.observation_kind),
            "deploy_control_period": np.array(r.period),
            "deploy_length_scale": np.array(r.scale.length_scale),
            "deploy_time_scale": np.array(r.scale.time_scale),
            "deploy_arena_radius_real": np.array(r.scale.arena_radius),
            "deploy_arena_centre": np.array(r.scale.centre),
            "deploy_time_to_capture": np.array(np.nan if self.capture_time is None else self.capture_time),
            "deploy_saturation_events": np.array(self.saturation),
            "deploy_frames": np.array(self.tracks.frames),
            "deploy_event_tick": np.array([e.tick for e in ev], dtype=np.int64),
            "deploy_event_time": np.array([e.time for e in ev], dtype=np.float64),
            "deploy_event_kind": np.array([e.kind for e in ev], dtype=str),
            "deploy_event_robot": np.array([e.robot or "" for e in ev], dtype=str),
            "deploy_event_message": np.array([e.message for e in ev], dtype=str),
            "deploy_unreached_robots": np.array(sorted(self.unreached), dtype=str),
        }
        pursuers, evader = sim[:, r.pursuer_index], sim[:, r.evader_index]
        return make_episode_log(pursuers, evader, frame_config, self.status == "captured", **deploy)


def random_placement(config: FleetConfig, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Random starts drawn by the simulator's own ``pursuit_evasion.core.sample_start`` (uniform over the
    disc, no pursuer within capture distance), scaled to the tracking frame: robot name -> pose."""
    scale = config.scale_map()
    pursuers, evader = sample_start(rng, scale.sim)
    poses = dict(zip((r.name for r in config.pursuers), scale.pose_to_real(pursuers), strict=True))
    poses[config.evader.name] = scale.pose_to_real(evader)
    return poses


def run_simulated_episodes(
    config: FleetConfig,
    policy: PursuerPolicy,
    n_episodes: int = 1,
    seed: int | None = None,
    log_dir: str | Path | None = None,
    clock: Clock | None = None,
    max_steps: int | None = None,
    handle_signals: bool = True,
) -> list[EpisodeResult]:
    """Episodes on a :class:`SimulatedFleet` built from ``config`` (random starts, seeded).

    :param config: the fleet configuration (its ``simulation`` section sets the testbed's imperfections).
    :param policy: the pursuers' policy.
    :param n_episodes: how many episodes.
    :param seed: seed of the starts and the fleet's noise; ``None``: ``config.seed``.
    :param log_dir: write ``episode_000.npz``... there.
    :param clock: ``VirtualClock`` (default: faster than real time) or ``MonotonicClock`` (real time).
    :param max_steps: tick limit per episode (default: the scenario's).
    :param handle_signals: install SIGINT/SIGTERM handlers during the run.
    """
    if n_episodes < 1:
        raise ValueError(f"n_episodes must be >= 1, got {n_episodes!r}")
    seed = config.seed if seed is None else seed
    clock = VirtualClock() if clock is None else clock
    fleet = build_simulated_fleet(config, clock=clock, seed=seed)
    rng = np.random.default_rng(seed)
    results = []
    with DeployRunner(config, policy, fleet, fleet, clock=clock, handle_signals=handle_signals) as runner:
        for episode in range(n_episodes):
            fleet.reset(random_placement(config, rng))
            path = None if log_dir is None else Path(log_dir) / f"episode_{episode:03d}.npz"
            results.append(runner.run_episode(max_steps=max_steps, log_path=path))
    return results
