"""Unicycle kinematics in the circular arena (paper 3.3), batched over any leading axes."""

from __future__ import annotations

import numpy as np

from pursuit_evasion.geometry import wrap_angle

__all__ = ["project_into_arena", "step_unicycle"]


def project_into_arena(xy: np.ndarray, arena_radius: float) -> np.ndarray:
    """Project positions outside the arena radially back onto its circle (a move across the edge is
    restricted: the agent stays on the circle and keeps its heading)."""
    dist = np.hypot(xy[..., 0], xy[..., 1])
    scale = np.where(dist > arena_radius, arena_radius / np.maximum(dist, 1e-300), 1.0)
    return xy * scale[..., None]


def step_unicycle(
    poses: np.ndarray,
    turn: np.ndarray,
    speed: float | np.ndarray,
    max_turn_rate: float | np.ndarray,
    dt: float,
    arena_radius: float,
) -> np.ndarray:
    """One exact step of the constant-speed unicycle.

    ``yaw += clip(turn, -1, 1) * max_turn_rate * dt`` (wrapped to ``[-pi, pi)``), then
    ``x += speed cos(yaw) dt``, ``y += speed sin(yaw) dt`` with the NEW yaw, then a position outside the arena
    is projected radially onto the circle.

    :param poses: ``[..., 3]`` (x, y, yaw).
    :param turn: ``[...]`` turn commands, clipped to [-1, 1].
    :param speed: linear speed (m/s), broadcastable to ``turn``.
    :param max_turn_rate: angular velocity at ``turn = 1`` (rad/s), broadcastable to ``turn``.
    :param dt: step length (s).
    :param arena_radius: arena radius (m).
    :return: new poses ``[..., 3]``.
    """
    yaw = wrap_angle(poses[..., 2] + np.clip(turn, -1.0, 1.0) * max_turn_rate * dt)
    step = speed * dt
    xy = poses[..., :2] + np.stack([step * np.cos(yaw), step * np.sin(yaw)], axis=-1)
    xy = project_into_arena(xy, arena_radius)
    return np.concatenate([xy, yaw[..., None]], axis=-1)
