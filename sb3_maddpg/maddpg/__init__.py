"""MADDPG: the algorithm, its policies, and the policy-only loader used for deployment."""

from sb3_maddpg.maddpg.maddpg import MADDPG
from sb3_maddpg.maddpg.policies import MADDPG_FORMAT_VERSION, MADDPGPolicy, MlpPolicy, load_policy

__all__ = ["MADDPG", "MADDPG_FORMAT_VERSION", "MADDPGPolicy", "MlpPolicy", "load_policy"]
