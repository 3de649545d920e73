"""A :class:`~sb3_maddpg.deploy.interfaces.FleetBackend` on real Anki Vector robots.

Built on the Vector SDK as maintained for wire-pod (PyPI ``wirepod-vector-sdk``, module ``anki_vector``;
``pip install sb3-maddpg[vector]``). The original ``anki-vector`` 0.6.0 does not import on Python >= 3.10.

Every SDK call goes through ``anki_vector.AsyncRobot``, whose methods return futures, and is awaited with
``future.result(timeout)``: no call can block the controller longer than its deadline (the synchronous
``Robot`` has no per-call deadline). What the SDK does and does not notice, measured against the fake robot
of ``tests/deploy/fake_vector_robot.py`` and described in ``docs/hardware-vector.md``:

- a robot that stops answering: the call's future times out (no SDK error at all);
- a robot that drops off the network: ``VectorUnavailableException`` on the next call, and the
  ``robot_state`` event stream stops (this backend treats a silent stream as a lost link);
- behaviour control taken back by the robot: ``control_lost_event`` is set and pending commands are
  cancelled; later commands would wait 10 s for control, so this backend refuses them at once;
- ``Robot.disconnect()`` after a lost link raises a raw gRPC error and leaves the SDK's threads running;
  :meth:`VectorFleet.close` finishes the teardown.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import ipaddress
import logging
import math
import re
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from types import MappingProxyType
from typing import Any

from sb3_maddpg.deploy.drive import VECTOR_TREAD_LIMIT_MM_S, validate_treads
from sb3_maddpg.deploy.interfaces import FleetError, RobotHealth

logger = logging.getLogger(__name__)

#: ``control_level`` values -> ``anki_vector.connection.ControlPriorityLevel`` member names (read-only).
CONTROL_LEVELS: Mapping[str, str] = MappingProxyType(
    {"default": "DEFAULT_PRIORITY", "override": "OVERRIDE_BEHAVIORS_PRIORITY"}
)

_HOSTNAME = re.compile(
    r"^(?=.{1,253}$)[A-Za-z0-9]([A-Za-z0-9-]{0,61}[A-Za-z0-9])?(\.[A-Za-z0-9]([A-Za-z0-9-]{0,61}[A-Za-z0-9])?)*$"
)
# Battery level reported by the robot when low (anki_vector.messaging.protocol.BATTERY_LEVEL_LOW).
_BATTERY_LEVEL_LOW = 1


def import_vector_sdk() -> Any:
    """Import and return the ``anki_vector`` module, or raise ``ImportError`` saying what to install."""
    hint = (
        "the Vector backend needs the wire-pod Vector SDK: pip install sb3-maddpg[vector] "
        "(PyPI wirepod-vector-sdk; the old anki-vector 0.6.0 does not work on Python >= 3.10, "
        "and both install the module anki_vector, so uninstall anki-vector first)"
    )
    try:
        import anki_vector
        import anki_vector.connection
        import anki_vector.events
        import anki_vector.exceptions
    except ImportError as exc:
        raise ImportError(hint) from exc
    except Exception as exc:  # the 2019 anki-vector fails inside its protobuf files, not with ImportError
        raise ImportError(f"importing anki_vector failed ({type(exc).__name__}: {exc}); {hint}") from exc
    return anki_vector


@dataclass(frozen=True)
class VectorRobotConfig:
    """How to reach one Vector.

    The SDK always reads the robot's section (named by its serial number) from
    ``~/.anki_vector/sdk_config.ini``, which wire-pod's SDK setup writes; the optional fields below override
    that section's values. See ``docs/hardware-vector.md``.

    :param name: the robot's name in the fleet (the key of ``send`` and ``health``), e.g. ``"pursuer0"``.
    :param serial: the Vector's serial number, e.g. ``"00e20100"`` (the ``sdk_config.ini`` section).
    :param ip: IP address or host name of the robot; ``None``: the section's ``ip``.
    :param port: gRPC port; ``None``: the section's ``port``, else 443.
    :param vector_name: the Vector's own name, e.g. ``"Vector-A1B2"``, which its certificate is issued for;
        ``None``: the section's ``name``.
    :param cert: path of the robot's certificate file; ``None``: the section's ``cert``.
    :param guid: the SDK token that wire-pod issued for this robot; ``None``: the section's ``guid``.
    """

    name: str
    serial: str
    ip: str | None = None
    port: int | None = None
    vector_name: str | None = None
    cert: str | None = None
    guid: str | None = None

    def __post_init__(self) -> None:
        for field_name in ("name", "serial"):
            value = getattr(self, field_name)
            if not isinstance(value, str) or not value.strip() or value != value.strip():
                raise ValueError(f"VectorRobotConfig.{field_name} must be a non-empty string, got {value!r}")
        if any(c.isspace() or c in "[]" for c in self.serial):
            raise ValueError(f"VectorRobotConfig.serial must not contain spaces or brackets, got {self.serial!r}")
        if self.ip is not None and not _valid_host(self.ip):
            raise ValueError(
                f"VectorRobotConfig.ip of robot {self.name!r} must be an IP address or host name without "
                f"a port (give the port in 'port'), got {self.ip!r}"
            )
        if self.port is not None and (
            isinstance(self.port, bool) or not isinstance(self.port, int) or not 1 <= self.port <= 65535
        ):
            raise ValueError(
                f"VectorRobotConfig.port of robot {self.name!r} must be an int in 1..65535, got {self.port!r}"
            )
        for field_name in ("vector_name", "cert", "guid"):
            value = getattr(self, field_name)
            if value is not None and (not isinstance(value, str) or not value.strip()):
                raise ValueError(
                    f"VectorRobotConfig.{field_name} of robot {self.name!r} must be a non-empty string or "
                    f"None, got {value!r}"
                )

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> VectorRobotConfig:
        """Build from a mapping (e.g. one robot of a fleet YAML); unknown keys raise ``ValueError``."""
        if not isinstance(data, Mapping):
            raise ValueError(f"a Vector robot config must be a mapping, got {data!r}")
        allowed = [f.name for f in fields(cls)]
        unknown = sorted(set(data) - set(allowed))
        if unknown:
            raise ValueError(f"unknown Vector robot config key(s) {unknown} in {dict(data)!r}; allowed: {allowed}")
        missing = [key for key in ("name", "serial") if key not in data]
        if missing:
            raise ValueError(f"Vector robot config {dict(data)!r} lacks {missing}")
        values = dict(data)
        if isinstance(values.get("serial"), int) and not isinstance(values["serial"], bool):
            raise ValueError(
                f"serial {values['serial']!r} of robot {values.get('name')!r} must be a string (quote it in "
                "YAML: a serial such as 00e20100 would lose its leading zeros)"
            )
        if isinstance(values.get("cert"), Path):
            values["cert"] = str(values["cert"])
        return cls(**values)

    def sdk_overrides(self) -> dict[str, str]:
        """The fields that override the ``sdk_config.ini`` section, as the SDK's ``config`` argument."""
        overrides = {"name": self.vector_name, "cert": self.cert, "guid": self.guid}
        out = {key: value for key, value in overrides.items() if value is not None}
        if self.port is not None:
            out["port"] = str(self.port)
        return out


