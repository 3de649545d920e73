"""Stable-Baselines3 plugin: MADDPG for multi-agent continuous control."""

from sb3_maddpg.common.buffers import MultiAgentReplayBuffer
from sb3_maddpg.maddpg import MADDPG, MADDPGPolicy, MlpPolicy, load_policy

__version__ = "0.1.0"

__all__ = ["MADDPG", "MADDPGPolicy", "MlpPolicy", "MultiAgentReplayBuffer", "__version__", "load_policy"]
