"""The scale map between the simulated arena (70 m, 10 m/s pursuers) and a physical one.

Lengths scale by ``L = R_real / R_sim`` and linear speeds by ``V = v_real / v_sim`` (the robots' constant
speed is chosen to fit their treads). Time then scales by ``T = L / V`` and every turn rate by ``1 / T``,
which keeps every dimensionless ratio of the scenario unchanged:

* turning radius / arena radius (``v / omega_max / R``), for the pursuers and for the evader;
* capture distance / arena radius;
* evader speed / pursuer speed and evader turn rate / pursuer turn rate.

The real control period is the simulator's step times ``T``: one policy step of the simulation is one
control tick of the robots, so the pursuers turn by the same angle per decision in both worlds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pursuit_evasion import ArenaConfig
from pursuit_evasion.geometry import wrap_angle
from sb3_maddpg.deploy.drive import DriveLimits


@dataclass(frozen=True)
class ScaleMap:
    """Conversion between simulation units and a physical arena.

    :param sim: the simulated scenario (use the evaluation one: full-strength evader).
    :param arena_radius: radius of the physical arena, metres.
    :param pursuer_speed: the pursuer robots' constant linear speed, m/s.
    :param centre: position of the arena centre in the tracking frame, metres; real poses are given in
        that frame, simulated ones are centred at (0, 0).
    """

    sim: ArenaConfig
    arena_radius: float
    pursuer_speed: float
    centre: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        for name in ("arena_radius", "pursuer_speed"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"ScaleMap.{name} must be a finite number > 0, got {value!r}")
        if len(self.centre) != 2 or not all(math.isfinite(c) for c in self.centre):
            raise ValueError(f"ScaleMap.centre must be two finite numbers (x, y), got {self.centre!r}")

    @classmethod
    def fit(
        cls,
        sim: ArenaConfig,
        arena_radius: float,
        limits: DriveLimits | None = None,
        margin: float = 0.9,
        drive_evader: bool = True,
        centre: tuple[float, float] = (0.0, 0.0),
    ) -> ScaleMap:
        """The fastest scale map whose robots never saturate a tread, with a safety ``margin``.

        The pursuer speed is the largest one at which every driven robot (the pursuers, and the evader
        when ``drive_evader``), going at its scaled speed and turning at its full scaled turn rate, keeps
        both treads within ``margin * limits.tread_limit`` and the turn rate within the firmware cap.
        """
        limits = DriveLimits() if limits is None else limits
        if not (0.0 < margin <= 1.0):
            raise ValueError(f"margin must be in (0, 1], got {margin!r}")
        if not (math.isfinite(arena_radius) and arena_radius > 0):
            raise ValueError(f"arena_radius must be a finite number > 0, got {arena_radius!r}")
        length_scale = arena_radius / sim.arena_radius
        robots = [(1.0, sim.pursuer_max_turn_rate)]
        if drive_evader:
            robots.append((sim.evader_speed / sim.pursuer_speed, sim.evader_turn_rate))
        best = math.inf
        for speed_ratio, sim_turn in robots:
            # Real turn rate per m/s of pursuer speed: omega_real = sim_turn * v / (v_sim * L).
            turn_per_speed = sim_turn / (sim.pursuer_speed * length_scale)
            # Tread: (ratio * v + turn_per_speed * v * b/2) * 1000 <= margin * limit  (v in m/s).
            per_speed_mm = 1000.0 * speed_ratio + turn_per_speed * limits.half_track
            best = min(best, margin * limits.tread_limit / per_speed_mm)
            best = min(best, margin * limits.max_turn_rate / turn_per_speed)
        return cls(sim=sim, arena_radius=float(arena_radius), pursuer_speed=float(best), centre=centre)

    # --- scale factors -------------------------------------------------------------------------------
    @property
    def length_scale(self) -> float:
        """Real metres per simulated metre."""
        return self.arena_radius / self.sim.arena_radius

    @property
    def speed_scale(self) -> float:
        """Real m/s per simulated m/s."""
        return self.pursuer_speed / self.sim.pursuer_speed

    @property
    def time_scale(self) -> float:
        """Real seconds per simulated second."""
        return self.length_scale / self.speed_scale

    @property
    def control_period(self) -> float:
        """Real control period, seconds: the simulator's step in real time."""
        return self.sim.dt * self.time_scale

    @property
    def pursuer_turn_rate(self) -> float:
        """Pursuers' real max turn rate, rad/s (a turn command of 1 maps to this)."""
        return self.sim.pursuer_max_turn_rate / self.time_scale

    @property
    def evader_speed(self) -> float:
        """Evader's real linear speed, m/s."""
        return self.sim.evader_speed * self.speed_scale

    @property
    def evader_turn_rate(self) -> float:
        """Evader's real max turn rate, rad/s (after the scenario's training scale, if any)."""
        return self.sim.evader_turn_rate / self.time_scale

    @property
    def capture_distance(self) -> float:
        """Real centre-to-centre capture distance, metres."""
        return self.sim.capture_distance * self.length_scale

    @property
    def agent_radius(self) -> float:
        """Real radius of an agent disc, metres."""
        return self.sim.agent_radius * self.length_scale

    def ratios(self, real: bool = True) -> dict[str, float]:
        """The dimensionless ratios the map preserves, computed in real (or simulated) units."""
        if real:
            radius, vp, wp = self.arena_radius, self.pursuer_speed, self.pursuer_turn_rate
            ve, we, capture = self.evader_speed, self.evader_turn_rate, self.capture_distance
        else:
            s = self.sim
            radius, vp, wp = s.arena_radius, s.pursuer_speed, s.pursuer_max_turn_rate
            ve, we, capture = s.evader_speed, s.evader_turn_rate, s.capture_distance
        return {
            "pursuer_turning_radius/arena_radius": vp / wp / radius,
            "evader_turning_radius/arena_radius": ve / we / radius,
            "capture_distance/arena_radius": capture / radius,
            "evader_speed/pursuer_speed": ve / vp,
            "evader_turn_rate/pursuer_turn_rate": we / wp,
            "pursuer_step_length/arena_radius": vp * (self.sim.dt * (self.time_scale if real else 1.0)) / radius,
        }

    # --- conversions ---------------------------------------------------------------------------------
    def pose_to_sim(self, poses: np.ndarray) -> np.ndarray:
        """``[..., 3]`` real poses (tracking frame, metres) to simulation units (centred, sim metres)."""
        p = np.array(poses, dtype=np.float64, copy=True)
        p[..., 0] = (p[..., 0] - self.centre[0]) / self.length_scale
        p[..., 1] = (p[..., 1] - self.centre[1]) / self.length_scale
        p[..., 2] = wrap_angle(p[..., 2])
        return p

    def pose_to_real(self, poses: np.ndarray) -> np.ndarray:
        """``[..., 3]`` simulated poses to real ones (tracking frame, metres)."""
        p = np.array(poses, dtype=np.float64, copy=True)
        p[..., 0] = p[..., 0] * self.length_scale + self.centre[0]
        p[..., 1] = p[..., 1] * self.length_scale + self.centre[1]
        p[..., 2] = wrap_angle(p[..., 2])
        return p

    def time_to_sim(self, seconds: float | np.ndarray) -> float | np.ndarray:
        """Real duration to simulated seconds."""
        return seconds / self.time_scale

    def time_to_real(self, seconds: float | np.ndarray) -> float | np.ndarray:
        """Simulated duration to real seconds."""
        return seconds * self.time_scale

    def radius_from_centre(self, poses: np.ndarray) -> np.ndarray:
        """Distance of ``[..., 3]`` (or ``[..., 2]``) real poses from the arena centre, metres."""
        p = np.asarray(poses, dtype=np.float64)
        return np.hypot(p[..., 0] - self.centre[0], p[..., 1] - self.centre[1])

    def summary_rows(self) -> list[tuple[str, float, float, str]]:
        """``(quantity, simulated, real, unit)`` rows for documentation tables."""
        s = self.sim
        return [
            ("arena radius", s.arena_radius, self.arena_radius, "m"),
            ("agent radius", s.agent_radius, self.agent_radius, "m"),
            ("capture distance", s.capture_distance, self.capture_distance, "m"),
            ("pursuer speed", s.pursuer_speed, self.pursuer_speed, "m/s"),
            ("pursuer max turn rate", s.pursuer_max_turn_rate, self.pursuer_turn_rate, "rad/s"),
            (
                "pursuer turning radius",
                s.pursuer_speed / s.pursuer_max_turn_rate,
                self.pursuer_speed / self.pursuer_turn_rate,
                "m",
            ),
            ("evader speed", s.evader_speed, self.evader_speed, "m/s"),
            ("evader max turn rate", s.evader_turn_rate, self.evader_turn_rate, "rad/s"),
            ("control period", s.dt, self.control_period, "s"),
            ("episode time limit", s.max_steps * s.dt, s.max_steps * self.control_period, "s"),
        ]
