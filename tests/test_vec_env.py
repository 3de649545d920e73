"""The batched SB3 VecEnv front against a DummyVecEnv of single envs, and PettingZoo."""

import numpy as np
import pytest
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

from pursuit_evasion import PursuitEvasionEnv, PursuitEvasionParallelEnv, PursuitEvasionVecEnv


@pytest.mark.parametrize("reward", ["encircle", "standard"])
def test_same_trajectories_as_dummy_vec_env(reward):
    """The batched front and a DummyVecEnv of single envs give the same observations, rewards and resets.

    Both fronts wrap the same simulator core, so this checks the fronts' translation of its arrays (batching,
    seeding, auto-reset, infos), not the physics or the reward: it would still pass with the reward's sign
    flipped in the core. The reward itself is tested in test_rewards.py, the physics in test_dynamics.py."""
    n = 5
    kwargs = {"reward": reward, "max_steps": 40, "condition": 2}
    batched = PursuitEvasionVecEnv(n, **kwargs)
    batched.seed(11)
    dummy = DummyVecEnv([lambda: Monitor(PursuitEvasionEnv(**kwargs)) for _ in range(n)])
    dummy.seed(11)
    np.testing.assert_array_equal(batched.reset(), dummy.reset())
    rng = np.random.default_rng(0)
    n_done = 0
    for _ in range(150):  # several auto-resets (truncation at 40 steps)
        actions = rng.uniform(-1, 1, (n, 3)).astype(np.float32)
        obs_b, rew_b, done_b, info_b = batched.step(actions)
        obs_d, rew_d, done_d, info_d = dummy.step(actions)
        np.testing.assert_array_equal(obs_b, obs_d)
        np.testing.assert_allclose(rew_b, rew_d, rtol=1e-6)
        np.testing.assert_array_equal(done_b, done_d)
        for ib, id_ in zip(info_b, info_d, strict=True):
            np.testing.assert_allclose(ib["agent_rewards"], id_["agent_rewards"], rtol=1e-6)
            assert ib["is_success"] == id_["is_success"]
            if "terminal_observation" in id_:
                n_done += 1
                np.testing.assert_array_equal(ib["terminal_observation"], id_["terminal_observation"])
                assert ib["TimeLimit.truncated"] == id_["TimeLimit.truncated"]
                assert ib["episode"]["l"] == id_["episode"]["l"]
                assert ib["episode"]["r"] == pytest.approx(id_["episode"]["r"], rel=1e-5)
    assert n_done >= n * 3


def test_terminal_info_is_not_overwritten_by_reset():
    env = PursuitEvasionVecEnv(2, seed=0, evader="static", max_steps=100)
    start = {"pursuers": [[10, 0, np.pi], [-40, 0, 0], [0, 40, 0]], "evader": [0, 0, 0]}
    env.set_options(start)
    env.reset()
    for _ in range(3):
        _, _, dones, infos = env.step(np.zeros((2, 3)))
    assert dones.all()
    for info in infos:
        assert info["is_success"] and not info["TimeLimit.truncated"]
        # The terminal poses (pursuer 0 moved 3 m toward the evader), not the next episode's random start.
        assert info["pursuer_poses"][0, 0] == pytest.approx(7.0)
        assert info["episode"]["l"] == 3


def test_vec_env_checks_actions_and_attributes():
    env = PursuitEvasionVecEnv(3, seed=0)
    env.reset()
    with pytest.raises(ValueError, match="actions must have shape"):
        env.step(np.zeros((3, 2)))
    assert env.get_attr("render_mode") == [None] * 3
    with pytest.raises(AttributeError, match="no attribute 'foo'"):
        env.get_attr("foo")
    assert env.env_is_wrapped(Monitor) == [False] * 3


def test_parallel_env_api_and_state():
    """PettingZoo's API test, and the parallel front against the Gymnasium front on the same core (a front
    parity check: like the VecEnv one above it cannot see a wrong reward or physics in the shared core)."""
    from pettingzoo.test import parallel_api_test

    # the API test checks that reset takes options with a dummy one (pettingzoo/test/parallel_test.py:
    # ``reset(seed=0, options={"options": 1})``), which the env must name as ignored, and does
    with pytest.warns(UserWarning, match=r"ignoring unknown reset options \['options'\]"):
        parallel_api_test(PursuitEvasionParallelEnv(max_steps=60), num_cycles=100)
    env = PursuitEvasionParallelEnv()
    obs, _ = env.reset(seed=4)
    assert set(obs) == {"pursuer_0", "pursuer_1", "pursuer_2"}
    assert env.state().shape == env.state_space.shape == (12,)
    single = PursuitEvasionEnv()
    single_obs, _ = single.reset(seed=4)
    np.testing.assert_array_equal(np.stack([obs[a] for a in env.possible_agents]), single_obs)
    actions = {a: np.array([0.3], dtype=np.float32) for a in env.agents}
    _, rewards, *_ = env.step(actions)
    _, _, _, _, info = single.step(np.full(3, 0.3, dtype=np.float32))
    np.testing.assert_allclose([rewards[a] for a in env.possible_agents], info["agent_rewards"], rtol=1e-6)
