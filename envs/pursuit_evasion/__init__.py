"""Batched numpy pursuit-evasion simulator (paper sections 3.3-3.6); imports neither torch nor SB3.

``import pursuit_evasion`` registers the Gymnasium id ``PursuitEvasion-v0``.
"""

from gymnasium.envs.registration import register, registry

from pursuit_evasion.config import CONDITIONS, REWARD_KINDS, ArenaConfig, make_config
from pursuit_evasion.core import PursuitEvasionSimulator
from pursuit_evasion.env import PursuitEvasionEnv
from pursuit_evasion.evaders import EVADERS, EvaderContext, make_evader
from pursuit_evasion.scripted import SCRIPTED_POLICIES, make_scripted_policy

__all__ = [
    "CONDITIONS",
    "EVADERS",
    "REWARD_KINDS",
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
]

if "PursuitEvasion-v0" not in registry:
    register(id="PursuitEvasion-v0", entry_point="pursuit_evasion.env:PursuitEvasionEnv")


def __getattr__(name: str):  # the PettingZoo and SB3 fronts import their libraries only when asked for
    if name == "PursuitEvasionParallelEnv":
        from pursuit_evasion.parallel_env import PursuitEvasionParallelEnv

        return PursuitEvasionParallelEnv
    if name == "PursuitEvasionVecEnv":
        from pursuit_evasion.vec_env import PursuitEvasionVecEnv

        return PursuitEvasionVecEnv
    raise AttributeError(f"module 'pursuit_evasion' has no attribute {name!r}")
