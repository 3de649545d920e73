"""The fleet YAML: robots, camera, arena, speeds, control rate, safety thresholds, simulated testbed.

:func:`load_fleet_config` reads a file and validates it with the pydantic models below, one per YAML
section (every bad key or value is reported with its location in the file, e.g. ``robots[1].serial``, and
what is accepted); the ``build_*`` functions turn a :class:`FleetConfig` into the backends. The real ones
(camera tracking, Vector SDK) are imported only when built, so the optional extras ``[camera]`` and
``[vector]`` are needed only on the lab machine. See ``deploy/fleet.example.yaml`` and docs/hardware.md for
a reference of every key.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, Strict, ValidationError, model_validator

from pursuit_evasion import ArenaConfig
from pursuit_evasion.observations import OBSERVATION_KINDS
from sb3_maddpg.common.validation import describe_validation_error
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


def _fail(where: str, message: str) -> FleetConfigError:
    return FleetConfigError(f"{where}: {message}")


# --- value types: numbers are never bools or strings, and always finite --------------------------------
Number = Annotated[float, Strict(), Field(allow_inf_nan=False)]
Positive = Annotated[float, Strict(), Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Strict(), Field(ge=0, allow_inf_nan=False)]
Text = Annotated[str, Strict(), Field(min_length=1, pattern=r"\S")]
Pair = tuple[Number, Number]


def _auto_is_none(value: Any) -> Any:
    """``"auto"`` means "computed" (``None``); any other string is refused with what is accepted."""
    if value == "auto":
        return None
    if isinstance(value, str):
        raise ValueError(f"expected 'auto' or a number > 0, got {value!r}")
    return value


AutoOrPositive = Annotated[Positive | None, BeforeValidator(_auto_is_none)]


def _camera_source(value: Any) -> Any:
    if isinstance(value, bool) or not isinstance(value, int | str):
        raise ValueError(f"expected a camera index (integer) or a URL/path (string), got {value!r}")
    if isinstance(value, int) and value < 0:
        raise ValueError(f"a camera index must be >= 0, got {value!r}")
    return value


class _Section(BaseModel):
    """A section of the YAML: unknown keys are errors, values cannot change after loading."""

    model_config = ConfigDict(extra="forbid", frozen=True, arbitrary_types_allowed=True)


# --- the sections -----------------------------------------------------------------------------------------
#: The keys of a robot in the YAML that say how to reach a Vector (``VectorRobotConfig``'s fields).
VECTOR_KEYS: tuple[str, ...] = ("serial", "ip", "port", "vector_name", "cert", "guid")


class RobotSpec(_Section):
    """One robot of the fleet (a ``robots`` entry).

    :param name: unique name (the key of tread commands).
    :param tag_id: id of the tag36h11 marker on it (unique).
    :param role: ``"pursuer"`` or ``"evader"``.
    :param vector: how to reach the robot when it is a Vector: the entry's ``serial``, ``ip``, ``port``,
        ``vector_name``, ``cert`` and ``guid`` keys, validated by
        :class:`~sb3_maddpg.deploy.vector.VectorRobotConfig`; ``None`` without a ``serial``. Needed for
        driven robots on hardware.
    :param evader_mode: for the evader: ``"scripted"`` (a Vector driven by the scripted evader) or
        ``"tracked"`` (only tracked: a robot or object moved by something else).
    :param tag_offset: tag centre in the robot frame (x forward, y left), metres; mount it on the drive
        centre, ~20 mm behind a Vector's origin, and leave (0, 0).
    :param tag_yaw_offset: direction of the tag's printed top edge in the robot frame, radians.
    """

    name: Text
    tag_id: Annotated[int, Strict(), Field(ge=0)]
    role: Literal["pursuer", "evader"]
    vector: VectorRobotConfig | None = None
    evader_mode: Literal["scripted", "tracked"] = "scripted"
    tag_offset: Pair = (0.0, 0.0)
    tag_yaw_offset: Number = 0.0

    @model_validator(mode="before")
    @classmethod
    def _connection(cls, data: Any) -> Any:
        """Gather the YAML's connection keys into one ``VectorRobotConfig`` (its own checks apply)."""
        if not isinstance(data, dict):
            return data
        data = dict(data)
        if "vector" in data:
            raise ValueError("unknown key 'vector'; give serial, ip, port, vector_name, cert, guid")
        connection = {key: data.pop(key) for key in VECTOR_KEYS if key in data}
        connection = {key: value for key, value in connection.items() if value is not None}
        if "evader_mode" in data and data.get("role") != "evader":
            raise ValueError("evader_mode is only valid for role 'evader'")
        if connection:
            if "serial" not in connection:
                raise ValueError(f"{sorted(connection)} given without a 'serial' (the robot's sdk_config.ini section)")
            data["vector"] = VectorRobotConfig.from_mapping({"name": data.get("name"), **connection})
        return data

    @property
    def driven(self) -> bool:
        """The controller sends tread commands to this robot."""
        return self.role == "pursuer" or self.evader_mode == "scripted"


