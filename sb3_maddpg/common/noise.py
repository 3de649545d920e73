"""Exploration noise helpers."""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.noise import OrnsteinUhlenbeckActionNoise

#: Table 1 of the paper: Ornstein-Uhlenbeck sigma and damping (zeta).
PAPER_OU_SIGMA = 0.2
PAPER_OU_THETA = 0.15


def paper_ou_noise(
    action_dim: int, sigma: float = PAPER_OU_SIGMA, theta: float = PAPER_OU_THETA
) -> OrnsteinUhlenbeckActionNoise:
    """Ornstein-Uhlenbeck noise with TF-Agents' ``OUProcess`` semantics, as an SB3 ``ActionNoise``.

    TF-Agents (which the paper's MADDPG used) steps ``x <- (1 - damping) * x + N(0, stddev^2)``. SB3's
    ``OrnsteinUhlenbeckActionNoise`` steps ``x <- x + theta * (mu - x) * dt + sigma * sqrt(dt) * N(0, 1)``; with
    ``mu = 0`` and ``dt = 1`` the two are the same process with ``theta = damping`` and ``sigma = stddev``.
    Every action dimension (so every agent) gets its own independent process; the algorithm resets an env's
    process at the end of its episode.

    :param action_dim: size of the flat action vector (``N * act_dim``).
    :param sigma: standard deviation of each step's Gaussian increment (Table 1: 0.2).
    :param theta: damping toward 0 per step (Table 1: 0.15).
    :return: the noise process, in the scaled action units ``[-1, 1]``.
    """
    if not isinstance(action_dim, int | np.integer) or action_dim < 1:
        raise ValueError(f"action_dim must be an int >= 1, got {action_dim!r}")
    if not (np.isfinite(sigma) and sigma >= 0):
        raise ValueError(f"OU sigma must be a finite number >= 0, got {sigma!r}")
    if not (np.isfinite(theta) and 0 <= theta <= 1):
        raise ValueError(f"OU theta (damping) must be in [0, 1], got {theta!r}")
    return OrnsteinUhlenbeckActionNoise(
        mean=np.zeros(int(action_dim)), sigma=float(sigma) * np.ones(int(action_dim)), theta=float(theta), dt=1.0
    )
