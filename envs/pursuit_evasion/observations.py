"""Per-pursuer observations: eq. (13) for the encircling solution, and the standard solution's.

Normalisation (documented in docs/environment.md): positions are divided by the arena radius R (so they lie
in [-1, 1]), headings by pi ([-1, 1)), distances by R. All outputs are float32 ``[B, N, obs_dim]``.
"""

from __future__ import annotations

import numpy as np

from pursuit_evasion.config import ArenaConfig
from pursuit_evasion.geometry import control_circle, wrap_angle

__all__ = [
    "ENCIRCLE_OBS_DIM",
    "encircle_observation",
    "encircle_observation_bounds",
    "observation_bounds",
    "observation_dim",
    "observe",
    "standard_observation",
    "standard_observation_bounds",
]

#: Eq. (13): x, y, yaw of self; x, y, yaw of the evader; x, y of the incircle centre; Delta_avg,
#: Delta(p_i -> ic), Delta(in -> e).
ENCIRCLE_OBS_DIM = 11


def encircle_observation(
    pursuer_poses: np.ndarray,
    evader_pose: np.ndarray,
    config: ArenaConfig,
    circle: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """Eq. (13) for every pursuer, normalised.

    :param pursuer_poses: ``[B, N, 3]``.
    :param evader_pose: ``[B, 3]``.
    :param config: the scenario.
    :param circle: the control circle (centre ``[B, 2]``, radius ``[B]``) if already computed.
    :return: float32 ``[B, N, 11]``.
    """
    n_batch, n_pursuers = pursuer_poses.shape[:2]
    centre, radius = control_circle(pursuer_poses[..., :2]) if circle is None else circle
    to_centre = np.linalg.norm(pursuer_poses[..., :2] - centre[:, None, :], axis=-1)  # Delta(p_i -> ic)
    mean_to_centre = to_centre.mean(axis=1)  # Delta_avg
    evader_to_rim = np.linalg.norm(evader_pose[:, :2] - centre, axis=-1) - radius  # Delta(in -> e), signed
    scale = 1.0 / config.arena_radius
    obs = np.empty((n_batch, n_pursuers, ENCIRCLE_OBS_DIM), dtype=np.float32)
    obs[..., 0:2] = pursuer_poses[..., :2] * scale
    obs[..., 2] = pursuer_poses[..., 2] / np.pi
    obs[..., 3:5] = evader_pose[:, None, :2] * scale
    obs[..., 5] = evader_pose[:, None, 2] / np.pi
    obs[..., 6:8] = centre[:, None, :] * scale
    obs[..., 8] = (mean_to_centre * scale)[:, None]
    obs[..., 9] = to_centre * scale
    obs[..., 10] = (evader_to_rim * scale)[:, None]
    return obs


def encircle_observation_bounds(n_pursuers: int) -> tuple[np.ndarray, np.ndarray]:
    """Bounds ``[N, 11]`` of :func:`encircle_observation`: distances to the control circle are at most 2R."""
    low = np.array([-1, -1, -1, -1, -1, -1, -1, -1, 0, 0, -1], dtype=np.float32)
    high = np.array([1, 1, 1, 1, 1, 1, 1, 1, 2, 2, 2], dtype=np.float32)
    return np.tile(low, (n_pursuers, 1)), np.tile(high, (n_pursuers, 1))


def standard_observation(pursuer_poses: np.ndarray, evader_pose: np.ndarray, config: ArenaConfig) -> np.ndarray:
    """The standard solution's observation (a reconstruction of Singh et al. 2020's, see docs): own pose
    (x / R, y / R, yaw / pi), then for every other agent (the other pursuers in index order, then the evader)
    its position in the own body frame divided by 2R and its heading relative to the own, divided by pi.

    :return: float32 ``[B, N, 3 + 3 N]``.
    """
    n_batch, n_pursuers = pursuer_poses.shape[:2]
    agents = np.concatenate([pursuer_poses, evader_pose[:, None, :]], axis=1)  # [B, N + 1, 3]
    others = np.array([[j for j in range(n_pursuers + 1) if j != i] for i in range(n_pursuers)])
    other = agents[:, others]  # [B, N, N, 3]
    rel = other[..., :2] - pursuer_poses[:, :, None, :2]
    cos, sin = np.cos(pursuer_poses[..., 2])[..., None], np.sin(pursuer_poses[..., 2])[..., None]
    forward = cos * rel[..., 0] + sin * rel[..., 1]
    left = -sin * rel[..., 0] + cos * rel[..., 1]
    heading = wrap_angle(other[..., 2] - pursuer_poses[:, :, None, 2])
    obs = np.empty((n_batch, n_pursuers, 3 + 3 * n_pursuers), dtype=np.float32)
    obs[..., 0:2] = pursuer_poses[..., :2] / config.arena_radius
    obs[..., 2] = pursuer_poses[..., 2] / np.pi
    rest = np.stack([forward / config.max_distance, left / config.max_distance, heading / np.pi], axis=-1)
    obs[..., 3:] = rest.reshape(n_batch, n_pursuers, -1)
    return obs


def standard_observation_bounds(n_pursuers: int) -> tuple[np.ndarray, np.ndarray]:
    """Bounds ``[N, 3 + 3N]`` of :func:`standard_observation` (all in [-1, 1])."""
    shape = (n_pursuers, 3 + 3 * n_pursuers)
    return -np.ones(shape, dtype=np.float32), np.ones(shape, dtype=np.float32)


def observation_dim(reward_kind: str, n_pursuers: int) -> int:
    """Per-pursuer observation size for a reward kind."""
    return observation_bounds(reward_kind, n_pursuers)[0].shape[1]


def observation_bounds(reward_kind: str, n_pursuers: int) -> tuple[np.ndarray, np.ndarray]:
    """Observation bounds ``[N, obs_dim]`` for ``"encircle"`` or ``"standard"``."""
    if reward_kind == "encircle":
        return encircle_observation_bounds(n_pursuers)
    if reward_kind == "standard":
        return standard_observation_bounds(n_pursuers)
    raise ValueError(f"unknown reward {reward_kind!r}; expected 'encircle' or 'standard'")


def observe(
    reward_kind: str,
    pursuer_poses: np.ndarray,
    evader_pose: np.ndarray,
    config: ArenaConfig,
    circle: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """The observation that matches a reward kind (``"encircle"`` or ``"standard"``)."""
    if reward_kind == "encircle":
        return encircle_observation(pursuer_poses, evader_pose, config, circle)
    if reward_kind == "standard":
        return standard_observation(pursuer_poses, evader_pose, config)
    raise ValueError(f"unknown reward {reward_kind!r}; expected 'encircle' or 'standard'")
