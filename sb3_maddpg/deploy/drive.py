"""Differential drive: unicycle commands to tread speeds, and treads back to motion.

Units: tread speeds and linear speeds in mm/s, the track width in mm, turn rates in rad/s, poses in
metres and radians (arena coordinates, as :class:`~sb3_maddpg.deploy.interfaces.PoseFrame`).
Every function is pure and broadcasts over any leading shape (one robot or a whole fleet).

For a robot with track width ``b`` driving at linear speed ``v`` and turn rate ``omega``::

    left = v - omega * b / 2        right = v + omega * b / 2

A tread cannot exceed ``tread_limit``. When a tread would saturate the turn rate is kept and the linear
speed is lowered (the turn command is what the policy controls; the speed is constant anyway). Only when
the turn alone needs more than the limit (``|omega| * b / 2 > tread_limit``), or exceeds the firmware's
turn cap, is ``omega`` clipped, and the result says so.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass

import numpy as np

from pursuit_evasion.geometry import wrap_angle

__all__ = [
    "validate_treads",
    "VECTOR_MAX_TURN_RATE",
    "VECTOR_TRACK_WIDTH_MM",
    "VECTOR_TREAD_LIMIT_MM_S",
    "DriveLimits",
    "TreadCommand",
    "integrate_treads",
    "treads_to_unicycle",
    "unicycle_to_treads",
]

#: Vector's track width, mm (robot firmware source; see docs/hardware.md).
VECTOR_TRACK_WIDTH_MM = 46.0
#: Vector's tread speed limit, mm/s.
VECTOR_TREAD_LIMIT_MM_S = 220.0
#: Vector's firmware turn cap, rad/s (300 deg/s).
VECTOR_MAX_TURN_RATE = math.radians(300.0)


@dataclass(frozen=True)
class DriveLimits:
    """Geometry and limits of a differential-drive robot.

    :param track_width: distance between the two treads' contact lines, mm (Vector: 46).
    :param tread_limit: largest tread speed magnitude, mm/s (Vector: 220).
    :param max_turn_rate: largest turn rate the firmware accepts, rad/s (Vector: 300 deg/s).
    """

    track_width: float = VECTOR_TRACK_WIDTH_MM
    tread_limit: float = VECTOR_TREAD_LIMIT_MM_S
    max_turn_rate: float = VECTOR_MAX_TURN_RATE

    def __post_init__(self) -> None:
        for name in ("track_width", "tread_limit", "max_turn_rate"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"DriveLimits.{name} must be a finite number > 0, got {value!r}")

    @property
    def half_track(self) -> float:
        """Half the track width, mm."""
        return 0.5 * self.track_width

    def max_unsaturated_turn_rate(self, speed: float) -> float:
        """Largest turn rate (rad/s) at linear speed ``speed`` (mm/s) with neither tread saturated."""
        return min(self.max_turn_rate, max(self.tread_limit - abs(speed), 0.0) / self.half_track)


@dataclass(frozen=True)
class TreadCommand:
    """Result of :func:`unicycle_to_treads`; every field has the broadcast shape of the inputs.

    :param left: left tread speed, mm/s.
    :param right: right tread speed, mm/s.
    :param speed: linear speed actually commanded (after lowering), mm/s.
    :param turn_rate: turn rate actually commanded (after any clipping), rad/s.
    :param saturated: a tread would have exceeded the limit (speed lowered or turn rate clipped).
    :param turn_clipped: the turn rate itself had to be clipped (the turn alone saturates a tread, or the
        firmware turn cap was exceeded): the robot turns more slowly than asked.
    """

    left: np.ndarray
    right: np.ndarray
    speed: np.ndarray
    turn_rate: np.ndarray
    saturated: np.ndarray
    turn_clipped: np.ndarray

    @property
    def treads(self) -> np.ndarray:
        """``[..., 2]`` array of (left, right), mm/s."""
        return np.stack([self.left, self.right], axis=-1)

    @property
    def n_saturated(self) -> int:
        """Number of saturation events in this command (one per robot that saturated)."""
        return int(np.count_nonzero(self.saturated))


def unicycle_to_treads(speed: np.ndarray | float, turn_rate: np.ndarray | float, limits: DriveLimits) -> TreadCommand:
    """Tread speeds for a linear speed (mm/s) and turn rate (rad/s), within ``limits``.

    Keeps ``turn_rate`` and lowers ``|speed|`` when a tread would saturate; clips ``turn_rate`` only when
    it alone saturates a tread or exceeds ``limits.max_turn_rate`` (then the speed is zero or lowered to
    fit). Non-finite inputs raise ``ValueError``.
    """
    v = np.asarray(speed, dtype=np.float64)
    w = np.asarray(turn_rate, dtype=np.float64)
    v, w = np.broadcast_arrays(v, w)
    if not (np.all(np.isfinite(v)) and np.all(np.isfinite(w))):
        raise ValueError(f"speed and turn_rate must be finite, got speed={v!r}, turn_rate={w!r}")
    half = limits.half_track
    w_cap = min(limits.max_turn_rate, limits.tread_limit / half)
    turn_clipped = np.abs(w) > w_cap
    w_out = np.clip(w, -w_cap, w_cap)
    spin = np.abs(w_out) * half
    v_room = np.maximum(limits.tread_limit - spin, 0.0)
    speed_lowered = np.abs(v) > v_room
    v_out = np.clip(v, -v_room, v_room)
    limit = limits.tread_limit  # the clip only removes float rounding: |v| + |w| b/2 <= limit already
    return TreadCommand(
        left=np.clip(v_out - w_out * half, -limit, limit),
        right=np.clip(v_out + w_out * half, -limit, limit),
        speed=v_out,
        turn_rate=w_out,
        saturated=turn_clipped | speed_lowered,
        turn_clipped=turn_clipped,
    )


def treads_to_unicycle(
    left: np.ndarray | float, right: np.ndarray | float, track_width: float
) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of the drive map: ``(speed mm/s, turn_rate rad/s)`` from tread speeds."""
    left_a = np.asarray(left, dtype=np.float64)
    right_a = np.asarray(right, dtype=np.float64)
    return 0.5 * (left_a + right_a), (right_a - left_a) / track_width


