"""``MultiAgentReplayBuffer(sample_without_replacement=True)``: every batch holds distinct transitions, drawn
uniformly over the stored (step, env) pairs from SB3's seeded generator (issue 11's AgileRL candidate)."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium import spaces

from sb3_maddpg import MADDPG, MultiAgentReplayBuffer
from sb3_maddpg.common.buffers import distinct_indices
from sb3_maddpg.common.envs import MultiAgentNavigationEnv

N_AGENTS, N_ENVS = 2, 3


def _buffer(steps: int, **kwargs) -> MultiAgentReplayBuffer:
    """A buffer whose transition (step t, env e) has reward t * N_ENVS + e for agent 0 (its flat index)."""
    obs_space = spaces.Box(-1, 1, (N_AGENTS, 4), np.float32)
    act_space = spaces.Box(-1, 1, (N_AGENTS,), np.float32)
    buffer = MultiAgentReplayBuffer(100, obs_space, act_space, device="cpu", n_envs=N_ENVS, **kwargs)
    for t in range(steps):
        infos = [{"agent_rewards": np.full(N_AGENTS, t * N_ENVS + e)} for e in range(N_ENVS)]
        zeros = np.zeros((N_ENVS, N_AGENTS, 4), np.float32)
        buffer.add(zeros, zeros, np.zeros((N_ENVS, N_AGENTS)), np.zeros(N_ENVS), np.zeros(N_ENVS), infos)
    return buffer


def test_distinct_indices_are_distinct_in_range_and_uniform():
    np.random.seed(0)  # noqa: NPY002 (SB3's generator)
    for n, size in ((10, 10), (40, 39), (1000, 256)):
        drawn = distinct_indices(n, size)
        assert drawn.shape == (size,) and np.unique(drawn).size == size and drawn.min() >= 0 and drawn.max() < n
    assert distinct_indices(3, 8).shape == (8,)  # fewer than a batch stored: with replacement
    counts = np.bincount(np.concatenate([distinct_indices(12, 6) for _ in range(6000)]), minlength=12)
    assert counts.sum() == 36000 and np.all(np.abs(counts - 3000) < 5 * np.sqrt(3000))  # each index p = 1/2


def test_batches_hold_distinct_transitions_over_every_env_and_only_stored_ones():
    np.random.seed(1)  # noqa: NPY002
    buffer = _buffer(20, sample_without_replacement=True)  # 60 transitions
    seen = set()
    for _ in range(50):
        flat = buffer.sample(60).rewards[:, 0].numpy().astype(int)
        assert sorted(flat) == list(range(60))  # a batch of all stored transitions is each of them once
        small = buffer.sample(16).rewards[:, 0].numpy().astype(int)
        assert np.unique(small).size == 16 and small.max() < 60
        seen.update(small.tolist())
    assert seen == set(range(60))
    with_replacement = _buffer(20)  # SB3's draw: 60 from 60 repeats some
    assert np.unique(with_replacement.sample(60).rewards[:, 0].numpy()).size < 60


def test_the_option_is_checked_and_reaches_the_buffer_through_maddpg():
    with pytest.raises(ValueError, match="sample_without_replacement must be a bool, got 'yes'"):
        _buffer(1, sample_without_replacement="yes")
    with pytest.raises(ValueError, match="cannot be used with optimize_memory_usage"):
        _buffer(1, sample_without_replacement=True, optimize_memory_usage=True, handle_timeout_termination=False)
    model = MADDPG(
        "MlpPolicy",
        MultiAgentNavigationEnv(),
        buffer_size=500,
        learning_starts=40,
        batch_size=32,
        seed=0,
        policy_kwargs={"net_arch": {"pi": [8], "qf": [8, 8]}},
        replay_buffer_kwargs={"sample_without_replacement": True},
    )
    model.learn(80)
    assert model.replay_buffer.sample_without_replacement is True


def test_a_buffer_pickled_before_the_option_existed_still_samples():
    """A checkpoint's replay buffer from an older version has no ``sample_without_replacement`` attribute: it
    resumes with SB3's draw (a resume failed with AttributeError before the class default)."""
    import pickle

    buffer = _buffer(5)
    del buffer.__dict__["sample_without_replacement"]
    restored = pickle.loads(pickle.dumps(buffer))
    assert "sample_without_replacement" not in restored.__dict__
    assert restored.sample(4).rewards.shape == (4, N_AGENTS)
