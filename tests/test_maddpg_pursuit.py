"""MADDPG on the pursuit-evasion simulator: gym.make env, the batched VecEnv, EvalCallback, and learning."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.callbacks import EvalCallback
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.vec_env import VecNormalize

from sb3_maddpg import MADDPG

pursuit_evasion = pytest.importorskip("pursuit_evasion")

TINY = {"net_arch": {"pi": [16], "qf": [32, 16]}}
ENV_KWARGS = {"condition": 1, "reward": "encircle", "evader_training_scale": 0.5}


def vec_env(n_envs: int, seed: int = 0, **overrides: Any) -> pursuit_evasion.PursuitEvasionVecEnv:
    return pursuit_evasion.PursuitEvasionVecEnv(n_envs, seed=seed, **{**ENV_KWARGS, **overrides})


def test_gym_make_env_trains_and_deploys_per_robot() -> None:
    env = gym.make("PursuitEvasion-v0", **ENV_KWARGS)
    assert env.observation_space.shape == (3, 11) and env.action_space.shape == (3,)
    model = MADDPG("MlpPolicy", env, buffer_size=1000, learning_starts=40, batch_size=32, seed=0, policy_kwargs=TINY)
    model.learn(100)
    obs, _ = env.reset(seed=5)
    joint, _ = model.predict(obs)
    per_robot = np.concatenate([model.policy.agent_action(i, obs[i]) for i in range(3)])
    np.testing.assert_allclose(per_robot, joint, rtol=1e-6)


def test_batched_vec_env_stores_every_arenas_agent_rewards() -> None:
    venv = vec_env(4, max_steps=30)
    model = MADDPG("MlpPolicy", venv, buffer_size=4000, learning_starts=40, batch_size=32, seed=0, policy_kwargs=TINY)
    model.learn(200)
    buffer = model.replay_buffer
    assert model.num_timesteps == 200 and buffer.rewards.shape[1:] == (4, 3)
    # episodes of 30 steps: the timeouts were recorded, and bootstrap
    assert buffer.timeouts[: buffer.pos].sum() >= 4
    assert np.isfinite(buffer.rewards[: buffer.pos]).all() and buffer.rewards[: buffer.pos].std() > 0
    assert len(model.ep_info_buffer) >= 4


def test_eval_callback_reports_capture_rate(tmp_path: Path) -> None:
    model = MADDPG(
        "MlpPolicy",
        vec_env(2, max_steps=40),
        buffer_size=2000,
        learning_starts=40,
        batch_size=32,
        seed=0,
        policy_kwargs=TINY,
    )
    callback = EvalCallback(vec_env(2, seed=10, max_steps=40), eval_freq=60, n_eval_episodes=4, log_path=str(tmp_path))
    model.learn(120, callback=callback)
    evaluations = np.load(tmp_path / "evaluations.npz")
    assert evaluations["successes"].shape[1] == 4  # one success flag (capture) per episode


def test_vecnormalize_observations_on_the_simulator() -> None:
    venv = VecNormalize(vec_env(2, max_steps=40), norm_reward=False)
    model = MADDPG("MlpPolicy", venv, buffer_size=2000, learning_starts=40, batch_size=32, seed=0, policy_kwargs=TINY)
    model.learn(120)
    assert venv.obs_rms.count >= 120


def capture_rate(model: MADDPG, n_episodes: int, max_steps: int, scale: float, reward: str, seed: int = 123) -> float:
    env = vec_env(50, seed=seed, max_steps=max_steps, evader_training_scale=scale, reward=reward)
    captured: list[bool] = []

    def record(local_vars: dict, _globals: dict) -> None:
        if local_vars["done"]:
            captured.append(bool(local_vars["info"]["is_success"]))

    evaluate_policy(model, env, n_eval_episodes=n_episodes, callback=record, warn=False)
    return float(np.mean(captured[:n_episodes]))


@pytest.mark.slow
def test_short_training_beats_the_untrained_capture_rate(tmp_path: Path) -> None:
    """Condition 1, training curriculum (evader turn rate x0.5), 500-step episodes, ~3 CPU minutes.

    Uses the standard (distance) reward: the encircling reward needs far longer runs (the paper's Fig. 1
    converges at ~2M steps). The untrained policy captures in about 2-5% of the episodes. Training runs 48k
    env steps (8 arenas, 1 update per 4 env steps) with an ``EvalCallback`` (100 noise-free episodes every 8k
    steps, training curriculum); the best evaluation (the model ``EvalCallback`` keeps as best) must capture
    at least 40 percentage points more often than the untrained policy, and the last one at least 15 more
    (DDPG-style learners are not monotonic over such short runs: measured 0.41 to 0.93 between 16k and 40k).
    """
    max_steps = 500
    model = MADDPG(
        "MlpPolicy",
        vec_env(8, max_steps=max_steps, reward="standard"),
        learning_rate=1e-3,
        critic_learning_rate=1e-3,
        tau=0.005,
        target_update_interval=1,
        gradient_steps=2,
        learning_starts=2000,
        buffer_size=200_000,
        seed=0,
    )
    untrained = capture_rate(model, 200, max_steps, scale=0.5, reward="standard")
    eval_env = vec_env(50, seed=321, max_steps=max_steps, reward="standard")
    callback = EvalCallback(eval_env, eval_freq=8000 // 8, n_eval_episodes=100, log_path=str(tmp_path), warn=False)
    model.learn(48_000, callback=callback)
    rates = np.load(tmp_path / "evaluations.npz")["successes"].mean(axis=1)
    assert len(rates) == 6
    assert rates.max() >= untrained + 0.40, f"capture rate {untrained:.2f} untrained -> {rates} during training"
    assert rates[-1] >= untrained + 0.15, f"capture rate {untrained:.2f} untrained -> {rates} during training"


def test_time_to_capture_is_logged_in_seconds_from_the_envs_episode_seconds() -> None:
    venv = vec_env(2, max_steps=5)
    venv.reset()
    for _ in range(5):
        _, _, dones, infos = venv.step(np.zeros((2, 3), dtype=np.float32))
    assert dones.all() and [info["episode_seconds"] for info in infos] == [pytest.approx(0.5)] * 2
    env = gym.make("PursuitEvasion-v0", max_steps=3, **ENV_KWARGS)
    env.reset(seed=0)
    infos = [env.step(np.zeros(3, dtype=np.float32))[-1] for _ in range(3)]
    assert "episode_seconds" not in infos[0] and infos[-1]["episode_seconds"] == pytest.approx(0.3)

    model = MADDPG("MlpPolicy", vec_env(2), buffer_size=100, seed=0, policy_kwargs=TINY)
    model._setup_learn(10)
    captured = {"is_success": True, "episode": {"r": 0.0, "l": 12, "t": 0.0}, "episode_seconds": 1.2}
    escaped = {"is_success": False, "episode": {"r": 0.0, "l": 50, "t": 0.0}, "episode_seconds": 5.0}
    model._update_info_buffer([captured, escaped], np.array([True, True]))
    recorded: dict[str, float] = {}
    model.logger.record = lambda key, value, exclude=None: recorded.__setitem__(key, value)  # type: ignore[method-assign]
    model.logger.dump = lambda step=0: None  # type: ignore[method-assign]
    model.dump_logs()
    assert recorded["rollout/capture_rate"] == 0.5
    assert recorded["rollout/time_to_capture"] == 12 and recorded["rollout/time_to_capture_s"] == pytest.approx(1.2)
