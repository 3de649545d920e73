"""``action_noise="pink"``: independent seeded processes per env, restarted per env, of the OU process's size but
correlated over seconds; inside MADDPG a seeded run repeats itself and a saved model keeps its noise. A saved OU
noise, like a pink one, gets one process per env of the env it is loaded into."""

from __future__ import annotations

import numpy as np
import pytest
from stable_baselines3.common.noise import VectorizedActionNoise

from pursuit_evasion import PursuitEvasionVecEnv
from sb3_maddpg import MADDPG
from sb3_maddpg.common.noise import PAPER_OU_STATIONARY_STD, paper_ou_noise, pink_noise


def _draw(noise, steps):
    return np.array([noise() for _ in range(steps)])


def _autocorrelation(x, lag):
    x = x - x.mean(axis=0)
    return float(np.mean(x[lag:] * x[:-lag]) / np.mean(x * x))


def test_the_envs_get_independent_processes_that_a_seed_repeats():
    noise = pink_noise(action_dim=3, n_envs=4, seed=7)
    assert isinstance(noise, VectorizedActionNoise)
    draws = _draw(noise, 50)  # [steps, envs, action_dim]
    assert draws.shape == (50, 4, 3)
    assert not np.allclose(draws[:, 0], draws[:, 1])  # not deep copies of one generator
    np.testing.assert_array_equal(draws, _draw(pink_noise(action_dim=3, n_envs=4, seed=7), 50))
    assert not np.allclose(draws, _draw(pink_noise(action_dim=3, n_envs=4, seed=8), 50))


def test_it_has_the_ou_processs_size_but_holds_its_deviations_for_seconds():
    # SB3's OU process draws from numpy's global generator
    rng_state = np.random.get_state()  # noqa: NPY002
    np.random.seed(0)  # noqa: NPY002
    ou_draws = _draw(paper_ou_noise(3), 20_000)
    np.random.set_state(rng_state)  # noqa: NPY002
    pink = pink_noise(action_dim=3, n_envs=1, seed=0)
    pink_draws = _draw(pink, 20_000)
    assert pytest.approx(0.3797, abs=1e-4) == PAPER_OU_STATIONARY_STD
    assert ou_draws.std() == pytest.approx(PAPER_OU_STATIONARY_STD, rel=0.05)
    assert pink_draws.std() == pytest.approx(PAPER_OU_STATIONARY_STD, rel=0.05)
    # 30 steps = 3 s: the OU process has forgotten (0.85^30 = 0.008), pink noise has not
    assert abs(_autocorrelation(ou_draws, 30)) < 0.05
    assert _autocorrelation(pink_draws, 30) > 0.15


def test_a_reset_restarts_only_that_envs_sequence():
    noise = pink_noise(action_dim=2, n_envs=2, seed=1)
    fresh = pink_noise(action_dim=2, n_envs=2, seed=1)
    _draw(noise, 10)
    noise.reset([0])
    after = noise()
    continued = _draw(fresh, 11)[-1]
    # env 1 continues its sequence (its next draw is the fresh process's 11th); env 0 starts a new one
    np.testing.assert_array_equal(after[1], continued[1])
    assert not np.allclose(after[0], continued[0])


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"action_dim": 0}, r"action_dim must be an int >= 1, got 0"),
        ({"n_envs": 2.0}, r"n_envs must be an int >= 1, got 2.0"),
        ({"seq_len": 1}, r"seq_len must be an int >= 2, got 1"),
        ({"sigma": float("nan")}, r"pink noise sigma must be a finite number >= 0, got nan"),
        ({"seed": -1}, r"pink noise seed must be None or an int >= 0, got -1"),
    ],
)
def test_bad_values_are_named(kwargs, message):
    with pytest.raises(ValueError, match=message):
        pink_noise(**{"action_dim": 3, "n_envs": 2, "seed": 0, **kwargs})


def _model(seed):
    env = PursuitEvasionVecEnv(n_envs=2, seed=seed, condition=1, reward="standard", observation="standard")
    return MADDPG("MlpPolicy", env, action_noise="pink", learning_starts=50, batch_size=32, buffer_size=1000, seed=seed)


