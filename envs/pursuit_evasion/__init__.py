"""Batched numpy pursuit-evasion simulator (paper sections 3.3-3.6); imports neither torch nor SB3.

``import pursuit_evasion`` registers the Gymnasium id ``PursuitEvasion-v0`` and one id per paper scenario,
``PursuitEvasion-{Encircle,Standard}-C{1,2,3}-v0`` (condition and reward fixed).
"""

from pursuit_evasion.config import CONDITIONS, REWARD_KINDS, ArenaConfig, make_config
from pursuit_evasion.core import PursuitEvasionSimulator
from pursuit_evasion.env import PursuitEvasionEnv
from pursuit_evasion.evaders import EVADERS, EvaderContext, make_evader
from pursuit_evasion.registration import SCENARIO_ENV_IDS, register_scenario_ids, scenario_env_id
from pursuit_evasion.scripted import SCRIPTED_POLICIES, make_scripted_policy

__all__ = [
    "CONDITIONS",
    "EVADERS",
    "REWARD_KINDS",
    "SCENARIO_ENV_IDS",
    "SCRIPTED_POLICIES",
    "ArenaConfig",
    "EvaderContext",
    "PursuitEvasionEnv",
    "PursuitEvasionParallelEnv",
    "PursuitEvasionSimulator",
    "PursuitEvasionVecEnv",
    "make_config",
    "make_evader",
    "make_scripted_policy",
    "scenario_env_id",
]

register_scenario_ids()


def __getattr__(name: str):  # the PettingZoo and SB3 fronts import their libraries only when asked for
    if name == "PursuitEvasionParallelEnv":
        from pursuit_evasion.parallel_env import PursuitEvasionParallelEnv

        return PursuitEvasionParallelEnv
    if name == "PursuitEvasionVecEnv":
        from pursuit_evasion.vec_env import PursuitEvasionVecEnv

        return PursuitEvasionVecEnv
    raise AttributeError(f"module 'pursuit_evasion' has no attribute {name!r}")
