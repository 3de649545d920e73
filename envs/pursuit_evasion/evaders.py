"""Scripted evaders (paper 3.4) behind one pluggable interface.

An evader is any callable ``evader(evader_pose [B, 3], pursuer_poses [B, N, 3], ctx) -> turn [B]`` returning
turn commands in [-1, 1]; ``ctx`` is an :class:`EvaderContext`. Register new ones in :data:`EVADERS` or pass
the callable to the environment directly. A name such as ``"voronoi+flee"`` is a mixture
(:func:`mixed_evader`): arena ``b`` of a batch runs the ``b mod k``-th of the k evaders, e.g. to train against
several evaders at once.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from pursuit_evasion.config import ArenaConfig
from pursuit_evasion.geometry import voronoi_area_gradient, voronoi_centroid, wrap_angle

__all__ = [
    "EVADERS",
    "EvaderContext",
    "EvaderFn",
    "area_gradient_evader",
    "evader_context",
    "flee_evader",
    "make_evader",
    "mixed_evader",
    "static_evader",
    "steer_towards",
    "voronoi_evader",
]


@dataclass(frozen=True)
class EvaderContext:
    """Read-only facts an evader may use.

    :param arena_radius: arena radius (m).
    :param dt: step length (s).
    :param speed: the evader's linear speed (m/s): a number, or ``[B]`` per arena when the arenas run a mixture of
        conditions (:func:`~pursuit_evasion.config.parse_conditions`).
    :param max_turn_rate: the evader's max angular velocity in effect (rad/s), after any training scale; a number
        or ``[B]`` like ``speed``.
    :param n_boundary_points: number of virtual Voronoi sites on the arena circle.
    :param capture_distance: centre distance at which a pursuer captures (m).
    """

    arena_radius: float
    dt: float
    speed: float | np.ndarray
    max_turn_rate: float | np.ndarray
    n_boundary_points: int = 64
    capture_distance: float = 5.0

    def select(self, rows: np.ndarray) -> EvaderContext:
        """The context of some arenas of the batch (``rows``: a boolean mask or indices), for an evader that runs
        on part of a batch; per-arena speeds and turn rates are sliced, numbers kept."""

        if not isinstance(self.speed, np.ndarray):  # one condition: nothing per arena (the usual case, every step)
            return self
        return replace(self, speed=self.speed[rows], max_turn_rate=np.asarray(self.max_turn_rate)[rows])


EvaderFn = Callable[[np.ndarray, np.ndarray, EvaderContext], np.ndarray]


def evader_context(config: ArenaConfig) -> EvaderContext:
    """The :class:`EvaderContext` of a scenario (the training scale applied to the turn rate)."""
    return EvaderContext(
        arena_radius=config.arena_radius,
        dt=config.dt,
        speed=config.evader_speed,
        max_turn_rate=config.evader_turn_rate,
        n_boundary_points=config.n_boundary_points,
        capture_distance=config.capture_distance,
    )


def steer_towards(evader_pose: np.ndarray, direction: np.ndarray, ctx: EvaderContext) -> np.ndarray:
    """Turn command that points the heading along ``direction`` as fast as allowed:
    ``clip(heading_error / (max_turn_rate * dt), -1, 1)``; zero where ``direction`` is (near) zero."""
    desired = np.arctan2(direction[..., 1], direction[..., 0])
    error = wrap_angle(desired - evader_pose[..., 2])
    turn = np.clip(error / (ctx.max_turn_rate * ctx.dt), -1.0, 1.0)
    return np.where(np.hypot(direction[..., 0], direction[..., 1]) > 1e-9, turn, 0.0)


def voronoi_evader(evader_pose: np.ndarray, pursuer_poses: np.ndarray, ctx: EvaderContext) -> np.ndarray:
    """The paper's evader: seek the centroid of its own Voronoi cell among the pursuers and the virtual
    boundary sites, the cell bounded by the arena."""
    _, centroid = voronoi_centroid(evader_pose[:, :2], pursuer_poses[..., :2], ctx.arena_radius, ctx.n_boundary_points)
    return steer_towards(evader_pose, centroid - evader_pose[:, :2], ctx)


def area_gradient_evader(evader_pose: np.ndarray, pursuer_poses: np.ndarray, ctx: EvaderContext) -> np.ndarray:
    """Zhou et al. 2016 / Huettenrauch et al. 2019: move along the gradient of the own Voronoi cell's area
    (same sites and bounds as :func:`voronoi_evader`)."""
    gradient = voronoi_area_gradient(
        evader_pose[:, :2], pursuer_poses[..., :2], ctx.arena_radius, ctx.n_boundary_points
    )
    return steer_towards(evader_pose, gradient, ctx)


def flee_evader(evader_pose: np.ndarray, pursuer_poses: np.ndarray, ctx: EvaderContext) -> np.ndarray:
    """Run straight away from the nearest pursuer, bending away from the wall within two turning diameters
    of it (a repulsion that grows linearly to twice the flee term at the wall)."""
    rel = evader_pose[:, None, :2] - pursuer_poses[..., :2]
    dist = np.hypot(rel[..., 0], rel[..., 1])
    nearest = np.argmin(dist, axis=1)
    rows = np.arange(evader_pose.shape[0])
    away = rel[rows, nearest] / np.maximum(dist[rows, nearest], 1e-9)[:, None]
    radius = np.hypot(evader_pose[:, 0], evader_pose[:, 1])
    margin = np.maximum(4.0 * np.asarray(ctx.speed) / ctx.max_turn_rate, 1.0)
    push = 2.0 * np.clip((radius - (ctx.arena_radius - margin)) / margin, 0.0, 1.0)
    inward = -evader_pose[:, :2] / np.maximum(radius, 1e-9)[:, None]
    return steer_towards(evader_pose, away + push[:, None] * inward, ctx)


def static_evader(evader_pose: np.ndarray, pursuer_poses: np.ndarray, ctx: EvaderContext) -> np.ndarray:
    """Never turns (for tests): a straight-line evader, or a stationary target with ``evader_speed=0``."""
    return np.zeros(evader_pose.shape[0])


#: Evaders selectable by name.
EVADERS: dict[str, EvaderFn] = {
    "voronoi": voronoi_evader,
    "area_gradient": area_gradient_evader,
    "flee": flee_evader,
    "static": static_evader,
}


def mixed_evader(names: Sequence[str]) -> EvaderFn:
    """The evaders ``names`` (registered names) side by side: arena ``b`` of a batch runs ``names[b % k]``.

    Each arena always meets the same evader (a single-arena env only the first); with ``n_envs`` a multiple of k
    every evader drives the same share of the arenas. Each evader sees only its own arenas' rows, so an arena's
    turn does not depend on the batch it is in.
    """
    unknown = [name for name in names if name not in EVADERS]
    if len(names) < 2 or unknown:
        raise ValueError(f"a mixture needs two or more of {sorted(EVADERS)}, got {list(names)}")
    members = [EVADERS[name] for name in names]

    def mixture(evader_pose: np.ndarray, pursuer_poses: np.ndarray, ctx: EvaderContext) -> np.ndarray:
        which = np.arange(evader_pose.shape[0]) % len(members)
        turns = np.zeros(evader_pose.shape[0])
        for k, member in enumerate(members):
            rows = which == k
            if rows.any():
                turns[rows] = member(evader_pose[rows], pursuer_poses[rows], ctx.select(rows))
        return turns

    mixture.__name__ = "+".join(names)
    return mixture


def make_evader(evader: str | EvaderFn) -> EvaderFn:
    """An evader from a registered name, a mixture of them (``"voronoi+flee"``, see :func:`mixed_evader`) or a
    callable (returned as is)."""
    if callable(evader):
        return evader
    if isinstance(evader, str) and evader in EVADERS:
        return EVADERS[evader]
    if isinstance(evader, str) and "+" in evader:
        return mixed_evader(evader.split("+"))
    raise ValueError(
        f"unknown evader {evader!r}; expected a callable, one of {sorted(EVADERS)} or a mixture such as 'voronoi+flee'"
    )
