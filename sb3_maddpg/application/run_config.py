"""rl-baselines3-zoo hyper-parameter YAML: loading, validation and conversion to MADDPG keyword arguments.

The format is the zoo's (``zoo_configs/maddpg.yml``): the top-level key is an env id (or ``default``); each entry
holds ``n_timesteps``, ``policy``, ``policy_kwargs`` (a mapping or an expression string, parsed without
``eval``), ``n_envs``, ``env_kwargs``, ``normalize``, ``noise_type`` / ``noise_std``, ``callback`` and any keyword
argument of the algorithm's constructor. ``sb3-maddpg train`` reads it without rl_zoo3 and builds exactly what
the zoo builds (schedules from ``lin_<x>`` strings, the zoo's noise objects, ``VecNormalize`` kwargs).

Validation runs before the env, the buffer or the run directory exist: an unknown key, an unknown condition,
reward or evader raises :class:`ConfigError` naming the entry, the key and the accepted values; the algorithm's
values are checked by ``MADDPG`` and ``MADDPGPolicy`` themselves (:func:`check_algorithm_arguments`), so the
YAML and Python paths give the same message.
"""

from __future__ import annotations

import copy
import importlib
import inspect
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
import torch as th
import yaml
from gymnasium import spaces
from stable_baselines3.common.utils import ConstantSchedule

from pursuit_evasion.config import (
    REWARD_KINDS,
    ArenaConfig,
    make_config,
    parse_conditions,
    parse_training_scales,
)
from pursuit_evasion.core import check_mixtures
from pursuit_evasion.evaders import make_evader
from pursuit_evasion.observations import OBSERVATION_KINDS, check_observation, observation_dim
from pursuit_evasion.registration import SCENARIO_ENV_IDS, is_pursuit_evasion_id, registered_kwargs
from pursuit_evasion.scripted import SCRIPTED_POLICIES, check_base_policy
from sb3_maddpg.application.config_checks import (
    ConfigError,
    check_callback_kwargs,
    check_memory_budget,
    check_replay_buffer_kwargs,
)
from sb3_maddpg.application.safe_expressions import ExpressionError, parse_expression
from sb3_maddpg.common.buffers import MultiAgentReplayBuffer
from sb3_maddpg.maddpg import MADDPG, MADDPGPolicy

__all__ = [
    "RESERVED_KEYS",
    "TRAIN_ZOO_KEYS",
    "ZOO_ONLY_KEYS",
    "ConfigError",
    "RunConfig",
    "accepted_keys",
    "algorithm_keys",
    "build_action_noise",
    "build_callbacks",
    "build_model_kwargs",
    "check_algorithm_arguments",
    "eval_expression",
    "load_run_config",
    "load_yaml",
    "normalize_kwargs",
    "select_entry",
    "validate_entry",
    "validate_env_kwargs",
    "validate_file",
]


#: Zoo keys that ``sb3-maddpg train`` handles itself (not algorithm arguments).
TRAIN_ZOO_KEYS: tuple[str, ...] = (
    "n_timesteps",
    "policy",
    "n_envs",
    "env_kwargs",
    "normalize",
    "noise_type",
    "noise_std",
    "callback",
)
#: Zoo keys valid for ``python -m sb3_maddpg.zoo`` only (the zoo's wrappers); ``sb3-maddpg train`` refuses them.
ZOO_ONLY_KEYS: tuple[str, ...] = ("env_wrapper", "vec_env_wrapper", "frame_stack", "monitor_kwargs")
#: Constructor arguments the command line sets; the zoo passes them too, so a YAML must not.
RESERVED_KEYS: dict[str, str] = {
    "env": "the env id is the entry's key",
    "seed": "use --seed",
    "verbose": "use --verbose",
    "tensorboard_log": "the run directory holds the tensorboard logs (zoo: -tb)",
    "device": "use --device",
    "_init_setup_model": "internal",
}
NOISE_TYPES: tuple[str, ...] = ("normal", "ornstein-uhlenbeck")
ENV_ARGUMENTS: tuple[str, ...] = (
    "condition",
    "reward",
    "observation",
    "base_policy",
    "observe_base",
    "n_pursuers",
    "n_boundary_points",
    "evader",
    "evader_training_scale",
    "render_mode",
)
RENDER_MODES: tuple[Any, ...] = (None, "rgb_array", "human")
#: ``warmup_policy`` names: scripted controllers the training layer builds for the entry's scenario (every one of
#: :data:`~pursuit_evasion.scripted.SCRIPTED_POLICIES`, as for ``base_policy``).
WARMUP_POLICY_NAMES: tuple[str, ...] = tuple(SCRIPTED_POLICIES)


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _int_at_least(low: int) -> tuple[str, Callable[[Any], bool]]:
    return f"an int >= {low}", lambda v: _is_int(v) and v >= low


