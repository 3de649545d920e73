"""The fleet YAML: robots, camera, arena, speeds, control rate, safety thresholds, simulated testbed.

:func:`load_fleet_config` reads and validates a file (every bad key or value is reported with its path
in the file and the accepted values); the ``build_*`` functions turn a :class:`FleetConfig` into the
backends. The real ones (camera tracking, Vector SDK) are imported only when built, so the optional
extras ``[camera]`` and ``[vector]`` are needed only on the lab machine. See
``deploy/fleet.example.yaml`` and docs/hardware.md for a reference of every key.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from pursuit_evasion import CONDITIONS, REWARD_KINDS, ArenaConfig
from sb3_maddpg.deploy.clock import Clock
from sb3_maddpg.deploy.drive import DriveLimits
from sb3_maddpg.deploy.scaling import ScaleMap
from sb3_maddpg.deploy.simulated import SimRobot, SimulatedFleet, SimulationParams
from sb3_maddpg.deploy.tag_budget import (
    MIN_TAG_PIXELS,
    NominalCamera,
    TagBudget,
    calibrated_tag_pixels,
    nominal_tag_pixels,
)
from sb3_maddpg.deploy.vector import VectorRobotConfig

ROLES: tuple[str, ...] = ("pursuer", "evader")
EVADER_MODES: tuple[str, ...] = ("scripted", "tracked")
GEOFENCE_MODES: tuple[str, ...] = ("pivot", "stop")
#: Behaviour-control levels of the Vector backend (``sb3_maddpg.deploy.vector.CONTROL_LEVELS``).
CONTROL_LEVELS: tuple[str, ...] = ("default", "override")


class FleetConfigError(ValueError):
    """A fleet YAML is invalid; the message names the key, the bad value and what is accepted."""


# --- small validators (pure; each raises FleetConfigError naming `where`) ---------------------------
def _fail(where: str, message: str) -> FleetConfigError:
    return FleetConfigError(f"{where}: {message}")


def _mapping(value: Any, where: str, accepted: Mapping[str, Any]) -> dict[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise _fail(where, f"expected a mapping with keys {sorted(accepted)}, got {type(value).__name__} {value!r}")
    unknown = sorted(str(k) for k in value if k not in accepted)
    if unknown:
        raise _fail(where, f"unknown key {unknown[0]!r}; accepted keys: {sorted(accepted)}")
    return dict(value)


def _number(value: Any, where: str, minimum: float | None = None, strict: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise _fail(where, f"expected a finite number, got {value!r}")
    if minimum is not None and (value <= minimum if strict else value < minimum):
        raise _fail(where, f"must be {'>' if strict else '>='} {minimum}, got {value!r}")
    return float(value)


def _positive(value: Any, where: str) -> float:
    return _number(value, where, 0.0, strict=True)


def _integer(value: Any, where: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise _fail(where, f"expected an integer >= {minimum}, got {value!r}")
    return int(value)


def _choice(value: Any, where: str, accepted: tuple[Any, ...]) -> Any:
    if value not in accepted:
        raise _fail(where, f"{value!r} is not one of {list(accepted)}")
    return value


def _text(value: Any, where: str) -> str:
    if not isinstance(value, str) or not value.strip():
        raise _fail(where, f"expected a non-empty string, got {value!r}")
    return value


def _auto_or_positive(value: Any, where: str) -> float | None:
    if value == "auto" or value is None:
        return None
    if isinstance(value, str):
        raise _fail(where, f"expected 'auto' or a number > 0, got {value!r}")
    return _positive(value, where)


def _pair(value: Any, where: str) -> tuple[float, float]:
    if not isinstance(value, list | tuple) or len(value) != 2:
        raise _fail(where, f"expected a list of two numbers [x, y], got {value!r}")
    return (_number(value[0], f"{where}[0]"), _number(value[1], f"{where}[1]"))


def _parse(section: dict[str, Any], where: str, parsers: Mapping[str, Callable[[Any, str], Any]]) -> dict:
    return {key: parsers[key](value, f"{where}.{key}") for key, value in section.items()}


# --- the configuration ------------------------------------------------------------------------------
@dataclass(frozen=True)
class RobotSpec:
    """One robot of the fleet.

    :param name: unique name (the key of tread commands).
    :param tag_id: id of the tag36h11 marker on it (unique).
    :param role: ``"pursuer"`` or ``"evader"``.
    :param vector: how to reach the robot, when it is a Vector (the YAML's ``serial``, ``ip``, ``port``,
        ``vector_name``, ``cert`` and ``guid`` keys, validated by
        :class:`~sb3_maddpg.deploy.vector.VectorRobotConfig`); ``None`` without a ``serial``. Needed for
        driven robots on hardware.
    :param evader_mode: for the evader: ``"scripted"`` (a Vector driven by the scripted evader) or
        ``"tracked"`` (only tracked: a robot or object moved by something else).
    :param tag_offset: tag centre in the robot frame (x forward, y left), metres; mount it on the drive
        centre, ~20 mm behind a Vector's origin, and leave (0, 0).
    :param tag_yaw_offset: direction of the tag's printed top edge in the robot frame, radians.
    """

    name: str
    tag_id: int
    role: str
    vector: VectorRobotConfig | None = None
    evader_mode: str = "scripted"
    tag_offset: tuple[float, float] = (0.0, 0.0)
    tag_yaw_offset: float = 0.0

    @property
    def driven(self) -> bool:
        """The controller sends tread commands to this robot."""
        return self.role == "pursuer" or self.evader_mode == "scripted"


@dataclass(frozen=True)
class CameraSpec:
    """The overhead camera.

    :param source: OpenCV ``VideoCapture`` index or URL / device path.
    :param calibration: camera calibration file (intrinsics + camera-to-floor), relative to the YAML.
    :param tag_size: edge of the tags' black square, metres.
    :param tag_height: height of the robots' tag plane above the floor, metres.
    :param fps: camera frame rate requested from the camera, Hz (also the unit of ``safety.stale_frames``).
    :param decimate: the detector's quad decimation (``AprilTagDetector(decimate=...)``): 1.5 finds 22 px
        tags; 2.0 is faster and needs about 30 px.
    :param exposure: ``None`` leaves auto exposure on; a number turns it off and sets
        ``cv2.CAP_PROP_EXPOSURE`` to it (units are the driver's: on Linux/V4L2, 100 us steps).
    :param focus: ``None`` leaves autofocus on; a number turns it off and sets ``cv2.CAP_PROP_FOCUS``.
    :param min_tag_pixels: loading refuses a configuration whose tags are smaller than this at the arena's
        edge (computed from the calibration, or from ``model`` before there is one).
    :param model: the nominal camera (resolution, field of view, mounting height) for the tag-size check
        before the camera is calibrated; ``None``: checked only once a calibration exists.
    """

    source: int | str = 0
    calibration: Path | None = None
    tag_size: float = 0.04
    tag_height: float = 0.07
    fps: float = 30.0
    decimate: float = 1.5
    exposure: float | None = None
    focus: float | None = None
    min_tag_pixels: float = MIN_TAG_PIXELS
    model: NominalCamera | None = None

    def capture_settings(self) -> dict[str, float]:
        """The ``cv2.CAP_PROP_*`` settings (name without the prefix -> value) for the camera.

        ``AUTO_EXPOSURE = 1`` is manual exposure on Linux/V4L2 (3 is automatic); other backends may use
        another value: check what ``--track-only`` reports as refused.
        """
        settings: dict[str, float] = {"FPS": self.fps}
        if self.exposure is not None:
            settings |= {"AUTO_EXPOSURE": 1.0, "EXPOSURE": self.exposure}
        if self.focus is not None:
            settings |= {"AUTOFOCUS": 0.0, "FOCUS": self.focus}
        return settings


@dataclass(frozen=True)
class SafetySpec:
    """When the runner stops the robots.

    :param stale_frames: a robot is stale when its tag was missing from this many consecutive frames.
    :param max_pose_age: a pose older than this (capture to now, seconds) is stale (catches a camera
        that stops delivering).
    :param stale_abort_after: robots stay stopped while poses are stale; after this many seconds of
        continuous staleness the episode is aborted.
    :param geofence_margin: distance inside the arena edge (metres) a robot must not be predicted to
        cross within one control period.
    :param geofence_mode: ``"stop"`` (stop the robot) or ``"pivot"`` (keep its turn, zero its speed).
    :param min_battery_volts: stop when a robot's battery falls below this, volts.
    :param max_tick_overrun: a tick may start this fraction of the control period late, and end this
        fraction of a period after the period it was due in, before it counts as an overrun (which stops
        the robots). The default 0.25 absorbs scheduling jitter; wheel-command deadlines stay inside the
        period whatever its value (see ``FleetConfig.command_timeout``).
    """

    stale_frames: int = 3
    max_pose_age: float = 0.3
    stale_abort_after: float = 2.0
    geofence_margin: float = 0.1
    geofence_mode: str = "pivot"
    min_battery_volts: float = 3.6
    max_tick_overrun: float = 0.25


@dataclass(frozen=True)
class VectorSpec:
    """Options of the Vector backend (``sb3_maddpg.deploy.vector.VectorFleet``).

    :param control_level: ``"default"`` (the robots' own safety reactions still win) or ``"override"``.
    :param stop_timeout: deadline of a stop of all robots, seconds.
    :param close_timeout: deadline of releasing control and disconnecting, seconds.
    :param battery_period: seconds between battery reads; ``None``: only on connect.
    :param battery_timeout: deadline of a battery read, seconds.
    :param state_timeout: the link counts as lost after this long without a robot-state event, seconds.
    :param wheel_accel: tread acceleration sent with every command, mm/s^2 (0: the firmware's).
    """

    control_level: str = "default"
    stop_timeout: float = 0.5
    close_timeout: float = 3.0
    battery_period: float | None = 30.0
    battery_timeout: float = 2.0
    state_timeout: float | None = 2.0
    wheel_accel: float = 0.0


@dataclass(frozen=True)
class FleetConfig:
    """A validated fleet YAML.

    :param robots: every robot (at least 3 pursuers and exactly one evader).
    :param arena_radius: radius of the physical arena, metres.
    :param arena_centre: arena centre in the tracking frame, metres.
    :param condition: Table 3 condition of the scenario (1, 2, 3): sets the evader's speed ratio.
    :param observation: observation the policy reads, ``"encircle"`` or ``"standard"``.
    :param evader_policy: scripted evader name (``pursuit_evasion.evaders``) for a scripted evader.
    :param max_steps: episode limit in simulator steps (real limit = max_steps x control period).
    :param camera: the overhead camera.
    :param drive: tread geometry and limits.
    :param pursuer_speed: pursuers' real constant speed, m/s; ``None``: the fastest that never saturates.
    :param speed_margin: fraction of the tread limit the ``None`` speed may use at full turn.
    :param control_rate: control frequency, Hz; ``None``: from the time scale (1 / scaled sim step).
    :param command_timeout: cap on the deadline of every tread command, seconds; ``None``: the rest of
        the control period (a reply may arrive until the next tick is due; a robot that does not answer
        by then is stopped within that period).
    :param connect_timeout: deadline of connecting to the fleet, seconds.
    :param first_pose_timeout: how long to wait for every robot to be seen before an episode, seconds.
    :param safety: stop thresholds.
    :param vector: options of the Vector backend.
    :param simulation: imperfections of the simulated fleet (``--simulated``).
    :param seed: seed of the simulated fleet and the random starts.
    :param source: the file it was read from (for messages), ``None`` if built from a dict.
    """

    robots: tuple[RobotSpec, ...]
    arena_radius: float = 2.0
    arena_centre: tuple[float, float] = (0.0, 0.0)
    condition: int = 1
    observation: str = "encircle"
    evader_policy: str = "voronoi"
    max_steps: int = 2500
    camera: CameraSpec = field(default_factory=CameraSpec)
    drive: DriveLimits = field(default_factory=DriveLimits)
    pursuer_speed: float | None = None
    speed_margin: float = 0.9
    control_rate: float | None = None
    command_timeout: float | None = None
    connect_timeout: float = 15.0
    first_pose_timeout: float = 5.0
    safety: SafetySpec = field(default_factory=SafetySpec)
    vector: VectorSpec = field(default_factory=VectorSpec)
    simulation: SimulationParams = field(default_factory=SimulationParams.realistic)
    seed: int = 0
    source: str | None = None

    @property
    def pursuers(self) -> tuple[RobotSpec, ...]:
        """Pursuer robots in file order (agent i is the i-th pursuer)."""
        return tuple(r for r in self.robots if r.role == "pursuer")

    @property
    def evader(self) -> RobotSpec:
        """The evader robot."""
        return next(r for r in self.robots if r.role == "evader")

    @property
    def driven_robots(self) -> tuple[RobotSpec, ...]:
        """Robots that receive tread commands."""
        return tuple(r for r in self.robots if r.driven)

    def arena_config(self) -> ArenaConfig:
        """The simulated scenario: the condition's evader, full strength, this many pursuers."""
        return ArenaConfig.from_condition(self.condition, n_pursuers=len(self.pursuers), max_steps=self.max_steps)

    def scale_map(self) -> ScaleMap:
        """The map between simulation and this arena (speed fitted to the treads unless given)."""
        sim = self.arena_config()
        if self.pursuer_speed is None:
            return ScaleMap.fit(
                sim, self.arena_radius, self.drive, self.speed_margin, self.evader.driven, self.arena_centre
            )
        return ScaleMap(sim, self.arena_radius, self.pursuer_speed, self.arena_centre)

    @property
    def control_period(self) -> float:
        """Seconds between control ticks."""
        return 1.0 / self.control_rate if self.control_rate is not None else self.scale_map().control_period

    def with_changes(self, **changes: Any) -> FleetConfig:
        """A copy with some fields replaced (validated again)."""
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        values.update(changes)
        return FleetConfig(**values)

    def __post_init__(self) -> None:
        where = self.source or "fleet config"
        names = [r.name for r in self.robots]
        tags = [r.tag_id for r in self.robots]
        for label, values in (("name", names), ("tag_id", tags)):
            dup = sorted({str(v) for v in values if values.count(v) > 1})
            if dup:
                raise _fail(f"{where}: robots", f"duplicate {label} {dup[0]!r}; every robot needs its own")
        n_pursuers = sum(r.role == "pursuer" for r in self.robots)
        n_evaders = sum(r.role == "evader" for r in self.robots)
        if n_pursuers < 3:
            raise _fail(f"{where}: robots", f"needs at least 3 robots with role 'pursuer', got {n_pursuers}")
        if n_evaders != 1:
            raise _fail(f"{where}: robots", f"needs exactly one robot with role 'evader', got {n_evaders}")
        if self.condition not in CONDITIONS:
            raise _fail(f"{where}: scenario.condition", f"{self.condition!r} is not one of {sorted(CONDITIONS)}")
        if self.observation not in REWARD_KINDS:
            raise _fail(f"{where}: scenario.observation", f"{self.observation!r} is not one of {list(REWARD_KINDS)}")
        if self.safety.geofence_margin >= self.arena_radius:
            raise _fail(
                f"{where}: safety.geofence_margin",
                f"{self.safety.geofence_margin} must be < arena.radius {self.arena_radius}",
            )


#: The keys of a robot in the YAML that say how to reach a Vector (``VectorRobotConfig``'s fields).
_VECTOR_KEYS = ("serial", "ip", "port", "vector_name", "cert", "guid")
_ROBOT_KEYS = dict.fromkeys([*(f.name for f in fields(RobotSpec) if f.name != "vector"), *_VECTOR_KEYS])
_SECTIONS = dict.fromkeys(
    ("arena", "scenario", "robots", "camera", "drive", "speeds", "control", "safety", "vector", "simulation")
)


def _optional(parser: Callable[[Any, str], Any]) -> Callable[[Any, str], Any]:
    return lambda v, w: None if v is None else parser(v, w)


def _robot(value: Any, where: str) -> RobotSpec:
    data = _mapping(value, where, _ROBOT_KEYS)
    for key in ("name", "tag_id", "role"):
        if key not in data:
            raise _fail(where, f"missing required key {key!r} (required: name, tag_id, role)")
    role = _choice(data["role"], f"{where}.role", ROLES)
    if "evader_mode" in data and role != "evader":
        raise _fail(f"{where}.evader_mode", "only valid for role 'evader'")
    connection = {key: data.pop(key) for key in _VECTOR_KEYS if key in data and data[key] is not None}
    vector = None
    if connection:
        if "serial" not in connection:
            raise _fail(where, f"{sorted(connection)} given without a 'serial' (the robot's sdk_config.ini section)")
        try:
            vector = VectorRobotConfig.from_mapping({"name": data.get("name"), **connection})
        except ValueError as exc:
            raise _fail(where, str(exc)) from exc
    for key in _VECTOR_KEYS:
        data.pop(key, None)
    values = _parse(
        data,
        where,
        {
            "name": _text,
            "tag_id": lambda v, w: _integer(v, w, 0),
            "role": lambda v, w: v,
            "evader_mode": lambda v, w: _choice(v, w, EVADER_MODES),
            "tag_offset": _pair,
            "tag_yaw_offset": _number,
        },
    )
    values["role"] = role
    return RobotSpec(**values, vector=vector)


def fleet_config_from_dict(data: Any, source: str | None = None, base_dir: Path | None = None) -> FleetConfig:
    """Validate a parsed fleet YAML; relative file paths are resolved against ``base_dir``."""
    where = source or "fleet config"
    top = _mapping(data, where, _SECTIONS)
    if "robots" not in top:
        raise _fail(where, "missing required key 'robots'")
    robots_raw = top["robots"]
    if not isinstance(robots_raw, list) or not robots_raw:
        raise _fail(f"{where}: robots", f"expected a non-empty list of robots, got {robots_raw!r}")
    robots = tuple(_robot(r, f"{where}: robots[{i}]") for i, r in enumerate(robots_raw))
    kwargs: dict[str, Any] = {"robots": robots, "source": source}

    arena = _parse(
        _mapping(top.get("arena"), f"{where}: arena", {"radius": 0, "centre": 0}),
        f"{where}: arena",
        {"radius": _positive, "centre": _pair},
    )
    kwargs.update({f"arena_{k}": v for k, v in arena.items()})

    scenario = _parse(
        _mapping(
            top.get("scenario"),
            f"{where}: scenario",
            dict.fromkeys(("condition", "observation", "evader", "max_steps")),
        ),
        f"{where}: scenario",
        {
            "condition": lambda v, w: _choice(v, w, tuple(sorted(CONDITIONS))),
            "observation": lambda v, w: _choice(v, w, REWARD_KINDS),
            "evader": _text,
            "max_steps": lambda v, w: _integer(v, w, 1),
        },
    )
    if "evader" in scenario:
        scenario["evader_policy"] = scenario.pop("evader")
    kwargs.update(scenario)

    camera_raw = _mapping(top.get("camera"), f"{where}: camera", {f.name: 0 for f in fields(CameraSpec)})
    camera = _parse(
        camera_raw,
        f"{where}: camera",
        {
            "source": _camera_source,
            "calibration": lambda v, w: _path(v, w, base_dir),
            "tag_size": _positive,
            "tag_height": lambda v, w: _number(v, w, 0.0),
            "fps": _positive,
            "decimate": lambda v, w: _number(v, w, 1.0),
            "exposure": _optional(_number),
            "focus": _optional(_number),
            "min_tag_pixels": _positive,
            "model": _optional(_camera_model),
        },
    )
    kwargs["camera"] = CameraSpec(**camera)

    drive = _parse(
        _mapping(top.get("drive"), f"{where}: drive", {f.name: 0 for f in fields(DriveLimits)}),
        f"{where}: drive",
        dict.fromkeys(("track_width", "tread_limit", "max_turn_rate"), _positive),
    )
    kwargs["drive"] = DriveLimits(**drive)

    speeds = _parse(
        _mapping(top.get("speeds"), f"{where}: speeds", {"pursuer": 0, "margin": 0}),
        f"{where}: speeds",
        {"pursuer": _auto_or_positive, "margin": _margin},
    )
    if "pursuer" in speeds:
        kwargs["pursuer_speed"] = speeds["pursuer"]
    if "margin" in speeds:
        kwargs["speed_margin"] = speeds["margin"]

    control = _parse(
        _mapping(
            top.get("control"),
            f"{where}: control",
            dict.fromkeys(("rate", "command_timeout", "connect_timeout", "first_pose_timeout")),
        ),
        f"{where}: control",
        {
            "rate": _auto_or_positive,
            "command_timeout": _auto_or_positive,
            "connect_timeout": _positive,
            "first_pose_timeout": _positive,
        },
    )
    if "rate" in control:
        control["control_rate"] = control.pop("rate")
    kwargs.update(control)

    safety = _parse(
        _mapping(top.get("safety"), f"{where}: safety", {f.name: 0 for f in fields(SafetySpec)}),
        f"{where}: safety",
        {
            "stale_frames": lambda v, w: _integer(v, w, 1),
            "max_pose_age": _positive,
            "stale_abort_after": lambda v, w: _number(v, w, 0.0),
            "geofence_margin": lambda v, w: _number(v, w, 0.0),
            "geofence_mode": lambda v, w: _choice(v, w, GEOFENCE_MODES),
            "min_battery_volts": lambda v, w: _number(v, w, 0.0),
            "max_tick_overrun": lambda v, w: _number(v, w, 0.0),
        },
    )
    kwargs["safety"] = SafetySpec(**safety)

    vector = _parse(
        _mapping(top.get("vector"), f"{where}: vector", {f.name: 0 for f in fields(VectorSpec)}),
        f"{where}: vector",
        {
            "control_level": lambda v, w: _choice(v, w, CONTROL_LEVELS),
            "stop_timeout": _positive,
            "close_timeout": _positive,
            "battery_period": _optional(_positive),
            "battery_timeout": _positive,
            "state_timeout": _optional(_positive),
            "wheel_accel": lambda v, w: _number(v, w, 0.0),
        },
    )
    kwargs["vector"] = VectorSpec(**vector)

    sim_keys = {f.name: 0 for f in fields(SimulationParams)} | {"seed": 0, "preset": 0}
    sim_raw = _mapping(top.get("simulation"), f"{where}: simulation", sim_keys)
    if "seed" in sim_raw:
        kwargs["seed"] = _integer(sim_raw.pop("seed"), f"{where}: simulation.seed", 0)
    preset = _choice(sim_raw.pop("preset", "realistic"), f"{where}: simulation.preset", ("realistic", "ideal"))
    sim_values: dict[str, Any] = {}
    for key, value in sim_raw.items():
        w = f"{where}: simulation.{key}"
        if key == "wall_radius":
            sim_values[key] = None if value is None else _positive(value, w)
        elif key == "wall_centre":
            sim_values[key] = _pair(value, w)
        else:
            sim_values[key] = _number(value, w)
    try:
        base = SimulationParams.realistic() if preset == "realistic" else SimulationParams()
        kwargs["simulation"] = SimulationParams(**({f.name: getattr(base, f.name) for f in fields(base)} | sim_values))
    except ValueError as exc:
        raise _fail(f"{where}: simulation", str(exc)) from exc
    config = FleetConfig(**kwargs)
    check_tag_budget(config)
    return config


def _camera_model(value: Any, where: str) -> NominalCamera:
    data = _mapping(value, where, {f.name: 0 for f in fields(NominalCamera)})
    missing = [f.name for f in fields(NominalCamera) if f.name not in data]
    if missing:
        raise _fail(where, f"missing required key {missing[0]!r} (required: resolution, horizontal_fov, height)")
    width, height = _pair(data["resolution"], f"{where}.resolution")
    if width != int(width) or height != int(height) or width < 1 or height < 1:
        got = data["resolution"]
        raise _fail(f"{where}.resolution", f"expected two positive integers [width, height], got {got!r}")
    fov = _positive(data["horizontal_fov"], f"{where}.horizontal_fov")
    if fov >= 180:
        raise _fail(f"{where}.horizontal_fov", f"must be < 180 degrees, got {fov!r}")
    return NominalCamera((int(width), int(height)), fov, _positive(data["height"], f"{where}.height"))


def tag_budget(config: FleetConfig) -> TagBudget | None:
    """The tags' smallest size at the arena's edge: from the calibration file when it exists and OpenCV is
    installed, else from ``camera.model``; ``None`` when neither is available."""
    cam = config.camera
    if cam.calibration is not None and Path(cam.calibration).is_file():
        from sb3_maddpg.deploy.calibration import FloorCalibration

        try:
            calibration = FloorCalibration.load(cam.calibration)
            return calibrated_tag_pixels(
                calibration, config.arena_centre, config.arena_radius, cam.tag_size, cam.tag_height
            )
        except ImportError:  # no OpenCV on this machine: fall back to the nominal camera
            pass
    if cam.model is not None:
        return nominal_tag_pixels(cam.model, config.arena_radius, cam.tag_size, cam.tag_height)
    return None


def check_tag_budget(config: FleetConfig) -> TagBudget | None:
    """Raise :class:`FleetConfigError` when the configured arena cannot be tracked (see :func:`tag_budget`)."""
    budget = tag_budget(config)
    if budget is not None:
        problems = budget.problems(config.camera.tag_size, config.camera.min_tag_pixels)
        if problems:
            raise _fail(f"{config.source or 'fleet config'}: camera", "; ".join(problems))
    return budget


def _camera_source(value: Any, where: str) -> int | str:
    if isinstance(value, bool) or not isinstance(value, int | str):
        raise _fail(where, f"expected a camera index (integer) or a URL/path (string), got {value!r}")
    if isinstance(value, int) and value < 0:
        raise _fail(where, f"a camera index must be >= 0, got {value!r}")
    return value


def _path(value: Any, where: str, base_dir: Path | None) -> Path | None:
    if value is None:
        return None
    path = Path(_text(value, where)).expanduser()
    return path if path.is_absolute() or base_dir is None else base_dir / path


def _margin(value: Any, where: str) -> float:
    x = _positive(value, where)
    if x > 1.0:
        raise _fail(where, f"must be in (0, 1], got {value!r}")
    return x


def load_fleet_config(path: str | Path) -> FleetConfig:
    """Read and validate a fleet YAML file."""
    import yaml

    path = Path(path)
    if not path.is_file():
        raise FleetConfigError(f"fleet config {str(path)!r} does not exist")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise FleetConfigError(f"{path}: not valid YAML: {exc}") from exc
    return fleet_config_from_dict(data, source=str(path), base_dir=path.parent)


# --- builders ---------------------------------------------------------------------------------------
def build_simulated_fleet(
    config: FleetConfig, clock: Clock | None = None, seed: int | None = None, **param_overrides: Any
) -> SimulatedFleet:
    """A :class:`SimulatedFleet` with every robot of ``config`` (evader included), at the arena centre
    (call :meth:`SimulatedFleet.reset` to place them)."""
    params = config.simulation
    if param_overrides:
        params = SimulationParams(**({f.name: getattr(params, f.name) for f in fields(params)} | param_overrides))
    x, y = config.arena_centre
    robots = [SimRobot(r.name, r.tag_id, (x, y, 0.0)) for r in config.robots]
    return SimulatedFleet(
        robots, params=params, limits=config.drive, clock=clock, seed=config.seed if seed is None else seed
    )


def build_pose_source(config: FleetConfig) -> Any:
    """The overhead camera tracker (``sb3_maddpg.deploy.tracking.CameraPoseSource``; extra ``[camera]``)."""
    try:
        from sb3_maddpg.deploy.tracking import CameraPoseSource, RobotTag
    except ImportError as exc:
        raise RuntimeError(
            f"camera tracking is not available ({exc}); install the extra: pip install 'sb3-maddpg[camera]'"
        ) from exc
    cam = config.camera
    if cam.calibration is None or not Path(cam.calibration).is_file():
        what = "is required" if cam.calibration is None else f"file {str(cam.calibration)!r} does not exist"
        raise FleetConfigError(
            f"{config.source or 'fleet config'}: camera.calibration {what} for the real camera "
            "(make one with python -m sb3_maddpg.deploy.calibration, see docs/hardware-tracking.md)"
        )
    tags = [
        RobotTag(r.tag_id, cam.tag_size, cam.tag_height, r.name, r.tag_offset, r.tag_yaw_offset) for r in config.robots
    ]
    from sb3_maddpg.deploy.detector import AprilTagDetector

    source = int(cam.source) if isinstance(cam.source, str) and cam.source.strip().isdigit() else cam.source
    detector = AprilTagDetector(decimate=cam.decimate)
    return CameraPoseSource(source, cam.calibration, tags, detector, capture_settings=cam.capture_settings())


def build_backend(config: FleetConfig) -> Any:
    """The Vector fleet (``sb3_maddpg.deploy.vector.VectorFleet``; extra ``[vector]``) of driven robots."""
    try:
        from sb3_maddpg.deploy.vector import VectorFleet
    except ImportError as exc:
        raise RuntimeError(f"the Vector backend is not available ({exc}); pip install 'sb3-maddpg[vector]'") from exc
    missing = [r.name for r in config.driven_robots if r.vector is None]
    if missing:
        raise FleetConfigError(f"{config.source or 'fleet config'}: robots {missing} are driven and need a 'serial'")
    robots = [r.vector for r in config.driven_robots if r.vector is not None]
    v = config.vector
    return VectorFleet(
        robots,
        control_level=v.control_level,
        stop_timeout=v.stop_timeout,
        close_timeout=v.close_timeout,
        battery_period=v.battery_period,
        battery_timeout=v.battery_timeout,
        state_timeout=v.state_timeout,
        wheel_accel=v.wheel_accel,
        max_tread_speed=config.drive.tread_limit,
    )


def default_fleet_config(
    n_pursuers: int = 3,
    condition: int = 1,
    observation: str = "encircle",
    arena_radius: float = 2.0,
    preset: str = "realistic",
    seed: int = 0,
) -> FleetConfig:
    """A simulated fleet (``p0``.. and ``evader``, no serials): the default of the deploy callback.

    :param n_pursuers: number of pursuer robots (the model's number of agents).
    :param condition: Table 3 condition of the scenario.
    :param observation: the policy's observation.
    :param arena_radius: physical arena radius, metres.
    :param preset: ``"realistic"`` or ``"ideal"`` simulated testbed.
    :param seed: seed of the simulated fleet.
    """
    robots = [{"name": f"p{i}", "tag_id": i + 1, "role": "pursuer"} for i in range(n_pursuers)]
    robots.append({"name": "evader", "tag_id": 0, "role": "evader"})
    data = {
        "robots": robots,
        "arena": {"radius": arena_radius},
        "scenario": {"condition": condition, "observation": observation},
        "simulation": {"preset": preset, "seed": seed},
    }
    return fleet_config_from_dict(data, source="default fleet config")
