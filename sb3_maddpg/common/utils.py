"""Helpers that check the multi-agent environment convention and read its dimensions.

The convention (see ``docs/maddpg.md``): the observation space is ``Box(N, obs_dim)`` (row ``i`` is robot ``i``'s
own observation), the action space is a flat ``Box(N * act_dim,)`` (slice ``i * act_dim:(i + 1) * act_dim`` is
robot ``i``'s command), the reward is a scalar team reward and ``info["agent_rewards"]`` holds the ``N``
per-agent rewards.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from gymnasium import spaces


class AgentDims(NamedTuple):
    """Sizes of a multi-agent task.

    :param n_agents: number of agents ``N`` (rows of the observation space).
    :param obs_dim: size of one agent's observation.
    :param act_dim: size of one agent's action (``action_dim // N``).
    """

    n_agents: int
    obs_dim: int
    act_dim: int


def multi_agent_dims(observation_space: spaces.Space, action_space: spaces.Space) -> AgentDims:
    """Check that the spaces follow the multi-agent convention and return ``(N, obs_dim, act_dim)``.

    :param observation_space: must be a ``Box`` of shape ``(N, obs_dim)``.
    :param action_space: must be a flat ``Box`` of shape ``(N * act_dim,)`` with finite bounds.
    :return: the agent count and per-agent sizes.
    :raises ValueError: naming the offending space and what was expected.
    """
    if not isinstance(observation_space, spaces.Box):
        raise ValueError(
            f"MADDPG needs a Box observation space of shape (n_agents, obs_dim), got {observation_space!r}"
        )
    if len(observation_space.shape) != 2:
        raise ValueError(
            f"MADDPG needs a 2-D observation space of shape (n_agents, obs_dim) (row i = agent i's observation), "
            f"got shape {observation_space.shape}"
        )
    n_agents, obs_dim = (int(s) for s in observation_space.shape)
    if n_agents < 1 or obs_dim < 1:
        raise ValueError(
            f"observation space shape must have n_agents >= 1 and obs_dim >= 1, got {observation_space.shape}"
        )
    if not isinstance(action_space, spaces.Box):
        raise ValueError(f"MADDPG needs a flat Box action space of shape (n_agents * act_dim,), got {action_space!r}")
    if len(action_space.shape) != 1:
        raise ValueError(
            f"MADDPG needs a flat 1-D action space of shape (n_agents * act_dim,), got shape {action_space.shape}"
        )
    action_dim = int(action_space.shape[0])
    if action_dim == 0 or action_dim % n_agents != 0:
        raise ValueError(
            f"action dimension {action_dim} is not a positive multiple of the number of agents {n_agents} "
            f"(observation space shape {observation_space.shape}); expected n_agents * act_dim actions"
        )
    if not (np.all(np.isfinite(action_space.low)) and np.all(np.isfinite(action_space.high))):
        raise ValueError(
            f"the action space must have finite bounds, got low={action_space.low} high={action_space.high}"
        )
    return AgentDims(n_agents, obs_dim, action_dim // n_agents)