class CameraModel(_Section):
    """``camera.model``: the camera before calibration (see :class:`~.tag_budget.NominalCamera`).

    :param resolution: image width and height, pixels.
    :param horizontal_fov: horizontal field of view, degrees.
    :param height: height of the lens above the floor, metres.
    """

    resolution: tuple[Annotated[int, Strict(), Field(ge=1)], Annotated[int, Strict(), Field(ge=1)]]
    horizontal_fov: Annotated[float, Strict(), Field(gt=0, lt=180)]
    height: Positive

    def nominal(self) -> NominalCamera:
        """The :class:`~.tag_budget.NominalCamera` it describes."""
        return NominalCamera(self.resolution, self.horizontal_fov, self.height)


class CameraSpec(_Section):
    """The overhead camera (``camera``).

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

    source: Annotated[int | str, BeforeValidator(_camera_source)] = 0
    calibration: Path | None = None
    tag_size: Positive = 0.04
    tag_height: NonNegative = 0.07
    fps: Positive = 30.0
    decimate: Annotated[float, Strict(), Field(ge=1.0, allow_inf_nan=False)] = 1.5
    exposure: Number | None = None
    focus: Number | None = None
    min_tag_pixels: Positive = MIN_TAG_PIXELS
    model: CameraModel | None = None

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


class SafetySpec(_Section):
    """When the runner stops the robots (``safety``).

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

    stale_frames: Annotated[int, Strict(), Field(ge=1)] = 3
    max_pose_age: Positive = 0.3
    stale_abort_after: NonNegative = 2.0
    geofence_margin: NonNegative = 0.1
    geofence_mode: Literal["pivot", "stop"] = "pivot"
    min_battery_volts: NonNegative = 3.6
    max_tick_overrun: NonNegative = 0.25


class VectorSpec(_Section):
    """Options of the Vector backend (``vector``; ``sb3_maddpg.deploy.vector.VectorFleet``).

    :param control_level: ``"default"`` (the robots' own safety reactions still win) or ``"override"``.
    :param stop_timeout: deadline of a stop of all robots, seconds.
    :param close_timeout: deadline of releasing control and disconnecting, seconds.
    :param battery_period: seconds between battery reads; ``None``: only on connect.
    :param battery_timeout: deadline of a battery read, seconds.
    :param state_timeout: the link counts as lost after this long without a robot-state event, seconds.
    :param wheel_accel: tread acceleration sent with every command, mm/s^2 (0: the firmware's).
    """

    control_level: Literal["default", "override"] = "default"
    stop_timeout: Positive = 0.5
    close_timeout: Positive = 3.0
    battery_period: Positive | None = 30.0
    battery_timeout: Positive = 2.0
    state_timeout: Positive | None = 2.0
    wheel_accel: NonNegative = 0.0


class _Arena(_Section):
    radius: Positive = 2.0
    centre: Pair = (0.0, 0.0)


