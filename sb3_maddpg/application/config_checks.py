"""Checks of a config entry that need the classes it names or the machine it runs on.

:func:`sb3_maddpg.application.run_config.validate_entry` calls these after its key, type and range checks, so that a
bad entry fails at validation (``--dry-run`` included) with a one-line :class:`ConfigError`, not with a traceback
from inside torch, numpy or a callback once training starts:

* keyword arguments of a ``callback`` or a ``replay_buffer_class`` are bound to the class's signature;
* (``policy_kwargs`` go to ``MADDPGPolicy`` itself, built once on the scenario's spaces, in
  :func:`~sb3_maddpg.application.run_config.check_algorithm_arguments`);
* the replay buffer, the parallel arenas and the networks must fit in the memory the machine has now; the
  message gives the figure they would need.
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Mapping
from typing import Any

from sb3_maddpg.common.utils import available_memory_bytes, format_bytes

__all__ = [
    "ARENA_BYTES_PER_VALUE",
    "check_callback_kwargs",
    "check_memory_budget",
    "check_replay_buffer_kwargs",
    "import_class",
]

#: Bytes an arena of the batched simulator holds per value of its per-pursuer state and observation: a generous
#: estimate (float64 copies of poses and observations in the simulator, float32 ones in SB3's rollout), for the
#: budget check only.
ARENA_BYTES_PER_VALUE = 256
#: Arguments SB3 passes to the replay buffer itself; ``replay_buffer_kwargs`` may not set them.
_BUFFER_ARGUMENTS = ("buffer_size", "observation_space", "action_space", "device", "n_envs", "optimize_memory_usage")


class ConfigError(ValueError):
    """A bad hyper-parameter file: the message names the entry, the key and the accepted values."""


def _config_error(message: str) -> Exception:

    return ConfigError(message)


def import_class(name: str, where: str, what: str) -> type:
    """The class ``module.ClassName`` names.

    :param name: the dotted name.
    :param where: the entry, for the message.
    :param what: the key, for the message.
    :raises ConfigError: if it cannot be imported or is not a class.
    """
    module_name, _, class_name = name.rpartition(".")
    try:
        cls = getattr(importlib.import_module(module_name), class_name)
    except (ImportError, AttributeError, ValueError) as exc:
        raise _config_error(f"{where}: {what} {name!r} cannot be imported: {exc}") from None
    if not isinstance(cls, type):
        raise _config_error(f"{where}: {what} {name!r} is not a class")
    return cls


def _bind(cls: type, kwargs: Any, where: str, what: str, skip: tuple[str, ...] = ()) -> None:
    if not isinstance(kwargs, Mapping) or not all(isinstance(key, str) for key in kwargs):
        raise _config_error(f"{where}: {what} keyword arguments must be a mapping of names to values, got {kwargs!r}")
    taken = sorted(set(kwargs) & set(skip))
    if taken:
        raise _config_error(f"{where}: {what} cannot set {taken} (SB3 passes them to {cls.__name__})")
    signature = inspect.signature(cls)
    accepted = sorted(name for name in signature.parameters if name not in ("self", *skip))
    try:
        # the arguments SB3 passes itself are left out: only the entry's own keywords are checked
        signature.bind_partial(**kwargs) if skip else signature.bind(**kwargs)
    except TypeError as exc:
        raise _config_error(
            f"{where}: {what}: {cls.__name__} does not take {dict(kwargs)!r} ({exc}); accepted: {accepted}"
        ) from None


def check_callback_kwargs(item: Any, where: str) -> None:
    """One ``callback`` item (``'module.Class'`` or ``{'module.Class': {kwargs}}``) names an SB3 callback class
    whose constructor takes those keyword arguments and accepts their values."""
    from stable_baselines3.common.callbacks import BaseCallback

    name, kwargs = next(iter(item.items())) if isinstance(item, dict) else (item, {})
    cls = import_class(name, where, "callback")
    if not issubclass(cls, BaseCallback):
        raise _config_error(f"{where}: callback {name!r} is not an SB3 callback (a BaseCallback subclass)")
    _bind(cls, {} if kwargs is None else kwargs, where, f"callback {name!r}")
    try:
        # the class checks its own values (e.g. EvaderCurriculumCallback's scales): build it once here, so that a bad
        # value fails before a run directory is made rather than when training starts
        cls(**(kwargs or {}))
    except (ValueError, TypeError) as exc:
        raise _config_error(f"{where}: callback {name!r}: {exc}") from None


def check_replay_buffer_kwargs(cls: type, kwargs: Any, where: str) -> None:
    """``replay_buffer_kwargs`` fit ``cls``'s constructor (besides the arguments SB3 passes)."""
    _bind(cls, kwargs, where, "replay_buffer_kwargs", skip=_BUFFER_ARGUMENTS)