def test_maddpg_builds_it_from_its_name_and_a_seeded_run_repeats_itself(tmp_path):
    model = _model(seed=3)
    assert isinstance(model.action_noise, VectorizedActionNoise) and len(model.action_noise.noises) == 2
    model.learn(200)
    again = _model(seed=3)
    again.learn(200)
    np.testing.assert_array_equal(model.replay_buffer.actions[:200], again.replay_buffer.actions[:200])
    other = _model(seed=4)
    other.learn(200)
    assert not np.allclose(model.replay_buffer.actions[:200], other.replay_buffer.actions[:200])
    model.save(tmp_path / "m.zip")
    loaded = MADDPG.load(tmp_path / "m.zip")
    np.testing.assert_array_equal(loaded.action_noise(), model.action_noise())


def test_a_model_loaded_into_more_envs_gets_one_independent_process_per_env(tmp_path):
    env = PursuitEvasionVecEnv(n_envs=1, seed=0, condition=1, reward="standard", observation="standard")
    model = MADDPG("MlpPolicy", env, action_noise="pink", learning_starts=10, batch_size=16, buffer_size=500, seed=0)
    model.save(tmp_path / "m.zip")
    wider = PursuitEvasionVecEnv(n_envs=3, seed=0, condition=1, reward="standard", observation="standard")
    loaded = MADDPG.load(tmp_path / "m.zip", env=wider)
    loaded.learn(30)
    assert len(loaded.action_noise.noises) == 3
    draws = _draw(loaded.action_noise, 20)
    assert not np.allclose(draws[:, 0], draws[:, 1]) and not np.allclose(draws[:, 1], draws[:, 2])


def test_a_new_seed_draws_the_next_sequences_from_new_generators():
    model = _model(seed=3)
    before = [process.gen.rng.bit_generator.state for process in model.action_noise.noises]
    model.set_random_seed(11)
    after = [process.gen.rng.bit_generator.state for process in model.action_noise.noises]
    assert before != after
    model.action_noise.reset()
    again = _model(seed=3)
    again.set_random_seed(11)
    again.action_noise.reset()
    np.testing.assert_array_equal(_draw(model.action_noise, 5), _draw(again.action_noise, 5))


def test_every_episode_of_an_env_gets_a_new_sequence():
    model = _model(seed=3)
    noise = model.action_noise
    episodes = []
    for _ in range(4):
        episodes.append(_draw(noise, 5))
        noise.reset()
    # no episode repeats another: the seeding in _setup_model does not restart the generators under way
    assert all(not np.allclose(episodes[i], episodes[j]) for i in range(4) for j in range(i))


@pytest.mark.parametrize("saved_envs, loaded_envs", [(4, 2), (2, 1), (1, 3)])
def test_an_ou_noise_loaded_into_another_env_count_gets_one_process_per_env(tmp_path, saved_envs, loaded_envs):
    # SB3 keeps a saved VectorizedActionNoise's count: 4 processes for 2 envs would not broadcast, 2 for 1 env would
    # give a [2, act] noise to a [1, act] action
    env = PursuitEvasionVecEnv(n_envs=saved_envs, seed=0, condition=1, reward="standard", observation="standard")
    model = MADDPG("MlpPolicy", env, action_noise="ou", learning_starts=10, batch_size=16, buffer_size=500, seed=0)
    model.learn(20)
    model.save(tmp_path / "m.zip")
    other = PursuitEvasionVecEnv(n_envs=loaded_envs, seed=0, condition=1, reward="standard", observation="standard")
    loaded = MADDPG.load(tmp_path / "m.zip", env=other)
    loaded.learn(30)  # (4, 2) and (2, 1) failed here: the noise did not broadcast onto the actions
    if loaded_envs == 1:
        assert not isinstance(loaded.action_noise, VectorizedActionNoise)
    else:  # (1, 3): SB3 wraps a single saved process itself
        assert len(loaded.action_noise.noises) == loaded_envs