class _Scenario(_Section):
    condition: Literal[1, 2, 3] = 1
    observation: Literal[OBSERVATION_KINDS] = "paper"  # the tuple's members (one list of the kinds)
    evader: Text = "voronoi"
    max_steps: Annotated[int, Strict(), Field(ge=1)] = 2500


class _Drive(_Section):
    track_width: Positive = DriveLimits().track_width
    tread_limit: Positive = DriveLimits().tread_limit
    max_turn_rate: Positive = DriveLimits().max_turn_rate


class _Speeds(_Section):
    pursuer: AutoOrPositive = None
    margin: Annotated[float, Strict(), Field(gt=0, le=1)] = 0.9


class _Control(_Section):
    rate: AutoOrPositive = None
    command_timeout: AutoOrPositive = None
    connect_timeout: Positive = 15.0
    first_pose_timeout: Positive = 5.0


class _Simulation(_Section):
    """``simulation``: a preset, then overrides of :class:`~.simulated.SimulationParams` (its own checks)."""

    preset: Literal["realistic", "ideal"] = "realistic"
    seed: Annotated[int, Strict(), Field(ge=0)] = 0
    camera_fps: Number | None = None
    position_noise: Number | None = None
    yaw_noise: Number | None = None
    tracking_latency: Number | None = None
    latency_jitter: Number | None = None
    drop_rate: Number | None = None
    miss_rate: Number | None = None
    command_latency: Number | None = None
    wheel_slip: Number | None = None
    speed_error: Number | None = None
    battery_volts: Number | None = None
    battery_drain: Number | None = None
    battery_low_volts: Number | None = None
    wall_radius: Positive | None = None
    wall_centre: Pair | None = None

    def params(self) -> SimulationParams:
        base = SimulationParams.realistic() if self.preset == "realistic" else SimulationParams()
        overrides = self.model_dump(exclude={"preset", "seed"}, exclude_unset=True)
        return SimulationParams(**({f.name: getattr(base, f.name) for f in fields(base)} | overrides))


class _FleetFile(_Section):
    """The whole YAML file."""

    robots: Annotated[list[RobotSpec], Field(min_length=1)]
    arena: _Arena = _Arena()
    scenario: _Scenario = _Scenario()
    camera: CameraSpec = CameraSpec()
    drive: _Drive = _Drive()
    speeds: _Speeds = _Speeds()
    control: _Control = _Control()
    safety: SafetySpec = SafetySpec()
    vector: VectorSpec = VectorSpec()
    simulation: _Simulation = _Simulation()


def _location(loc: tuple[int | str, ...]) -> str:
    """``("robots", 1, "serial")`` -> ``"robots[1].serial"``."""
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _accepted_keys(loc: tuple[int | str, ...]) -> list[str]:
    """The keys accepted where ``loc`` points (the fields of the section holding the unknown key)."""
    model: Any = _FleetFile
    for part in loc[:-1]:
        if isinstance(part, int):
            continue
        annotation = model.model_fields[part].annotation
        args = getattr(annotation, "__args__", ())
        candidates = [annotation, *args, *(getattr(a, "__args__", ()) for a in args)]
        flat = [c for c in candidates if isinstance(c, type)]
        model = next((c for c in flat if issubclass(c, BaseModel)), None)
        if model is None:
            return []
    keys = list(model.model_fields)
    return sorted([*(k for k in keys if k != "vector"), *VECTOR_KEYS] if model is RobotSpec else keys)


def _describe(error: Any) -> str:
    """One validation error as ``location: what is wrong (got value)``, with the fleet file's locations and, for an
    unknown key, the keys accepted there."""
    accepted = _accepted_keys(error["loc"]) if error["type"] == "extra_forbidden" else None
    return describe_validation_error(error, _location(error["loc"]), accepted)


