"""Gymnasium ids of the paper's six training scenarios (encircling and standard solution, conditions 1-3).

``PursuitEvasion-v0`` takes the scenario as keyword arguments. The zoo
looks hyper-parameters up by env id and builds its evaluation env from the id alone (``env_kwargs`` of the
YAML go to the training env only), so each scenario gets its own id whose registered kwargs fix condition and
reward: ``PursuitEvasion-Encircle-C1-v0`` ... ``PursuitEvasion-Standard-C3-v0``. The YAML's ``env_kwargs`` then
carry only the training curriculum (``evader_training_scale: 0.5``), and the zoo's evaluation episodes run
against the full-strength evader, as the paper's testing episodes do.

``import pursuit_evasion`` registers ``PursuitEvasion-v0`` and the six scenario ids (idempotent).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
from gymnasium.envs.registration import register, registry

from pursuit_evasion.config import CONDITIONS, REWARD_KINDS

__all__ = [
    "BASE_ENV_ID",
    "ENTRY_POINT",
    "SCENARIO_ENV_IDS",
    "is_pursuit_evasion_id",
    "register_scenario_ids",
    "registered_kwargs",
    "scenario_env_id",
]

BASE_ENV_ID = "PursuitEvasion-v0"
ENTRY_POINT = "pursuit_evasion.env:PursuitEvasionEnv"


def scenario_env_id(reward: str, condition: int) -> str:
    """The id of a scenario, e.g. ``scenario_env_id("encircle", 3) == "PursuitEvasion-Encircle-C3-v0"``."""
    if reward not in REWARD_KINDS:
        raise ValueError(f"unknown reward {reward!r}; expected one of {list(REWARD_KINDS)}")
    if condition not in CONDITIONS:
        raise ValueError(f"unknown condition {condition!r}; expected one of {sorted(CONDITIONS)}")
    return f"PursuitEvasion-{reward.capitalize()}-C{condition}-v0"


#: id -> the keyword arguments registered with it.
SCENARIO_ENV_IDS: dict[str, dict[str, Any]] = {
    scenario_env_id(reward, condition): {"condition": condition, "reward": reward}
    for reward in REWARD_KINDS
    for condition in sorted(CONDITIONS)
}


def register_scenario_ids() -> None:
    """Register ``PursuitEvasion-v0`` and the six scenario ids (no-op for ids already registered)."""
    if BASE_ENV_ID not in registry:
        register(id=BASE_ENV_ID, entry_point=ENTRY_POINT)
    for env_id, kwargs in SCENARIO_ENV_IDS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=ENTRY_POINT, kwargs=dict(kwargs))


def _strip_module(env_id: str) -> str:
    return env_id.split(":", 1)[1] if ":" in env_id else env_id


def is_pursuit_evasion_id(env_id: str) -> bool:
    """Whether ``env_id`` (optionally ``module:Id``) is registered with the pursuit-evasion env's entry point."""
    spec = registry.get(_strip_module(env_id))
    return spec is not None and spec.entry_point == ENTRY_POINT


def registered_kwargs(env_id: str) -> dict[str, Any]:
    """The keyword arguments registered with a pursuit-evasion id (e.g. ``{"condition": 2, "reward": ...}``)."""
    if not is_pursuit_evasion_id(env_id):
        known = [env_id for env_id, spec in registry.items() if spec.entry_point == ENTRY_POINT]
        raise ValueError(f"{env_id!r} is not a pursuit-evasion environment id; expected one of {sorted(known)}")
    return dict(gym.spec(_strip_module(env_id)).kwargs)
