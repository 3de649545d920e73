"""Helpers that check the multi-agent environment convention and read its dimensions.

The convention (see ``docs/maddpg.md``): the observation space is ``Box(N, obs_dim)`` (row ``i`` is robot ``i``'s
own observation), the action space is a flat ``Box(N * act_dim,)`` (slice ``i * act_dim:(i + 1) * act_dim`` is
robot ``i``'s command), the reward is a scalar team reward and ``info["agent_rewards"]`` holds the ``N``
per-agent rewards.
"""

from __future__ import annotations

from typing import Any, NamedTuple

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


def resolve_device(device: str) -> Any:
    """The ``torch.device`` a ``--device`` value names, refusing one this machine cannot run on.

    SB3's ``get_device`` quietly falls back to the CPU when CUDA is missing, so a run asked to use ``cuda`` would
    train on the CPU and record ``cuda``; here that is an error instead.

    :param device: ``"auto"`` (CUDA if available, else the CPU), ``"cpu"``, ``"cuda"``, ``"cuda:<index>"`` or
        ``"mps"``.
    :return: the device.
    :raises ValueError: naming the value: not a device string, or a device this machine does not have.
    """
    import torch as th

    if not isinstance(device, str):
        raise ValueError(f"device must be a string such as 'cpu', 'cuda' or 'auto', got {device!r}")
    if device == "auto":
        return th.device("cuda" if th.cuda.is_available() else "cpu")
    try:
        resolved = th.device(device)
    except (RuntimeError, TypeError, ValueError):
        raise ValueError(f"device {device!r} is not a torch device; use auto, cpu, cuda, cuda:<index> or mps") from None
    if resolved.type == "cuda":
        if not th.cuda.is_available():
            build = "built without CUDA" if th.version.cuda is None else "no CUDA GPU is visible"
            raise ValueError(f"device {device!r}: CUDA is not available (torch {th.__version__}, {build}); use cpu")
        if resolved.index is not None and resolved.index >= th.cuda.device_count():
            raise ValueError(f"device {device!r}: this machine has {th.cuda.device_count()} CUDA device(s)")
    elif resolved.type == "mps":
        if not th.backends.mps.is_available():
            raise ValueError(f"device {device!r}: MPS is not available on this machine; use cpu")
    elif resolved.type != "cpu":
        raise ValueError(f"device {device!r}: sb3-maddpg runs on auto, cpu, cuda, cuda:<index> or mps")
    return resolved


def available_memory_bytes() -> int | None:
    """Memory the system could give a new allocation now (``MemAvailable`` of ``/proc/meminfo``), or ``None``
    where that is unknown (not Linux)."""
    try:
        with open("/proc/meminfo") as file:
            for line in file:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def format_bytes(count: float) -> str:
    """``count`` bytes as ``"1.5 GiB"`` (binary units)."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if count < 1024 or unit == "TiB":
            return f"{count:.1f} {unit}" if unit != "B" else f"{int(count)} B"
        count /= 1024
    raise AssertionError("unreachable")
