"""Per-pursuer rewards: the two-stage variable-aggression incircle reward, eqs. (9)-(12), and the standard
solution's distance reward (a documented reconstruction; its exact formula is not public)."""

from __future__ import annotations

import numpy as np

from pursuit_evasion.config import ArenaConfig

__all__ = ["bearing_concentration", "encircle_reward", "reward", "standard_reward"]


def encircle_reward(
    pursuer_xy: np.ndarray,
    evader_xy: np.ndarray,
    circle: tuple[np.ndarray, np.ndarray],
    captured: np.ndarray,
    config: ArenaConfig,
) -> np.ndarray:
    """Eq. (12) for every pursuer.

    ``R_i = -P_r - E_r,i - c + [beta < 0] alpha C_r,i exp(C_r,i) + capture_bonus [captured]`` with
    ``P_r = w_c |e - ic| / Delta_max`` (9), ``E_r,i = |Delta(p_i -> ic) - Delta_avg| / (Delta_avg (N - 1))``
    (10), ``C_r,i = 1 - Delta(p_i -> ic) / Delta_max(ic -> p_i)`` (11), and ``beta = sign(|e - ic| - r)``:
    the closeness bonus is paid only while the evader is strictly inside the control circle.

    :param pursuer_xy: ``[B, N, 2]``; ``evader_xy``: ``[B, 2]``.
    :param circle: control circle centre ``[B, 2]`` and radius ``[B]``.
    :param captured: ``[B]`` bool.
    With ``config.w_spread > 0`` every pursuer also gets ``-w_spread S_r``, ``S_r = |mean_i (p_i - e) / |p_i - e||``
    (the mean resultant length of the bearings from the evader: 0 spread evenly around it, 1 one pack), a term the
    paper does not have: the incircle terms reward a small, even control circle, but not the pursuers' sides.

    :param config: the scenario (w_c, alpha, c, capture bonus, w_spread, Delta_max, Delta_max(ic -> p)).
    :return: ``[B, N]`` float64.
    """
    centre, radius = circle
    n_pursuers = pursuer_xy.shape[1]
    evader_to_centre = np.linalg.norm(evader_xy - centre, axis=-1)
    position_term = config.w_c * evader_to_centre / config.max_distance  # P_r (9)
    to_centre = np.linalg.norm(pursuer_xy - centre[:, None, :], axis=-1)
    mean_to_centre = np.maximum(to_centre.mean(axis=1, keepdims=True), 1e-9)
    evenness_term = np.abs(to_centre - mean_to_centre) / (mean_to_centre * (n_pursuers - 1))  # E_r (10)
    closeness = 1.0 - to_centre / config.max_pursuer_to_incircle  # C_r (11)
    inside = (evader_to_centre - radius) < 0.0  # beta = -1
    bonus = np.where(inside[:, None], config.alpha * closeness * np.exp(closeness), 0.0)
    total = -position_term[:, None] - evenness_term - config.reward_offset + bonus
    if config.w_spread > 0.0:
        total = total - config.w_spread * bearing_concentration(pursuer_xy, evader_xy)[:, None]
    return total + config.capture_bonus * captured[:, None]


def bearing_concentration(pursuer_xy: np.ndarray, evader_xy: np.ndarray) -> np.ndarray:
    """``[B]`` mean resultant length of the unit vectors from the evader to each pursuer: 0 when the pursuers
    surround the evader evenly, 1 when they all lie in one direction (a pursuer on the evader counts as 0)."""
    offsets = pursuer_xy - evader_xy[:, None, :]
    norms = np.linalg.norm(offsets, axis=-1, keepdims=True)
    units = np.divide(offsets, norms, out=np.zeros_like(offsets), where=norms > 1e-9)
    return np.linalg.norm(units.mean(axis=1), axis=-1)


def standard_reward(
    pursuer_xy: np.ndarray, evader_xy: np.ndarray, captured: np.ndarray, config: ArenaConfig
) -> np.ndarray:
    """The standard solution's reward: ``-|p_i - e| / Delta_max`` per pursuer plus the same capture bonus."""
    dist = np.linalg.norm(pursuer_xy - evader_xy[:, None, :], axis=-1)
    return -dist / config.max_distance + config.capture_bonus * captured[:, None]


def reward(
    reward_kind: str,
    pursuer_xy: np.ndarray,
    evader_xy: np.ndarray,
    circle: tuple[np.ndarray, np.ndarray],
    captured: np.ndarray,
    config: ArenaConfig,
) -> np.ndarray:
    """Dispatch on ``"encircle"`` or ``"standard"``."""
    if reward_kind == "encircle":
        return encircle_reward(pursuer_xy, evader_xy, circle, captured, config)
    if reward_kind == "standard":
        return standard_reward(pursuer_xy, evader_xy, captured, config)
    raise ValueError(f"unknown reward {reward_kind!r}; expected 'encircle' or 'standard'")