def integrate_treads(
    poses: np.ndarray,
    left: np.ndarray | float,
    right: np.ndarray | float,
    dt: np.ndarray | float,
    track_width: float,
    turn_efficiency: np.ndarray | float = 1.0,
) -> np.ndarray:
    """Poses after driving for ``dt`` seconds at constant tread speeds (exact circular arcs).

    :param poses: ``[..., 3]`` of (x, y, yaw), metres and radians.
    :param left: left tread speed(s), mm/s, broadcast against ``poses[..., 0]``.
    :param right: right tread speed(s), mm/s.
    :param dt: duration(s), seconds (>= 0), broadcast like the tread speeds.
    :param track_width: track width, mm.
    :param turn_efficiency: fraction of the kinematic turn rate actually achieved (1 = no slip; tread
        slip on a real floor makes a skid-steer robot turn less than its treads say).
    :return: new ``[..., 3]`` poses, yaw wrapped to ``[-pi, pi)``.
    """
    dt = np.asarray(dt, dtype=np.float64)
    if np.any(dt < 0):
        raise ValueError(f"dt must be >= 0, got {dt!r}")
    p = np.asarray(poses, dtype=np.float64)
    left_a = np.asarray(left, dtype=np.float64)
    right_a = np.asarray(right, dtype=np.float64)
    v = (left_a + right_a) * 0.0005  # mean of the treads, mm/s -> m/s
    half = (right_a - left_a) * (0.5 * dt / track_width) * np.asarray(turn_efficiency, dtype=np.float64)
    yaw = p[..., 2]
    # Exact arc: chord = v dt sin(h) / h along yaw + h, with h = omega dt / 2 (series near h = 0).
    small = np.abs(half) < 1e-6
    factor = np.where(small, 1.0 - half * half / 6.0, np.sin(half) / np.where(small, 1.0, half))
    chord = v * dt * factor
    mid = yaw + half
    out = np.empty(np.broadcast_shapes(p.shape, np.shape(chord) + (3,)))
    out[..., 0] = p[..., 0] + chord * np.cos(mid)
    out[..., 1] = p[..., 1] + chord * np.sin(mid)
    out[..., 2] = wrap_angle(yaw + 2.0 * half)
    return out


def validate_treads(
    treads: Mapping[str, tuple[float, float]], robot_names: Collection[str], limit: float
) -> dict[str, tuple[float, float]]:
    """The :class:`~sb3_maddpg.deploy.interfaces.FleetBackend` ``send`` contract that every backend enforces
    before anything is sent: a mapping of known robot names to two finite tread speeds within ``limit`` mm/s.

    :raises ValueError: naming the robot and the bad value.
    :return: the speeds as floats, clipped to the limit (a rounding excess of 1e-9 relative is accepted).
    """
    if not isinstance(treads, Mapping):
        raise ValueError(f"treads must be a mapping name -> (left_mm_s, right_mm_s), got {treads!r}")
    out: dict[str, tuple[float, float]] = {}
    for name, value in treads.items():
        if name not in robot_names:
            raise ValueError(f"unknown robot {name!r}; robots are {list(robot_names)}")
        try:
            left, right = (float(v) for v in value)
        except (TypeError, ValueError):
            raise ValueError(f"treads of robot {name!r} must be two numbers (left, right), got {value!r}") from None
        if not (math.isfinite(left) and math.isfinite(right)):
            raise ValueError(f"treads of robot {name!r} must be finite, got {value!r}")
        if max(abs(left), abs(right)) > limit * (1.0 + 1e-9):
            raise ValueError(f"treads of robot {name!r} exceed the tread limit {limit} mm/s: {value!r}")
        out[name] = (min(max(left, -limit), limit), min(max(right, -limit), limit))
    return out
