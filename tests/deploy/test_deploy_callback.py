"""DeployCallback inside a real (short) MADDPG learn, on the simulated fleet."""

from __future__ import annotations

import csv

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.callbacks import EvalCallback
from stable_baselines3.common.logger import configure
from stable_baselines3.common.monitor import Monitor

import pursuit_evasion  # noqa: F401 (registers PursuitEvasion-v0)
from sb3_maddpg import MADDPG
from sb3_maddpg.deploy.callback import DeployCallback
from sb3_maddpg.deploy.fleet_config import default_fleet_config
from sb3_maddpg.deploy.runner import EpisodeResult

SMALL = dict(net_arch=dict(pi=[16, 16], qf=[16, 16]))


def small_model(tmp_path=None, **env_kwargs) -> MADDPG:
    env = gym.make("PursuitEvasion-v0", max_steps=50, **env_kwargs)
    model = MADDPG("MlpPolicy", env, buffer_size=1000, learning_starts=40, batch_size=16, seed=0, policy_kwargs=SMALL)
    if tmp_path is not None:
        model.set_logger(configure(str(tmp_path), ["csv"]))
    return model


def test_logs_deploy_figures_every_eval_freq(tmp_path):
    model = small_model(tmp_path)
    callback = DeployCallback(eval_freq=60, max_steps=30, seed=5)
    model.learn(130, callback=callback)
    assert [steps for steps, _ in callback.history] == [60, 120]
    results = callback.history[0][1]
    assert len(results) == 1 and isinstance(results[0], EpisodeResult)
    assert results[0].status in ("captured", "timeout") and results[0].steps > 0
    with open(tmp_path / "progress.csv") as f:
        rows = list(csv.DictReader(f))
    deploy_rows = [r for r in rows if r.get("deploy/capture") not in (None, "")]
    assert len(deploy_rows) == 2
    assert {float(r["deploy/capture"]) for r in deploy_rows} <= {0.0, 1.0}
    assert all(float(r["deploy/safety_stops"]) == 0 for r in deploy_rows)
    # the observation was inferred from the model and the episode runs the model's current actors
    log = callback.run_deploy()[0].log
    assert str(log["deploy_observation_kind"]) == "paper"
    obs = log["deploy_observations"][0]
    expected = [model.policy.agent_action(i, obs[i])[0] for i in range(3)]
    np.testing.assert_allclose(log["deploy_actions"][0], expected, rtol=1e-6)


def test_runs_on_every_new_best_of_eval_callback():
    model = small_model()
    deploy = DeployCallback(max_steps=20, n_episodes=2, eval_freq=10_000)
    eval_env = Monitor(gym.make("PursuitEvasion-v0", max_steps=20))
    evaluation = EvalCallback(eval_env, callback_on_new_best=deploy, eval_freq=50, n_eval_episodes=1, verbose=0)
    model.learn(100, callback=evaluation)
    assert deploy.parent is evaluation
    assert 1 <= len(deploy.history) <= 2  # the first evaluation is always a new best
    assert all(len(results) == 2 for _, results in deploy.history)


def test_time_to_capture_is_recorded_over_captured_episodes(tmp_path):
    model = small_model(tmp_path)
    callback = DeployCallback()
    callback.init_callback(model)

    def result(status, t):
        sim = None if t is None else t / 2
        return EpisodeResult(status, 10, t, sim, saturation_events=2)

    callback._record([result("captured", 30.0), result("timeout", None), result("captured", 50.0)])
    values = dict(model.logger.name_to_value) or {}
    model.logger.dump(0)
    with open(tmp_path / "progress.csv") as f:
        row = next(csv.DictReader(f))
    assert float(row["deploy/capture"]) == pytest.approx(2 / 3)
    assert float(row["deploy/time_to_capture"]) == pytest.approx(40.0)
    assert float(row["deploy/time_to_capture_sim"]) == pytest.approx(20.0)
    assert float(row["deploy/saturation_rate"]) == pytest.approx(6 / (30 * 4))
    assert values == {}  # _record dumps its own figures


def test_fleet_must_match_the_model_and_arguments_are_checked(tmp_path):
    model = small_model(tmp_path)
    callback = DeployCallback(fleet=default_fleet_config(n_pursuers=4), max_steps=5)
    callback.init_callback(model)
    with pytest.raises(ValueError, match="the model controls 3 pursuers, the scenario has 4"):
        callback.run_deploy()
    with pytest.raises(ValueError, match="eval_freq"):
        DeployCallback(eval_freq=0)
    with pytest.raises(ValueError, match="n_episodes"):
        DeployCallback(n_episodes=0)