def fleet_config_from_dict(data: Any, source: str | None = None, base_dir: Path | None = None) -> FleetConfig:
    """Validate a parsed fleet YAML; relative file paths are resolved against ``base_dir``.

    :param data: the parsed YAML (a mapping).
    :param source: the file it came from, for messages.
    :param base_dir: the directory relative paths (``camera.calibration``) are relative to.
    :raises FleetConfigError: one line per invalid value, each naming its location in the file.
    """
    where = source or "fleet config"
    if not isinstance(data, dict):
        raise _fail(where, f"expected a mapping of sections, got {type(data).__name__} {data!r}")
    try:
        file = _FleetFile.model_validate(data)
        simulation = file.simulation.params()
    except ValidationError as exc:
        raise FleetConfigError("\n".join(f"{where}: {_describe(e)}" for e in exc.errors())) from None
    except ValueError as exc:  # SimulationParams' own range checks
        raise _fail(f"{where}: simulation", str(exc)) from None
    camera = file.camera
    if camera.calibration is not None:
        path = camera.calibration.expanduser()
        if not path.is_absolute() and base_dir is not None:
            path = base_dir / path
        camera = camera.model_copy(update={"calibration": path})
    config = FleetConfig(
        robots=tuple(file.robots),
        arena_radius=file.arena.radius,
        arena_centre=file.arena.centre,
        condition=file.scenario.condition,
        observation=file.scenario.observation,
        evader_policy=file.scenario.evader,
        max_steps=file.scenario.max_steps,
        camera=camera,
        drive=DriveLimits(**file.drive.model_dump()),
        pursuer_speed=file.speeds.pursuer,
        speed_margin=file.speeds.margin,
        control_rate=file.control.rate,
        command_timeout=file.control.command_timeout,
        connect_timeout=file.control.connect_timeout,
        first_pose_timeout=file.control.first_pose_timeout,
        safety=file.safety,
        vector=file.vector,
        simulation=simulation,
        seed=file.simulation.seed,
        source=source,
    )
    check_tag_budget(config)
    return config


@dataclass(frozen=True)
class FleetConfig:
    """A validated fleet YAML.

    :param robots: every robot (at least 3 pursuers and exactly one evader).
    :param arena_radius: radius of the physical arena, metres.
    :param arena_centre: arena centre in the tracking frame, metres.
    :param condition: Table 3 condition of the scenario (1, 2, 3): sets the evader's speed ratio.
    :param observation: observation kind the policy reads (one of
        :data:`pursuit_evasion.observations.OBSERVATION_KINDS`).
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
    observation: str = "paper"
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
        if self.safety.geofence_margin >= self.arena_radius:
            raise _fail(
                f"{where}: safety.geofence_margin",
                f"{self.safety.geofence_margin} must be < arena.radius {self.arena_radius}",
            )


def tag_budget(config: FleetConfig) -> TagBudget | None:
    """The tags' smallest size at the arena's edge: from the calibration file when it exists and OpenCV is
    installed, else from ``camera.model``; ``None`` when neither is available."""
    cam = config.camera
    if cam.calibration is not None and Path(cam.calibration).is_file():
        from sb3_maddpg.deploy.calibration import FloorCalibration  # here: it needs OpenCV, an optional extra

        try:
            calibration = FloorCalibration.load(cam.calibration)
            return calibrated_tag_pixels(
                calibration, config.arena_centre, config.arena_radius, cam.tag_size, cam.tag_height
            )
        except ImportError:  # no OpenCV on this machine: fall back to the nominal camera
            pass
    if cam.model is not None:
        return nominal_tag_pixels(cam.model.nominal(), config.arena_radius, cam.tag_size, cam.tag_height)
    return None


def check_tag_budget(config: FleetConfig) -> TagBudget | None:
    """Raise :class:`FleetConfigError` when the configured arena cannot be tracked (see :func:`tag_budget`)."""
    budget = tag_budget(config)
    if budget is not None:
        problems = budget.problems(config.camera.tag_size, config.camera.min_tag_pixels)
        if problems:
            raise _fail(f"{config.source or 'fleet config'}: camera", "; ".join(problems))
    return budget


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
    observation: str = "paper",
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
