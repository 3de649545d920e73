"""Batched numpy pursuit-evasion simulator (paper sections 3.3-3.6); imports neither torch nor SB3."""

from pursuit_evasion.config import CONDITIONS, REWARD_KINDS, ArenaConfig

__all__ = ["CONDITIONS", "REWARD_KINDS", "ArenaConfig"]