def test_standard_observation_models_are_detected(tmp_path):
    model = small_model(tmp_path, reward="standard")
    callback = DeployCallback(max_steps=5)
    callback.init_callback(model)
    results = callback.run_deploy()
    assert str(results[0].log["deploy_observation_kind"]) == "standard"
    assert results[0].log["deploy_observations"].shape[-1] == 12


def test_an_observation_override_is_what_the_episode_reads_and_must_fit_the_model(tmp_path):
    """With 3 pursuers "neighbours" has the standard observation's 12 values: the override is what the robots'
    observations are computed with (not the kind inferred from the size); one of another size is refused."""
    model = small_model(tmp_path, reward="standard")
    callback = DeployCallback(max_steps=5, observation="neighbours")
    callback.init_callback(model)
    log = callback.run_deploy()[0].log
    assert str(log["deploy_observation_kind"]) == "neighbours" and log["deploy_observations"].shape[-1] == 12
    wrong = DeployCallback(max_steps=5, observation="paper")
    wrong.init_callback(model)
    with pytest.raises(ValueError, match=r"observation 'paper' has 11 values per pursuer with 3 pursuers; the model "):
        wrong.run_deploy()


@pytest.mark.parametrize(("condition", "speed_value"), [(1, 0.0), (3, 1.0)])
def test_the_robots_neighbours_speed_observation_carries_the_conditions_evader_speed(tmp_path, condition, speed_value):
    """The deploy loop computes "neighbours_speed" from the tracked poses with the simulator's function; the
    evader's speed is the fleet's condition's (the value that tells condition 1 from condition 3)."""
    model = small_model(tmp_path, reward="standard", observation="neighbours_speed")
    callback = DeployCallback(max_steps=5, condition=condition)
    callback.init_callback(model)
    log = callback.run_deploy()[0].log
    assert str(log["deploy_observation_kind"]) == "neighbours_speed"
    observations = log["deploy_observations"]
    assert observations.shape[-1] == 13
    np.testing.assert_allclose(observations[..., 12], speed_value, atol=1e-6)


def test_a_residual_models_robots_turn_with_its_base_policy(tmp_path):
    """A model trained on an env with ``base_policy`` drives the robots with its actions added to the base, as in
    training: with a zero actor the commanded turns are the scripted encircler's, and without the base they are 0.
    A model that observes its base gets the base turn appended to each robot's observation (else it cannot run)."""
    import torch as th

    for base_policy, observe_base in (("encircle", False), ("encircle", True), (None, False)):
        model = small_model(tmp_path, base_policy=base_policy, observe_base=observe_base)
        with th.no_grad():
            for parameter in model.policy.actor.parameters():
                parameter.zero_()
        callback = DeployCallback(max_steps=5, condition=3)
        callback.init_callback(model)
        actions = np.asarray(callback.run_deploy()[0].log["deploy_actions"])
        if base_policy is None:
            assert np.all(actions == 0.0)
        else:
            assert np.any(np.abs(actions) > 0.1)  # the encircler steers from the first tick


def test_a_normalising_models_robots_read_the_training_statistics(tmp_path):
    """A model trained behind ``VecNormalize`` gets its observations normalised with the training env's current
    statistics before its actors see them, as the periodic evaluation does (raw ones would be read as outliers)."""
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    env = VecNormalize(DummyVecEnv([lambda: gym.make("PursuitEvasion-v0", max_steps=50)]), norm_reward=False)
    env.obs_rms.mean = np.full(env.obs_rms.mean.shape, 0.3)
    env.obs_rms.var = np.full(env.obs_rms.var.shape, 0.04)
    model = MADDPG("MlpPolicy", env, buffer_size=1000, learning_starts=40, batch_size=16, seed=0, policy_kwargs=SMALL)
    model.set_logger(configure(str(tmp_path), ["csv"]))
    callback = DeployCallback(max_steps=3, condition=1)
    callback.init_callback(model)
    log = callback.run_deploy()[0].log
    obs = np.asarray(log["deploy_observations"][0])
    normed = np.clip((obs - 0.3) / np.sqrt(0.04 + env.epsilon), -env.clip_obs, env.clip_obs).astype(np.float32)
    expected = [model.policy.agent_action(i, normed[i])[0] for i in range(3)]
    np.testing.assert_allclose(log["deploy_actions"][0], expected, rtol=1e-5)
    raw = [model.policy.agent_action(i, obs[i].astype(np.float32))[0] for i in range(3)]
    assert not np.allclose(raw, expected, rtol=1e-3)  # the statistics change what the actors do