def _net_sizes(net_arch: Any) -> tuple[list[int], list[int]] | None:
    """``(actor sizes, critic sizes)`` of a ``net_arch`` made of ints (``None`` for anything else: the policy's
    constructor gives the message then)."""
    if net_arch is None:
        return [64, 64], [64, 64]
    if isinstance(net_arch, dict):
        pi, qf = net_arch.get("pi", []), net_arch.get("qf", [])
    else:
        pi = qf = net_arch
    sizes = [pi, qf]
    if not all(
        isinstance(s, list | tuple) and all(isinstance(n, int) and not isinstance(n, bool) for n in s) for s in sizes
    ):
        return None
    return list(pi), list(qf)


def _policy_bytes(kwargs: Mapping[str, Any], n_agents: int, obs_dim: int, act_dim: int) -> int:
    """Bytes of the networks (actors, critics, their targets and two Adam moments each), float32."""
    sizes = _net_sizes(kwargs.get("net_arch"))
    if sizes is None:
        return 0
    pi, qf = sizes

    def parameters(layers: list[int]) -> int:
        return sum((a + 1) * b for a, b in zip(layers[:-1], layers[1:], strict=True))

    actor = parameters([obs_dim + n_agents, *[max(n, 0) for n in pi], act_dim])
    critic = parameters([n_agents * (obs_dim + act_dim) + n_agents, *[max(n, 0) for n in qf], 1])
    n_critics = kwargs.get("n_critics", 1) if isinstance(kwargs.get("n_critics", 1), int) else 1
    total = n_agents * (actor + max(n_critics, 1) * critic)
    return 4 * 4 * total


def check_memory_budget(entry: Mapping[str, Any], n_agents: int, obs_dim: int, where: str) -> None:
    """The replay buffer, the arenas and the networks an entry asks for fit in the memory available now.

    :param entry: the validated entry (``buffer_size``, ``n_envs``, ``optimize_memory_usage``, ``policy_kwargs``
        already parsed or a mapping).
    :param n_agents: number of pursuers.
    :param obs_dim: size of one pursuer's observation.
    :param where: the entry, for the message.
    :raises ConfigError: with the figure each part would need and the memory available.
    """
    try:
        n_envs = int(entry.get("n_envs", 1))
        buffer_size = int(entry.get("buffer_size", 1_000_000))
    except (TypeError, ValueError):
        return  # not a number: MADDPG's own check (which runs next) names the value
    if n_envs < 1 or buffer_size < 1:
        return
    rows = max(buffer_size // n_envs, 1) * n_envs
    observation_copies = 1 if entry.get("optimize_memory_usage") else 2
    # float32 observations (and next observations), actions, per-agent rewards, dones and timeouts
    buffer_bytes = 4 * rows * (observation_copies * n_agents * obs_dim + n_agents + n_agents + 2)
    arena_bytes = ARENA_BYTES_PER_VALUE * n_envs * n_agents * (obs_dim + 3)
    policy_kwargs = entry.get("policy_kwargs")
    network_bytes = _policy_bytes(policy_kwargs, n_agents, obs_dim, 1) if isinstance(policy_kwargs, Mapping) else 0
    needed = buffer_bytes + arena_bytes + network_bytes
    available = available_memory_bytes()
    if available is not None and needed > available:
        raise _config_error(
            f"{where}: needs about {format_bytes(needed)} of memory (replay buffer of buffer_size={buffer_size}: "
            f"{format_bytes(buffer_bytes)}, {n_envs} arenas: {format_bytes(arena_bytes)}, networks: "
            f"{format_bytes(network_bytes)}); {format_bytes(available)} is available: lower buffer_size, n_envs or "
            "net_arch"
        )
