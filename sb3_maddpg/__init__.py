"""Stable-Baselines3 plugin: MADDPG for multi-agent continuous control."""