def _valid_host(host: Any) -> bool:
    if not isinstance(host, str):
        return False
    try:
        ipaddress.ip_address(host)
        return ":" not in host  # the SDK appends ":port", so IPv6 literals cannot work
    except ValueError:
        return bool(_HOSTNAME.match(host))


def _describe(exc: BaseException) -> str:
    """One line naming an exception (SDK messages span several lines)."""
    text = " ".join(str(exc).split())
    if len(text) > 300:
        text = text[:297] + "..."
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _check_seconds(name: str, value: Any, allow_none: bool = False, allow_zero: bool = False) -> float | None:
    if value is None and allow_none:
        return None
    ok = isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
    if not ok or value < 0 or (value == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be a finite number {bound}{' or None' if allow_none else ''}, got {value!r}")
    return float(value)


def _robot_configs(robots: Any) -> list[VectorRobotConfig]:
    """``VectorFleet``'s ``robots`` argument as a list of configs."""
    if isinstance(robots, Mapping) or not isinstance(robots, Sequence) or isinstance(robots, str | bytes):
        raise ValueError(f"robots must be a sequence of robot configs (or mappings of their fields), got {robots!r}")
    configs = [r if isinstance(r, VectorRobotConfig) else VectorRobotConfig.from_mapping(r) for r in robots]
    if not configs:
        raise ValueError("robots must name at least one robot, got none")
    return configs


class _Link:
    """Runtime state of one robot: the SDK object, link and control status, battery cache, last error.

    :param config: the robot's configuration.
    """

    def __init__(self, config: VectorRobotConfig) -> None:
        self.config = config
        self.robot: Any = None
        self.lock = threading.Lock()
        self.last_state = 0.0  # monotonic time of the last robot_state event
        self.failed_at: float | None = None  # monotonic time of the last link failure (timeout, unreachable)
        self.last_error: str | None = None
        self.battery_volts: float | None = None
        self.battery_low = False
        self.battery_read_at: float | None = None
        self.battery_future: concurrent.futures.Future | None = None
        self.battery_asked_at = 0.0
        self.state_callback: Callable[..., None] | None = None

    @property
    def name(self) -> str:
        return self.config.name

    def on_state(self, *_args: Any) -> None:
        self.last_state = time.monotonic()

    def record(self, error: str, link_failed: bool) -> None:
        with self.lock:
            self.last_error = error
            if link_failed:
                self.failed_at = time.monotonic()

    def record_success(self) -> None:
        with self.lock:
            self.failed_at = None

    def connected(self, state_timeout: float | None, now: float) -> bool:
        if self.robot is None:
            return False
        with self.lock:
            failed_at = self.failed_at
        if failed_at is not None and self.last_state <= failed_at:
            return False
        return state_timeout is None or now - self.last_state <= state_timeout

    def has_control(self) -> bool:
        robot = self.robot
        try:
            return robot is not None and robot.conn.control_granted_event.is_set()
        except Exception:  # a torn-down SDK object
            return False


class VectorFleet:
    """Anki Vector robots driven through the wire-pod Vector SDK (``AsyncRobot``, a deadline on every call).

    Behaviour control is requested on :meth:`connect` and released on :meth:`close`. :meth:`send` issues all
    robots' wheel commands at once and waits for them within one deadline. A robot that lost its link or its
    behaviour control is refused at once (the SDK would otherwise hold the command up to 10 s waiting for
    control). :meth:`health` never blocks: the battery is read in the background every ``battery_period``
    seconds. Every failure is a :class:`~sb3_maddpg.deploy.interfaces.FleetError` naming the robot.

    :param robots: the robots, in the controller's order: a sequence of :class:`VectorRobotConfig` objects
        or of mappings of its fields (``name``, ``serial``, ``ip``, ``port``, ``vector_name``, ``cert``,
        ``guid``).
    :param control_level: behaviour-control priority: ``"default"`` (the robot's safety reactions, such as
        cliff avoidance and returning to the charger on low battery, still win) or ``"override"`` (the
        program overrides them; the robot will drive off a table).
    :param stop_timeout: deadline of :meth:`stop_all`, seconds, for all robots together.
    :param close_timeout: deadline of :meth:`close` after its stop (release control, disconnect), seconds.
    :param battery_period: seconds between background battery reads; ``None``: read once on connect only.
    :param battery_timeout: deadline of a battery read, seconds; a slower read counts as a link failure.
    :param state_timeout: the link counts as lost when no ``robot_state`` event (the SDK's event stream,
        which a Vector sends continuously) arrived for this many seconds; ``None``: do not watch the stream.
    :param wheel_accel: tread acceleration sent with every command, mm/s^2 (``0``: the firmware's default).
    :param max_tread_speed: largest tread speed accepted by :meth:`send`, mm/s (Vector: 220).
    """

    def __init__(
        self,
        robots: Sequence[VectorRobotConfig | Mapping[str, Any]],
        control_level: str = "default",
        stop_timeout: float = 0.5,
        close_timeout: float = 3.0,
        battery_period: float | None = 30.0,
        battery_timeout: float = 2.0,
        state_timeout: float | None = 2.0,
        wheel_accel: float = 0.0,
        max_tread_speed: float = VECTOR_TREAD_LIMIT_MM_S,
    ) -> None:
        configs = _robot_configs(robots)
        for attr in ("name", "serial"):
            values = [getattr(c, attr) for c in configs]
            duplicates = sorted({v for v in values if values.count(v) > 1})
            if duplicates:
                raise ValueError(f"robot {attr}s must be unique, got duplicates {duplicates}")
        for config in configs:
            if config.cert is not None and not Path(config.cert).is_file():
                raise ValueError(f"cert {config.cert!r} of robot {config.name!r} is not a file")
        if control_level not in CONTROL_LEVELS:
            raise ValueError(f"control_level must be one of {sorted(CONTROL_LEVELS)}, got {control_level!r}")
        self._sdk = import_vector_sdk()
        self._control_level = getattr(self._sdk.connection.ControlPriorityLevel, CONTROL_LEVELS[control_level])
        self.stop_timeout = _check_seconds("stop_timeout", stop_timeout)
        self.close_timeout = _check_seconds("close_timeout", close_timeout)
        self.battery_period = _check_seconds("battery_period", battery_period, allow_none=True)
        self.battery_timeout = _check_seconds("battery_timeout", battery_timeout)
        self.state_timeout = _check_seconds("state_timeout", state_timeout, allow_none=True)
        self.wheel_accel = _check_seconds("wheel_accel", wheel_accel, allow_zero=True)
        self.max_tread_speed = _check_seconds("max_tread_speed", max_tread_speed)
        self._configs = tuple(configs)
        self._links = {c.name: _Link(c) for c in configs}
        self._lock = threading.RLock()  # serialises connect and close (re-entrant: close from a signal handler)
        self._connected = False

    @property
    def robot_names(self) -> tuple[str, ...]:
        """Names of the robots, in the order given."""
        return tuple(c.name for c in self._configs)

    @property
    def configs(self) -> tuple[VectorRobotConfig, ...]:
        """The robots' configurations, in order."""
        return self._configs

    # -- connect ---------------------------------------------------------------------------------------------
    def connect(self, timeout: float) -> None:
        """Connect to every robot (all at once) and take behaviour control within ``timeout`` seconds.

        On any failure every robot is disconnected again and :class:`FleetError` names the robots that failed.
        """
        timeout = _check_seconds("timeout", timeout)
        with self._lock:
            if self._connected:
                raise FleetError("connect() called while connected; close() first")
            deadline = time.monotonic() + timeout
            errors: dict[str, str] = {}
            attempts: dict[str, _ConnectAttempt] = {}
            for name, link in self._links.items():
                try:
                    robot = self._sdk.AsyncRobot(
                        link.config.serial,
                        ip=link.config.ip,
                        config=link.config.sdk_overrides(),
                        default_logging=False,
                        behavior_control_level=self._control_level,
                    )
                except Exception as exc:  # configuration errors of the SDK
                    ini = Path.home() / ".anki_vector" / "sdk_config.ini"
                    errors[name] = (
                        f"cannot configure the SDK for serial {link.config.serial!r} ({_describe(exc)}); "
                        f"check the [{link.config.serial}] section of {ini}"
                    )
                    continue
                attempts[name] = _ConnectAttempt(robot, timeout, self._teardown_robot)
            if errors:  # nothing was started yet: the SDK objects open no connection before connect()
                names = [n for n in self.robot_names if n in errors]
                raise FleetError(f"connect failed: {errors[names[0]]}", robot=names[0])
            for attempt in attempts.values():
                attempt.thread.start()
            for name, attempt in attempts.items():
                attempt.thread.join(max(0.0, deadline - time.monotonic()))
                error = attempt.finish()
                if error is not None:
                    errors[name] = error
                else:
                    self._attach(self._links[name], attempt.robot)
            if errors:
                self._teardown_all(self.close_timeout)
                names = [n for n in self.robot_names if n in errors]
                detail = "; ".join(f"{n}: {errors[n]}" for n in names[1:])
                raise FleetError(
                    f"connect failed: {errors[names[0]]}" + (f"; also {detail}" if detail else ""),
                    robot=names[0],
                )
            self._connected = True
            self._read_batteries(max(0.0, min(self.battery_timeout, deadline - time.monotonic())))

    def _attach(self, link: _Link, robot: Any) -> None:
        link.robot = robot
        link.last_state = time.monotonic()  # SDK's connect waited for a first robot_state
        link.failed_at = None
        link.last_error = None
        link.battery_future = None
        link.battery_read_at = None
        link.state_callback = link.on_state
        try:
            robot.events.subscribe(link.state_callback, self._sdk.events.Events.robot_state)
        except Exception as exc:
            link.record(f"cannot watch the event stream ({_describe(exc)})", link_failed=False)

    def _read_batteries(self, wait: float) -> None:
        now = time.monotonic()
        for link in self._links.values():
            self._start_battery_read(link, now)
        deadline = now + wait
        for link in self._links.values():
            future = link.battery_future
            if future is not None:
                with contextlib.suppress(Exception):  # the outcome is recorded by _poll_battery
                    future.result(max(0.0, deadline - time.monotonic()))
                self._poll_battery(link, time.monotonic())

    # -- send ------------------------------------------------------------------------------------------------
    def send(self, treads: Mapping[str, tuple[float, float]], timeout: float) -> None:
        """Set ``{name: (left_mm_s, right_mm_s)}``: all commands issued at once, awaited within ``timeout``.

        Bad input (unknown robot, not two finite numbers, beyond ``max_tread_speed``) raises ``ValueError``
        before anything is sent. A robot that failed raises :class:`FleetError` (after the other robots'
        commands were issued and awaited).
        """
        timeout = _check_seconds("timeout", timeout)
        commands = self._validate(treads)
        if not self._connected:
            raise FleetError("send() before connect() (or after close())")
        deadline = time.monotonic() + timeout
        now = time.monotonic()
        errors: dict[str, str] = {}
        futures: dict[str, concurrent.futures.Future] = {}
        for name, (left, right) in commands.items():
            link = self._links[name]
            refusal = self._refusal(link, now)
            if refusal is not None:
                errors[name] = refusal
                continue
            try:
                futures[name] = link.robot.motors.set_wheel_motors(left, right, self.wheel_accel, self.wheel_accel)
            except Exception as exc:
                errors[name] = f"wheel command failed ({_describe(exc)})"
                link.record(errors[name], link_failed=False)
        for name, future in futures.items():
            error = self._await(self._links[name], future, deadline, timeout, "wheel command")
            if error is not None:
                errors[name] = error
        if errors:
            names = [n for n in self.robot_names if n in errors]
            others = "; ".join(f"{n}: {errors[n]}" for n in names[1:])
            raise FleetError(errors[names[0]] + (f"; also {others}" if others else ""), robot=names[0])

    def _validate(self, treads: Mapping[str, tuple[float, float]]) -> dict[str, tuple[float, float]]:
        return validate_treads(treads, self.robot_names, self.max_tread_speed)

    def _refusal(self, link: _Link, now: float) -> str | None:
        if link.robot is None:
            return "not connected"
        if not link.connected(self.state_timeout, now):
            return "link lost (" + (link.last_error or f"no robot_state event for {self.state_timeout} s") + ")"
        if not link.has_control():
            return "behaviour control lost (the robot's own behaviours took over)"
        return None

    def _await(
        self, link: _Link, future: concurrent.futures.Future, deadline: float, timeout: float, what: str
    ) -> str | None:
        """Wait for an SDK future until ``deadline``; record and return the error, ``None`` on success."""
        exceptions = self._sdk.exceptions
        try:
            future.result(max(0.0, deadline - time.monotonic()))
        except concurrent.futures.TimeoutError:
            future.cancel()
            error = f"{what}: no reply within {timeout:.3g} s"
            link.record(error, link_failed=True)
            return error
        except (concurrent.futures.CancelledError, asyncio.CancelledError):
            error = f"{what} cancelled by the SDK (behaviour control lost)"
            link.record(error, link_failed=False)
            return error
        except (exceptions.VectorUnavailableException, exceptions.VectorTimeoutException) as exc:
            error = f"{what}: robot unreachable ({_describe(exc)})"
            link.record(error, link_failed=True)
            return error
        except Exception as exc:  # any SDK error becomes a FleetError
            error = f"{what} failed ({_describe(exc)})"
            link.record(error, link_failed=False)
            return error
        link.record_success()
        return None

    # -- stop ------------------------------------------------------------------------------------------------
    def stop_all(self) -> dict[str, str]:
        """Send ``stop_all_motors`` to every robot at once; wait at most ``stop_timeout`` s. Never raises.

        Robots that stopped answering or whose link looks lost are still sent the stop (they may still be
        driving their last command). Robots that lost behaviour control are not: the SDK would hold their
        stop until control came back (up to 10 s), and meanwhile the robot's own behaviours drive it.

        :return: robot name -> why its stop was not confirmed, for every robot not known to be stopped.
        """
        unreached: dict[str, str] = {}
        try:
            deadline = time.monotonic() + self.stop_timeout
            futures: dict[str, concurrent.futures.Future] = {}
            for name, link in self._links.items():
                robot = link.robot
                if robot is None:
                    unreached[name] = "not connected"
                    continue
                if not link.has_control():
                    unreached[name] = "behaviour control lost: the robot's own behaviours drive it"
                    logger.warning("Vector %s: stop skipped, behaviour control is lost", name)
                    continue
                try:
                    futures[name] = robot.motors.stop_all_motors()
                except Exception as exc:
                    unreached[name] = f"stop failed ({_describe(exc)})"
                    link.record(unreached[name], link_failed=False)
            for name, future in futures.items():
                error = self._await(self._links[name], future, deadline, self.stop_timeout, "stop")
                if error is not None:
                    unreached[name] = error
                    logger.warning("Vector %s: %s", name, error)
        except Exception as exc:  # stop_all must never raise
            logger.exception("stop_all failed")
            for name in self.robot_names:
                unreached.setdefault(name, f"stop_all failed ({_describe(exc)})")
        return {name: unreached[name] for name in self.robot_names if name in unreached}

    # -- health ----------------------------------------------------------------------------------------------
    def health(self) -> dict[str, RobotHealth]:
        """Every robot's health, without blocking; starts a background battery read when one is due."""
        now = time.monotonic()
        out = {}
        for name, link in self._links.items():
            self._poll_battery(link, now)
            connected = link.connected(self.state_timeout, now)
            if connected and self.battery_period is not None:
                due = link.battery_read_at is None or now - link.battery_read_at >= self.battery_period
                if due and link.battery_future is None and now - link.battery_asked_at >= self.battery_timeout:
                    self._start_battery_read(link, now)
            with link.lock:
                out[name] = RobotHealth(
                    connected=connected,
                    has_control=connected and link.has_control(),
                    battery_volts=link.battery_volts,
                    battery_low=link.battery_low,
                    last_error=link.last_error,
                )
        return out

    def _start_battery_read(self, link: _Link, now: float) -> None:
        robot = link.robot
        if robot is None or link.battery_future is not None:
            return
        link.battery_asked_at = now
        try:
            link.battery_future = robot.get_battery_state()
        except Exception as exc:
            link.record(f"battery read failed ({_describe(exc)})", link_failed=False)

    def _poll_battery(self, link: _Link, now: float) -> None:
        future = link.battery_future
        if future is None:
            return
        if not future.done():
            if now - link.battery_asked_at > self.battery_timeout:
                link.battery_future = None
                future.cancel()
                link.record(f"battery read: no reply within {self.battery_timeout:.3g} s", link_failed=True)
            return
        link.battery_future = None
        error = self._await(link, future, now, self.battery_timeout, "battery read")
        if error is None:
            state = future.result()
            with link.lock:
                link.battery_volts = float(state.battery_volts)
                link.battery_low = int(state.battery_level) == _BATTERY_LEVEL_LOW
                link.battery_read_at = now

    # -- close -----------------------------------------------------------------------------------------------
    def close(self) -> None:
        """Stop every robot, release behaviour control and disconnect. Idempotent; never raises."""
        try:
            with self._lock:
                if not self._connected and all(link.robot is None for link in self._links.values()):
                    return
                self._connected = False
                self.stop_all()
                self._teardown_all(self.close_timeout)
        except Exception:  # close must never raise
            logger.exception("close failed")

    def __enter__(self) -> VectorFleet:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def _teardown_all(self, timeout: float) -> None:
        """Release and disconnect every attached robot concurrently, waiting at most ``timeout`` s."""
        deadline = time.monotonic() + timeout
        threads = []
        now = time.monotonic()
        for link in self._links.values():
            alive = link.connected(self.state_timeout, now)
            robot, link.robot = link.robot, None
            if robot is None:
                continue
            if link.state_callback is not None:
                with contextlib.suppress(Exception):
                    robot.events.unsubscribe(link.state_callback, self._sdk.events.Events.robot_state)
                link.state_callback = None
            release_wait = min(1.0, timeout / 2) if alive else min(0.1, timeout / 2)
            thread = threading.Thread(
                target=self._teardown_robot,
                args=(robot, release_wait),
                name=f"vector-close-{link.name}",
                daemon=True,
            )
            thread.start()
            threads.append((link.name, thread))
        for name, thread in threads:
            thread.join(max(0.0, deadline - time.monotonic()))
            if thread.is_alive():
                logger.warning(
                    "Vector %s: disconnect did not finish within %.3g s (left to a daemon thread)",
                    name,
                    timeout,
                )

    @staticmethod
    def _teardown_robot(robot: Any, release_wait: float) -> None:
        """Release control, disconnect, and finish what the SDK's disconnect leaves running. Never raises."""
        conn = robot.conn
        thread = getattr(conn, "_thread", None)
        loop = getattr(conn, "_loop", None)
        events = robot.events
        events_thread = getattr(events, "_thread", None)
        events_loop = getattr(events, "_loop", None)
        # A dead link cannot confirm the release. release_control sets the SDK's control level to None
        # first, which also makes disconnect() skip the vision calls that would wait 10 s for control.
        if loop is not None and not loop.is_closed():  # closed: the connection failed, nothing to release
            with contextlib.suppress(Exception):
                conn.release_control(timeout=release_wait).result(release_wait + 0.5)
        try:
            robot.disconnect()
        except Exception:  # raises a raw gRPC error after a lost link, before closing the connection
            with contextlib.suppress(Exception):
                conn.close()
        # wirepod-vector-sdk 0.8.1: a failed disconnect() leaves the event thread running, and
        # Connection.close() fails on its own cancelled task, so it never closes the channel nor ends its
        # thread. Finish both here (private attributes, hence every getattr).
        events_done = getattr(events, "_done_signal", None)
        if events_loop is not None and events_done is not None and not events_loop.is_closed():
            with contextlib.suppress(Exception):
                events_loop.call_soon_threadsafe(events_done.set)
        if events_thread is not None and events_thread is not threading.current_thread():
            events_thread.join(1.0)
        channel = getattr(conn, "_channel", None)
        done = getattr(conn, "_done_signal", None)
        if loop is not None and not loop.is_closed() and done is not None:

            async def finish() -> None:
                try:
                    if channel is not None:
                        await asyncio.wait_for(channel.close(), 1.0)
                finally:
                    done.set()

            with contextlib.suppress(Exception):
                asyncio.run_coroutine_threadsafe(finish(), loop).result(1.5)
        if thread is not None and thread is not threading.current_thread():
            thread.join(1.0)


class _ConnectAttempt:
    """``robot.connect`` on a daemon thread; an attempt that outlives its deadline tears its robot down.

    :param robot: the ``AsyncRobot``.
    :param timeout: passed to ``robot.connect``.
    :param teardown: called as ``teardown(robot, release_wait)`` for an abandoned, late-succeeding attempt.
    """

    def __init__(self, robot: Any, timeout: float, teardown: Callable[[Any, float], None]) -> None:
        self.robot = robot
        self._timeout = timeout
        self._teardown = teardown
        self._lock = threading.Lock()
        self._done = False
        self._abandoned = False
        self._error: BaseException | None = None
        self.thread = threading.Thread(target=self._run, name="vector-connect", daemon=True)

    def _run(self) -> None:
        try:
            self.robot.connect(timeout=self._timeout)
        except BaseException as exc:  # reported to the caller of connect
            error: BaseException | None = exc
        else:
            error = None
        with self._lock:
            self._done = True
            self._error = error
            abandoned = self._abandoned
        if abandoned or error is not None:
            self._teardown(self.robot, 0.1)

    def finish(self) -> str | None:
        """After the join: the error text, or ``None`` if connected; an unfinished attempt is abandoned."""
        with self._lock:
            if not self._done:
                self._abandoned = True
                return f"no connection within {self._timeout:.3g} s"
            if self._error is not None:
                return f"cannot connect ({_describe(self._error)})"
            return None