def _number_in(low: float, high: float = math.inf) -> tuple[str, Callable[[Any], bool]]:
    text = f"a number >= {low}" if high == math.inf else f"a number in [{low}, {high}]"
    return text, lambda v: _is_number(v) and low <= v <= high


def algorithm_keys() -> tuple[str, ...]:
    """Keyword arguments of ``MADDPG.__init__`` a YAML entry may set (all but the reserved ones)."""

    names = inspect.signature(MADDPG.__init__).parameters
    return tuple(name for name in names if name not in ("self", "policy", *RESERVED_KEYS))


def accepted_keys(for_zoo: bool = False) -> list[str]:
    """Every key an entry may have (``for_zoo`` adds the zoo's wrapper keys)."""
    keys = [*TRAIN_ZOO_KEYS, *algorithm_keys()]
    return sorted(set(keys) | (set(ZOO_ONLY_KEYS) if for_zoo else set()))


def eval_expression(text: str, where: str) -> Any:
    """The value of a zoo expression string (``policy_kwargs`` etc.), parsed without ``eval`` (the grammar of
    :mod:`sb3_maddpg.application.safe_expressions`: literals, ``dict(...)``, ``nn.ReLU``-style names); a refusal is a
    :class:`ConfigError` naming ``where``."""

    try:
        return parse_expression(text)
    except ExpressionError as exc:
        raise ConfigError(f"{where}: {exc}") from None


