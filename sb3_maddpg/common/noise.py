"""Exploration noise helpers."""

from __future__ import annotations

import math

import numpy as np
from pink import PinkActionNoise
from stable_baselines3.common.noise import OrnsteinUhlenbeckActionNoise, VectorizedActionNoise

#: Table 1 of the paper: Ornstein-Uhlenbeck sigma and damping (zeta).
PAPER_OU_SIGMA = 0.2
PAPER_OU_THETA = 0.15
#: The standard deviation of Table 1's process once stationary, sigma / sqrt(1 - (1 - theta)^2) = 0.38: the pink
#: noise's default scale, so that the two differ in their correlation over time, not in their size.
PAPER_OU_STATIONARY_STD = PAPER_OU_SIGMA / math.sqrt(1.0 - (1.0 - PAPER_OU_THETA) ** 2)
#: Steps of one pink-noise sequence (its longest correlation): 1000 steps = 100 s of simulated time.
PINK_SEQ_LEN = 1000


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


class EpisodicPinkNoise(PinkActionNoise):
    """Pink noise (power spectrum ~ 1/f; Eberhard et al., "Pink Noise Is All You Need: Colored Noise Exploration in
    Deep Reinforcement Learning", ICLR 2023) that starts a new sequence when its episode ends, as the OU process is
    restarted. ``pink``'s own class keeps playing its sequence across episodes (its ``reset`` is a no-op).

    :param sigma: standard deviation of every action dimension's noise.
    :param seq_len: steps of one sequence, the longest correlation of the noise.
    :param action_dim: size of the flat action vector (``N * act_dim``).
    :param rng: the generator the sequences are drawn from.
    """

    def reset(self) -> None:
        self.gen.reset()


def pink_noise(
    action_dim: int,
    n_envs: int,
    seed: int | None,
    sigma: float = PAPER_OU_STATIONARY_STD,
    seq_len: int = PINK_SEQ_LEN,
) -> EpisodicPinkNoise | VectorizedActionNoise:
    """Pink action noise, one independent process per env and action dimension, drawn from generators seeded by
    ``(seed, env index)`` so that a seeded run repeats itself (``None``: fresh entropy).

    Pink noise explores at every time scale up to ``seq_len`` steps: beside the OU process's fast wiggles (its
    correlation time is ~7 steps) it holds a deviation for seconds, as one pursuer leaving the pack must.

    :param action_dim: size of the flat action vector (``N * act_dim``).
    :param n_envs: number of envs (arenas); above 1 the processes come in SB3's ``VectorizedActionNoise``, which
        the algorithm restarts env by env.
    :param seed: the run's seed, or ``None``.
    :param sigma: standard deviation of each process (default: Table 1's OU process once stationary, 0.38).
    :param seq_len: steps of one sequence (default 1000).
    :return: the noise, in the scaled action units ``[-1, 1]``.
    """
    if seed is not None and (not isinstance(seed, int | np.integer) or isinstance(seed, bool) or seed < 0):
        raise ValueError(f"pink noise seed must be None or an int >= 0, got {seed!r}")
    for name, value, low in (("action_dim", action_dim, 1), ("n_envs", n_envs, 1), ("seq_len", seq_len, 2)):
        if not isinstance(value, int | np.integer) or isinstance(value, bool) or value < low:
            raise ValueError(f"{name} must be an int >= {low}, got {value!r}")
    if not (isinstance(sigma, int | float | np.number) and np.isfinite(sigma) and sigma >= 0):
        raise ValueError(f"pink noise sigma must be a finite number >= 0, got {sigma!r}")
    rngs = [np.random.default_rng(None if seed is None else [int(seed), i]) for i in range(int(n_envs))]
    noises = [EpisodicPinkNoise(float(sigma), int(seq_len), int(action_dim), rng=rng) for rng in rngs]
    if n_envs == 1:
        return noises[0]
    vectorized = VectorizedActionNoise(noises[0], int(n_envs))
    vectorized.noises = noises
    return vectorized


def pink_processes(noise: object) -> list[EpisodicPinkNoise] | None:
    """The per-env processes of a noise :func:`pink_noise` built (one for a single env), or ``None`` for any other
    noise."""
    if isinstance(noise, EpisodicPinkNoise):
        return [noise]
    if isinstance(noise, VectorizedActionNoise) and all(isinstance(n, EpisodicPinkNoise) for n in noise.noises):
        return list(noise.noises)
    return None


def reseed_pink_noise(noise: object, seed: int) -> None:
    """Draw a pink noise's next sequences from generators seeded by ``(seed, env index)`` (a resumed session's own
    seed: a continuation, not a replay); the sequences under way play on. Any other noise is left alone."""
    for i, process in enumerate(pink_processes(noise) or []):
        process.gen.rng = np.random.default_rng([int(seed), i])
