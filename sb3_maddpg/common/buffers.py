"""Replay buffer that stores one reward per agent, taken from ``info["agent_rewards"]``."""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.type_aliases import ReplayBufferSamples
from stable_baselines3.common.vec_env import VecNormalize

from sb3_maddpg.common.utils import multi_agent_dims

AGENT_REWARDS_KEY = "agent_rewards"


class MultiAgentReplayBuffer(ReplayBuffer):
    """SB3 ``ReplayBuffer`` whose rewards are ``[N]`` per transition (equation (8) of the paper).

    The environment's scalar team reward is what ``Monitor``/``VecNormalize``/``evaluate_policy`` see; the
    per-agent rewards come from ``info["agent_rewards"]`` (at the end of an episode the VecEnv's last
    ``info`` still holds them). Everything else is SB3's ``ReplayBuffer``: timeouts
    (``info["TimeLimit.truncated"]``) are stored and do not count as terminations when sampling, so a
    truncated episode bootstraps. ``sample`` returns ``ReplayBufferSamples`` with observations
    ``[B, N, obs_dim]``, actions ``[B, N * act_dim]``, dones ``[B, 1]`` and rewards ``[B, N]``.

    :param buffer_size: Max number of element in the buffer
    :param observation_space: Observation space, ``Box(N, obs_dim)``
    :param action_space: Action space, ``Box(N * act_dim,)``
    :param device: PyTorch device
    :param n_envs: Number of parallel environments
    :param optimize_memory_usage: Enable a memory efficient variant of the replay buffer
        (cannot be used with ``handle_timeout_termination``), as in SB3.
    :param handle_timeout_termination: Handle timeout termination (due to timelimit)
        separately and treat the task as infinite horizon task.
    :param sample_without_replacement: draw every batch without replacement over the stored
        ``(step, env)`` transitions (AgileRL's buffer does below 16,384 stored ones), with replacement only
        while fewer than a batch are stored; ``False`` (default): SB3's draw, with replacement.
    """

    #: The class default, which a buffer pickled before the option existed (a checkpoint to resume) reads.
    sample_without_replacement: bool = False

    def __init__(
        self,
        buffer_size: int,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        device: th.device | str = "auto",
        n_envs: int = 1,
        optimize_memory_usage: bool = False,
        handle_timeout_termination: bool = True,
        sample_without_replacement: bool = False,
    ) -> None:
        if not isinstance(sample_without_replacement, bool):
            raise ValueError(f"sample_without_replacement must be a bool, got {sample_without_replacement!r}")
        if sample_without_replacement and optimize_memory_usage:
            raise ValueError("sample_without_replacement cannot be used with optimize_memory_usage")
        self.sample_without_replacement = sample_without_replacement
        self.n_agents = multi_agent_dims(observation_space, action_space).n_agents
        super().__init__(
            buffer_size,
            observation_space,
            action_space,
            device=device,
            n_envs=n_envs,
            optimize_memory_usage=optimize_memory_usage,
            handle_timeout_termination=handle_timeout_termination,
        )
        self.rewards = np.zeros((self.buffer_size, self.n_envs, self.n_agents), dtype=np.float32)

    def _agent_rewards(self, infos: list[dict[str, Any]]) -> np.ndarray:
        if len(infos) != self.n_envs:
            raise ValueError(f"expected {self.n_envs} infos (one per env), got {len(infos)}")
        rewards = np.empty((self.n_envs, self.n_agents), dtype=np.float32)
        for env_idx, info in enumerate(infos):
            value = info.get(AGENT_REWARDS_KEY)
            if value is None:
                raise ValueError(
                    f"info of env {env_idx} has no {AGENT_REWARDS_KEY!r} entry (keys: {sorted(info)}); a multi-agent "
                    f"env must put the {self.n_agents} per-agent rewards in info[{AGENT_REWARDS_KEY!r}]"
                )
            value = np.asarray(value, dtype=np.float32)
            if value.shape != (self.n_agents,):
                raise ValueError(
                    f"info[{AGENT_REWARDS_KEY!r}] of env {env_idx} must have shape ({self.n_agents},), "
                    f"got {value.shape}"
                )
            rewards[env_idx] = value
        return rewards

    def add(
        self,
        obs: np.ndarray,
        next_obs: np.ndarray,
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        """Store one transition per env.

        :param obs: observations ``[n_envs, N, obs_dim]``.
        :param next_obs: next observations (the terminal observation where an episode ended).
        :param action: actions ``[n_envs, N * act_dim]`` (scaled to ``[-1, 1]``).
        :param reward: scalar team rewards ``[n_envs]``; not stored (the per-agent rewards are).
        :param done: episode-end flags ``[n_envs]``.
        :param infos: one info dict per env, each with ``"agent_rewards"`` of shape ``[N]``.
        """
        agent_rewards = self._agent_rewards(infos)
        action = action.reshape((self.n_envs, self.action_dim))
        self.observations[self.pos] = np.array(obs)
        if self.optimize_memory_usage:
            self.observations[(self.pos + 1) % self.buffer_size] = np.array(next_obs)
        else:
            self.next_observations[self.pos] = np.array(next_obs)
        self.actions[self.pos] = np.array(action)
        self.rewards[self.pos] = agent_rewards
        self.dones[self.pos] = np.array(done)
        if self.handle_timeout_termination:
            self.timeouts[self.pos] = np.array([info.get("TimeLimit.truncated", False) for info in infos])
        self.pos += 1
        if self.pos == self.buffer_size:
            self.full = True
            self.pos = 0

    def sample(self, batch_size: int, env: VecNormalize | None = None) -> ReplayBufferSamples:
        """A batch of ``batch_size`` transitions, uniformly drawn (see ``sample_without_replacement``)."""
        if not self.sample_without_replacement:
            return super().sample(batch_size, env=env)
        stored = (self.buffer_size if self.full else self.pos) * self.n_envs
        flat = distinct_indices(stored, batch_size)
        return self._samples_at(flat // self.n_envs, flat % self.n_envs, env)

    def _get_samples(self, batch_inds: np.ndarray, env: VecNormalize | None = None) -> ReplayBufferSamples:
        # SB3's buffers draw from the global numpy generator, which SB3's set_random_seed seeds
        env_indices = np.random.randint(0, high=self.n_envs, size=(len(batch_inds),))  # noqa: NPY002
        return self._samples_at(batch_inds, env_indices, env)

    def _samples_at(
        self, batch_inds: np.ndarray, env_indices: np.ndarray, env: VecNormalize | None
    ) -> ReplayBufferSamples:
        if self.optimize_memory_usage:
            next_obs = self.observations[(batch_inds + 1) % self.buffer_size, env_indices]
        else:
            next_obs = self.next_observations[batch_inds, env_indices]
        obs = self.observations[batch_inds, env_indices]
        if env is not None:
            obs, next_obs = self._normalize_obs(obs, env), self._normalize_obs(next_obs, env)
        dones = self.dones[batch_inds, env_indices] * (1 - self.timeouts[batch_inds, env_indices])
        rewards = self.rewards[batch_inds, env_indices]
        if env is not None:
            rewards = self._normalize_reward(rewards, env)
        # fancy indexing already made fresh arrays: share their memory instead of copying again
        return ReplayBufferSamples(
            observations=self.to_torch(obs, copy=False),
            actions=self.to_torch(self.actions[batch_inds, env_indices], copy=False),
            next_observations=self.to_torch(next_obs, copy=False),
            dones=self.to_torch(dones.reshape(-1, 1), copy=False),
            rewards=self.to_torch(rewards, copy=False),
        )


def distinct_indices(n: int, size: int) -> np.ndarray:
    """``size`` distinct integers drawn uniformly from ``range(n)`` (with replacement when ``n < size``), from the
    global numpy generator as SB3's draws: a draw with replacement whose repeats are drawn again until none is
    left (a few at most when ``size`` is small against ``n``), which leaves every subset equally likely."""
    indices = np.random.randint(0, n, size=size)  # noqa: NPY002
    if n < size:
        return indices
    while True:
        unique = np.unique(indices)
        if unique.size == size:
            return indices
        indices = np.concatenate([unique, np.random.randint(0, n, size=size - unique.size)])  # noqa: NPY002