def load_yaml(path: str | Path) -> dict[str, dict[str, Any]]:
    """Read a hyper-parameter YAML: a mapping of env id (or ``default``) to an entry mapping."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"config file {str(path)!r} does not exist")
    try:
        data = yaml.safe_load(path.read_bytes().decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not a UTF-8 text file ({exc.reason} at byte {exc.start}); is it a YAML?") from None
    except yaml.YAMLError as exc:
        reason = " ".join(str(exc).split())  # PyYAML's message spans lines; the error is one line
        raise ConfigError(f"{path}: not valid YAML: {reason}") from None
    if not isinstance(data, dict) or not data:
        raise ConfigError(f"{path}: expected a mapping of env id -> hyper-parameters, got {type(data).__name__}")
    for env_id, entry in data.items():
        if not isinstance(env_id, str):
            raise ConfigError(f"{path}: top-level key {env_id!r} must be an env id string (quote it)")
        if not isinstance(entry, dict):
            raise ConfigError(f"{path}: entry {env_id!r} must be a mapping of hyper-parameters, got {entry!r}")
        bad_keys = [key for key in entry if not isinstance(key, str)]
        if bad_keys:
            raise ConfigError(f"{path}: entry {env_id!r} has key(s) {bad_keys} that are not names")
    return data


def select_entry(data: Mapping[str, dict[str, Any]], env_id: str | None, source: str = "config") -> tuple[str, dict]:
    """The entry for ``env_id`` (falling back to ``default`` as the zoo does); with ``env_id=None`` the file's only
    entry. Returns ``(env_id, a deep copy of the entry)``."""
    if env_id is None:
        ids = [key for key in data if key != "default"]
        if len(ids) != 1:
            raise ConfigError(f"{source} has entries {sorted(data)}; choose one with --env-id")
        env_id = ids[0]
    if env_id in data:
        return env_id, copy.deepcopy(data[env_id])
    if "default" in data:
        return env_id, copy.deepcopy(data["default"])
    raise ConfigError(f"{source} has no entry for env id {env_id!r} and no 'default'; entries: {sorted(data)}")


def _check(where: str, key: str, value: Any, spec: tuple[str, Callable[[Any], bool]]) -> None:
    description, ok = spec
    if not ok(value):
        raise ConfigError(f"{where}: {key} must be {description}, got {value!r}")


def validate_env_kwargs(env_id: str, env_kwargs: Any, where: str) -> ArenaConfig:
    """Check a pursuit-evasion entry's ``env_kwargs`` and return the training scenario they give.

    :raises ConfigError: unknown key (lists the accepted ones), bad condition, reward, evader or render mode, a
        condition or reward that contradicts the env id, or any scenario value the simulator refuses.
    """
    if env_kwargs is None:
        env_kwargs = {}
    if not isinstance(env_kwargs, dict):
        raise ConfigError(f"{where}: env_kwargs must be a mapping, got {env_kwargs!r}")
    config_fields = [f.name for f in fields(ArenaConfig)]
    accepted = sorted(set(ENV_ARGUMENTS) | set(config_fields))
    unknown = sorted(set(env_kwargs) - set(accepted))
    if unknown:
        raise ConfigError(f"{where}: unknown env_kwargs key(s) {unknown}; accepted: {accepted}")
    fixed = registered_kwargs(env_id)
    merged = {**fixed, **env_kwargs}
    try:
        conditions = parse_conditions(merged.pop("condition", 1))
    except ValueError as exc:
        raise ConfigError(f"{where}: env_kwargs.condition: {exc}") from None
    # A mixture of conditions trains in several; the run is evaluated in its first, which is the id's.
    given = {"condition": conditions[0], "reward": env_kwargs.get("reward")}
    for key in ("condition", "reward"):
        if key in env_kwargs and key in fixed and given[key] != fixed[key]:
            raise ConfigError(
                f"{where}: env_kwargs.{key}={env_kwargs[key]!r} contradicts the env id {env_id!r} ({key}="
                f"{fixed[key]!r}); use that scenario's id ({sorted(SCENARIO_ENV_IDS)}) or PursuitEvasion-v0"
                + (" (a mixture of conditions starts with the id's)" if key == "condition" else "")
            )
    condition = conditions[0]
    reward = merged.pop("reward", "encircle")
    if reward not in REWARD_KINDS:
        raise ConfigError(f"{where}: env_kwargs.reward must be one of {list(REWARD_KINDS)}, got {reward!r}")
    observation = merged.pop("observation", None)
    if observation is not None and observation not in OBSERVATION_KINDS:
        raise ConfigError(
            f"{where}: env_kwargs.observation must be one of {list(OBSERVATION_KINDS)}, got {observation!r}"
        )
    try:
        check_base_policy(merged.pop("base_policy", None), merged.pop("observe_base", False))
    except ValueError as exc:
        raise ConfigError(f"{where}: env_kwargs: {exc}") from None
    evader = merged.pop("evader", "voronoi")
    try:
        make_evader(evader)
    except ValueError as exc:
        raise ConfigError(f"{where}: env_kwargs.evader: {exc}") from None
    try:
        scales = parse_training_scales(merged.get("evader_training_scale", 1.0), conditions)
        check_mixtures(conditions, evader, merged, scales)
    except ValueError as exc:
        raise ConfigError(f"{where}: env_kwargs: {exc}") from None
    merged["evader_training_scale"] = scales[0]
    render_mode = merged.pop("render_mode", None)
    if render_mode not in RENDER_MODES:
        raise ConfigError(f"{where}: env_kwargs.render_mode must be one of {list(RENDER_MODES)}, got {render_mode!r}")
    for key in ("n_pursuers", "n_boundary_points", "max_steps"):
        if key in merged and not (_is_int(merged[key]) and merged[key] >= (3 if key != "max_steps" else 1)):
            low = 3 if key != "max_steps" else 1
            raise ConfigError(f"{where}: env_kwargs.{key} must be an int >= {low}, got {merged[key]!r}")
    for key, value in merged.items():
        if not (_is_number(value) or (key == "c" and value is None)):  # c: null means alpha * e
            raise ConfigError(f"{where}: env_kwargs.{key} must be a number, got {value!r}")
    try:
        return make_config(condition, **merged)
    except ValueError as exc:
        raise ConfigError(f"{where}: env_kwargs: {exc}") from exc


def normalize_kwargs(value: Any, where: str = "normalize") -> dict[str, Any] | None:
    """``VecNormalize`` keyword arguments of a zoo ``normalize`` value (``false``/``null``: ``None``).

    MADDPG learns from per-agent rewards in ``info``, so ``norm_reward`` must be false: ``normalize: true`` (the
    zoo's obs + reward normalisation) is refused with the accepted form.
    """
    if value is None or value is False:
        return None
    if value is True:
        raise ConfigError(
            f"{where}: 'true' normalises the reward too, which MADDPG refuses (it learns from info['agent_rewards']);"
            ' use "dict(norm_obs=True, norm_reward=False)" or false'
        )
    kwargs = eval_expression(value, where) if isinstance(value, str) else value
    if not isinstance(kwargs, dict):
        raise ConfigError(f"{where}: must be false, a mapping or a dict(...) string, got {value!r}")
    if kwargs.get("norm_reward", True):
        raise ConfigError(f"{where}: norm_reward must be False for MADDPG, got {kwargs!r}")
    return dict(kwargs)


def _validate_callback(value: Any, where: str) -> None:

    items = value if isinstance(value, list) else [value]
    for item in items:
        name = next(iter(item)) if isinstance(item, dict) and len(item) == 1 else item
        if not isinstance(name, str) or "." not in name:
            raise ConfigError(
                f"{where}: callback must be 'module.ClassName', {{'module.ClassName': {{kwargs}}}} or a list of them, "
                f"got {item!r}"
            )
        check_callback_kwargs(item, where)


def _check_curriculum_without_scale_mixture(entry: Mapping[str, Any], where: str) -> None:
    """An evader curriculum sets one scale in every arena, so it cannot keep a mixture of training scales. Runs after
    :func:`validate_env_kwargs` and :func:`_validate_callback`, so both values parse."""
    from sb3_maddpg.application.curriculum import EvaderCurriculumCallback

    env_kwargs = entry.get("env_kwargs") or {}
    scale = env_kwargs.get("evader_training_scale", 1.0)
    if len(parse_training_scales(scale, parse_conditions(env_kwargs.get("condition", 1)))) < 2:
        return
    if any(isinstance(callback, EvaderCurriculumCallback) for callback in build_callbacks(entry.get("callback"))):
        raise ConfigError(
            f"{where}: EvaderCurriculumCallback sets one evader_training_scale in every arena, so it would replace "
            f"the mixture {scale!r}; give one scale, or drop the curriculum"
        )


def _validate_policy(value: Any, where: str) -> None:

    aliases = sorted(MADDPG.policy_aliases)
    if not isinstance(value, str) or (value not in aliases and "." not in value):
        raise ConfigError(f"{where}: policy must be one of {aliases} or 'module.ClassName', got {value!r}")


def _validate_policy_kwargs(value: Any, where: str) -> dict[str, Any]:

    kwargs = eval_expression(value, f"{where}.policy_kwargs") if isinstance(value, str) else value
    if not isinstance(kwargs, dict):
        raise ConfigError(f"{where}: policy_kwargs must give a dict, got {kwargs!r}")
    accepted = [
        name
        for name in inspect.signature(MADDPGPolicy.__init__).parameters
        if name not in ("self", "observation_space", "action_space", "lr_schedule")
    ]
    unknown = sorted(set(kwargs) - set(accepted))
    if unknown:
        raise ConfigError(f"{where}: unknown policy_kwargs key(s) {unknown}; accepted: {accepted}")
    return kwargs


def validate_entry(env_id: str, entry: Mapping[str, Any], for_zoo: bool = False, source: str = "config") -> None:
    """Check one entry completely (keys, types, ranges, env_kwargs, expression strings).

    :param env_id: the entry's env id.
    :param entry: the hyper-parameters.
    :param for_zoo: accept the zoo's wrapper keys (``env_wrapper`` ...), which only the zoo applies.
    :param source: file name for the messages.
    :raises ConfigError: on the first problem.
    """
    where = f"{source} [{env_id}]"
    for key, reason in RESERVED_KEYS.items():
        if key in entry:
            raise ConfigError(f"{where}: {key!r} cannot be set in the YAML ({reason})")
    accepted = accepted_keys(for_zoo)
    unknown = sorted(set(entry) - set(accepted))
    if unknown:
        hint = (
            "" if for_zoo or not set(unknown) & set(ZOO_ONLY_KEYS) else " (zoo wrappers: use python -m sb3_maddpg.zoo)"
        )
        raise ConfigError(f"{where}: unknown key(s) {unknown}{hint}; accepted: {accepted}")
    if for_zoo and entry.get("warmup_policy") is not None:
        raise ConfigError(
            f"{where}: warmup_policy names are resolved by `sb3-maddpg train` only; the zoo passes values to "
            f"MADDPG unchanged (remove it, or train with sb3-maddpg train)"
        )
    env_kwargs = entry.get("env_kwargs") if isinstance(entry.get("env_kwargs"), dict) else {}
    if entry.get("warmup_policy") is not None and env_kwargs.get("base_policy") is not None:
        raise ConfigError(
            f"{where}: warmup_policy {entry['warmup_policy']!r} with env_kwargs.base_policy "
            f"{env_kwargs['base_policy']!r}: the warm-up's turns would be added to the base's; use one of them"
        )
    if for_zoo and isinstance(entry.get("critic_learning_rate"), str):
        raise ConfigError(
            f"{where}: critic_learning_rate {entry['critic_learning_rate']!r}: the zoo converts only learning_rate's "
            f"'lin_<x>'; give a number, or train with sb3-maddpg train"
        )
    if "n_timesteps" not in entry:
        raise ConfigError(f"{where}: n_timesteps is required (an int >= 1)")
    n_timesteps = entry["n_timesteps"]
    if not (_is_number(n_timesteps) and n_timesteps >= 1 and float(n_timesteps).is_integer()):
        raise ConfigError(f"{where}: n_timesteps must be an int >= 1 (1e6 written as 1000000), got {n_timesteps!r}")
    if "n_envs" in entry:
        _check(where, "n_envs", entry["n_envs"], _int_at_least(1))
    if "policy" in entry:
        _validate_policy(entry["policy"], where)
    if "policy_kwargs" in entry:
        _validate_policy_kwargs(entry["policy_kwargs"], where)
    warmup = entry.get("warmup_policy")
    if warmup is not None and warmup not in WARMUP_POLICY_NAMES:
        raise ConfigError(f"{where}: warmup_policy must be null or one of {list(WARMUP_POLICY_NAMES)}, got {warmup!r}")
    buffer_kwargs = entry.get("replay_buffer_kwargs")
    if isinstance(buffer_kwargs, str) and not isinstance(
        eval_expression(buffer_kwargs, f"{where}.replay_buffer_kwargs"), dict
    ):
        raise ConfigError(f"{where}: replay_buffer_kwargs must give a dict, got {entry['replay_buffer_kwargs']!r}")
    buffer_class = _validate_replay_buffer_class(entry.get("replay_buffer_class"), where)
    if buffer_kwargs is not None:
        parsed = eval_expression(buffer_kwargs, where) if isinstance(buffer_kwargs, str) else buffer_kwargs
        check_replay_buffer_kwargs(buffer_class, parsed, where)
    if "normalize" in entry:
        normalize_kwargs(entry["normalize"], f"{where}.normalize")
    if entry.get("noise_type") is not None:
        if entry["noise_type"] not in NOISE_TYPES:
            raise ConfigError(f"{where}: noise_type must be one of {list(NOISE_TYPES)}, got {entry['noise_type']!r}")
        if "noise_std" not in entry:
            raise ConfigError(f"{where}: noise_type needs noise_std (a number >= 0)")
        if "action_noise" in entry:
            raise ConfigError(f"{where}: give either noise_type/noise_std (the zoo's noise) or action_noise, not both")
    if "noise_std" in entry:
        _check(where, "noise_std", entry["noise_std"], _number_in(0.0))
        if entry.get("noise_type") is None:
            raise ConfigError(f"{where}: noise_std needs noise_type, one of {list(NOISE_TYPES)}")
    if entry.get("callback") is not None:
        _validate_callback(entry["callback"], where)
    fit = None
    if is_pursuit_evasion_id(env_id):  # the memory budget first: it names what is too big before torch allocates
        fit = _scenario_fit(env_id, entry, validate_env_kwargs(env_id, entry.get("env_kwargs"), where), where)
        _check_mixtures_fit(entry, for_zoo, where)
        _check_curriculum_without_scale_mixture(entry, where)
    elif "env_kwargs" in entry and not isinstance(entry["env_kwargs"], dict | type(None)):
        raise ConfigError(f"{where}: env_kwargs must be a mapping, got {entry['env_kwargs']!r}")
    check_algorithm_arguments(entry, where, sizes=None if fit is None else fit[1:])


def _scenario_fit(
    env_id: str, entry: Mapping[str, Any], arena: ArenaConfig, where: str
) -> tuple[Mapping[str, Any], int, int]:
    """The entry's memory budget for the scenario's sizes (:mod:`sb3_maddpg.application.config_checks`); returns
    ``(policy_kwargs, n_pursuers, obs_dim)`` for the networks' check."""
    env_kwargs = {**registered_kwargs(env_id), **(entry.get("env_kwargs") or {})}
    observation = check_observation(env_kwargs.get("observation"), env_kwargs.get("reward", "encircle"))
    obs_dim = observation_dim(observation, arena.n_pursuers) + bool(env_kwargs.get("observe_base", False))
    value = entry.get("policy_kwargs") or {}
    policy_kwargs = eval_expression(value, f"{where}.policy_kwargs") if isinstance(value, str) else value
    check_memory_budget({**entry, "policy_kwargs": policy_kwargs}, arena.n_pursuers, obs_dim, where)
    return policy_kwargs, arena.n_pursuers, obs_dim


def _validate_replay_buffer_class(value: str | None, where: str) -> type:

    if value is None:
        return MultiAgentReplayBuffer
    if not isinstance(value, str):
        raise ConfigError(f"{where}: replay_buffer_class must be a class path such as 'module.Class', got {value!r}")
    if "." in value and not value.strip().endswith(")"):
        module_name, _, class_name = value.rpartition(".")
        try:
            cls = getattr(importlib.import_module(module_name), class_name)
        except (ImportError, AttributeError) as exc:
            raise ConfigError(f"{where}: replay_buffer_class {value!r} cannot be imported: {exc}") from exc
    else:
        cls = eval_expression(value, f"{where}.replay_buffer_class")
    if not (isinstance(cls, type) and issubclass(cls, MultiAgentReplayBuffer)):
        raise ConfigError(f"{where}: replay_buffer_class must be MultiAgentReplayBuffer or a subclass, got {value!r}")
    return cls


def _check_mixtures_fit(entry: Mapping[str, Any], for_zoo: bool, where: str) -> None:
    """A mixture of evaders or conditions (arena ``b`` runs member ``b mod k``) needs one batched env of at least
    ``k`` arenas: the zoo builds ``n_envs`` single-arena envs, each of which would run the first member only.
    Runs after :func:`validate_env_kwargs`, so the values parse."""
    env_kwargs = entry.get("env_kwargs") or {}
    evader = env_kwargs.get("evader", "voronoi")
    sizes = {
        "evader": len(evader.split("+")) if isinstance(evader, str) else 1,
        "condition": len(parse_conditions(env_kwargs.get("condition", 1))),
    }
    for key, k in sizes.items():
        if k < 2:
            continue
        value = env_kwargs[key]
        if for_zoo:
            raise ConfigError(
                f"{where}: env_kwargs.{key}={value!r} is a mixture, which needs one batched env (sb3-maddpg train); "
                "the zoo's single-arena envs would each run its first member only"
            )
        n_envs = entry.get("n_envs", 1)
        if _is_int(n_envs) and n_envs < k:
            raise ConfigError(
                f"{where}: env_kwargs.{key}={value!r} mixes {k} and needs n_envs >= {k} (arena b runs member b mod "
                f"{k}), got n_envs={n_envs}"
            )


def validate_file(path: str | Path, for_zoo: bool = False) -> dict[str, dict[str, Any]]:
    """Load a YAML and validate every entry (``default`` is validated against ``PursuitEvasion-v0``)."""
    data = load_yaml(path)
    for env_id, entry in data.items():
        validate_entry("PursuitEvasion-v0" if env_id == "default" else env_id, entry, for_zoo, str(path))
    return data


@dataclass(frozen=True)
class RunConfig:
    """One resolved, validated entry.

    :param env_id: the env id (a pursuit-evasion id for ``sb3-maddpg train``).
    :param hyperparams: the entry after command-line overrides (YAML values, not yet built into objects).
    :param source: the file it came from.
    """

    env_id: str
    hyperparams: dict[str, Any]
    source: str = "config"

    @property
    def n_timesteps(self) -> int:
        """Total environment steps."""
        return int(self.hyperparams["n_timesteps"])

    @property
    def n_envs(self) -> int:
        """Number of parallel arenas."""
        return int(self.hyperparams.get("n_envs", 1))

    @property
    def env_kwargs(self) -> dict[str, Any]:
        """Training env kwargs (the registered ones of the id, then the entry's)."""
        return {**registered_kwargs(self.env_id), **(self.hyperparams.get("env_kwargs") or {})}

    def to_yaml(self) -> str:
        """The resolved entry in the zoo's format (one top-level key), loadable by :func:`load_run_config`."""
        return yaml.safe_dump({self.env_id: self.hyperparams}, sort_keys=True)


def load_run_config(
    path: str | Path,
    env_id: str | None = None,
    overrides: Mapping[str, Any] | None = None,
    for_zoo: bool = False,
) -> RunConfig:
    """Read, select, override (``n_timesteps``, ``n_envs`` ... from the command line) and validate one entry.

    ``sb3-maddpg train`` needs a pursuit-evasion env id (``PursuitEvasion-v0`` or a scenario id).
    """
    data = load_yaml(path)
    env_id, entry = select_entry(data, env_id, str(path))
    entry.update({key: value for key, value in (overrides or {}).items() if value is not None})
    if not for_zoo and not is_pursuit_evasion_id(env_id):
        raise ConfigError(
            f"{path}: sb3-maddpg train runs the pursuit-evasion envs ({sorted(SCENARIO_ENV_IDS)} or "
            f"PursuitEvasion-v0), got {env_id!r}; other envs: python -m sb3_maddpg.zoo train"
        )
    validate_entry(env_id, entry, for_zoo, str(path))
    return RunConfig(env_id=env_id, hyperparams=entry, source=str(path))


def build_action_noise(hyperparams: Mapping[str, Any], n_actions: int) -> Any:
    """The zoo's noise object for ``noise_type`` / ``noise_std`` (``None`` when no ``noise_type``).

    As in the zoo, ``ornstein-uhlenbeck`` is SB3's ``OrnsteinUhlenbeckActionNoise(mean=0, sigma=noise_std)`` with
    its defaults ``theta=0.15, dt=0.01``; the paper's TF-Agents process is ``action_noise: ornstein-uhlenbeck``.
    """
    import numpy as np
    from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise

    noise_type = hyperparams.get("noise_type")
    if noise_type is None:
        return None
    mean, sigma = np.zeros(n_actions), float(hyperparams["noise_std"]) * np.ones(n_actions)
    if noise_type == "normal":
        return NormalActionNoise(mean=mean, sigma=sigma)
    return OrnsteinUhlenbeckActionNoise(mean=mean, sigma=sigma)


def build_callbacks(value: Any) -> list[Any]:
    """Instances of the zoo ``callback`` value (``'module.Class'``, ``{'module.Class': kwargs}`` or a list)."""
    if value is None:
        return []
    callbacks = []
    for item in value if isinstance(value, list) else [value]:
        name, kwargs = next(iter(item.items())) if isinstance(item, dict) else (item, {})
        module_name, _, class_name = name.rpartition(".")
        try:
            cls = getattr(importlib.import_module(module_name), class_name)
        except (ImportError, AttributeError) as exc:
            raise ConfigError(f"callback {name!r} cannot be imported: {exc}") from exc
        callbacks.append(cls(**(kwargs or {})))
    return callbacks


def preprocess_schedules(hyperparams: dict[str, Any]) -> dict[str, Any]:
    """The zoo's schedule preprocessing, for ``learning_rate`` and ``critic_learning_rate``: ``lin_<x>`` -> a
    linear schedule from ``x`` to 0, a number -> a constant schedule (``rl_zoo3``'s
    ``ExperimentManager._preprocess_schedules``, in a few lines: the zoo's own would pickle its
    ``SimpleLinearSchedule`` into the saved model, which then needs rl_zoo3 to load). Values of other types are
    left for ``MADDPG`` to refuse.

    :raises ConfigError: for a ``lin_`` string whose rest is not a number.
    """
    from stable_baselines3.common.utils import ConstantSchedule, LinearSchedule

    result = dict(hyperparams)
    for key in ("learning_rate", "critic_learning_rate"):
        value = hyperparams.get(key)
        if isinstance(value, str) and value.startswith("lin_"):
            if not (_is_float(value[4:]) and float(value[4:]) > 0):
                raise ConfigError(f"{key} {value!r}: 'lin_<number>' needs a number > 0 after 'lin_'")
            result[key] = LinearSchedule(float(value[4:]), 0.0, 1.0)
        elif _is_number(value) and value > 0:
            result[key] = ConstantSchedule(float(value))
    return result


def _is_float(text: str) -> bool:
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False


def check_algorithm_arguments(entry: Mapping[str, Any], where: str, sizes: tuple[int, int] | None = None) -> None:
    """Run ``MADDPG``'s and its policy's own argument checks on an entry, building nothing big: no env, no
    replay buffer; the policy's networks once, on the scenario's spaces.

    :param entry: the entry.
    :param where: the entry, for the message.
    :param sizes: ``(n_agents, obs_dim)`` of the scenario (one actuator per agent); ``None`` for an env this
        module does not know: placeholder spaces (2 agents with 1-D observations and actions).
    :raises ConfigError: ``where`` followed by the constructor's message (which names the key and the value).
    """
    n_agents, obs_dim = (2, 1) if sizes is None else sizes
    try:
        algorithm_entry = {key: value for key, value in entry.items() if key not in ZOO_ONLY_KEYS}
        policy, kwargs = build_model_kwargs(algorithm_entry, n_actions=2)
        model = MADDPG(policy, None, **kwargs, _init_setup_model=False)  # type: ignore[arg-type]
    except (ValueError, TypeError, AttributeError, ImportError) as exc:
        message = str(exc)
        raise ConfigError(message if message.startswith(where) else f"{where}: {message}") from exc
    try:  # the policy's own checks; a message from deep inside (e.g. torch) still names the key it came from
        threads = th.get_num_threads()  # a policy sets torch's threads from its kwargs; the caller's stay
        try:
            model.policy_class(  # type: ignore[call-arg]
                spaces.Box(-1.0, 1.0, (n_agents, obs_dim), np.float32),
                spaces.Box(-1.0, 1.0, (n_agents,), np.float32),
                ConstantSchedule(1e-4),
                **model.policy_kwargs,
            )
        finally:
            th.set_num_threads(threads)
    except (ValueError, TypeError, AttributeError, ImportError, RuntimeError) as exc:
        message = str(exc)
        if "policy_kwargs" not in message:
            given = entry.get("policy_kwargs")
            parsed = eval_expression(given, where) if isinstance(given, str) else given
            message = f"policy_kwargs {parsed!r}: {message}"
        raise ConfigError(message if message.startswith(where) else f"{where}: {message}") from exc


def build_model_kwargs(hyperparams: Mapping[str, Any], n_actions: int) -> tuple[Any, dict[str, Any]]:
    """``(policy, kwargs)`` for ``MADDPG(policy, env, **kwargs)`` from a validated entry, as the zoo builds them.

    :param hyperparams: a validated entry.
    :param n_actions: size of the flat action (for the zoo's noise objects).
    """
    # warmup_policy names become controllers in the training layer, which knows the scenario
    kwargs = {k: copy.deepcopy(v) for k, v in hyperparams.items() if k not in (*TRAIN_ZOO_KEYS, "warmup_policy")}
    policy = hyperparams.get("policy", "MlpPolicy")
    if "." in policy:
        module_name, _, class_name = policy.rpartition(".")
        policy = getattr(importlib.import_module(module_name), class_name)
    kwargs = preprocess_schedules(kwargs)
    for key in ("policy_kwargs", "replay_buffer_kwargs", "replay_buffer_class"):
        if isinstance(kwargs.get(key), str):
            if key == "replay_buffer_class" and "." in kwargs[key] and not kwargs[key].strip().endswith(")"):
                module_name, _, class_name = kwargs[key].rpartition(".")
                kwargs[key] = getattr(importlib.import_module(module_name), class_name)
            else:
                kwargs[key] = eval_expression(kwargs[key], key)
    if isinstance(kwargs.get("train_freq"), list):
        kwargs["train_freq"] = tuple(kwargs["train_freq"])
    noise = build_action_noise(hyperparams, n_actions)
    if noise is not None:
        kwargs["action_noise"] = noise
    return policy, kwargs
