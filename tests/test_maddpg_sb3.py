"""MADDPG inside the unchanged SB3 machinery: learn/callbacks/logging, predict, save/load, buffers, VecEnvs."""

from __future__ import annotations

import csv
import io
import json
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback
from stable_baselines3.common.env_checker import check_env
from stable_baselines3.common.logger import configure
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv, VecNormalize

from sb3_maddpg import MADDPG, MADDPGPolicy, MultiAgentReplayBuffer, load_policy
from sb3_maddpg.common.envs import CommitmentGameEnv, MultiAgentNavigationEnv

TINY = {"net_arch": {"pi": [16], "qf": [32, 16]}}
DATA = Path(__file__).parent / "data"


def nav_env(**kwargs: Any) -> MultiAgentNavigationEnv:
    return MultiAgentNavigationEnv(**kwargs)


def tiny_model(env: gym.Env | VecEnv, **kwargs: Any) -> MADDPG:
    params = {"buffer_size": 5_000, "learning_starts": 50, "batch_size": 32, "seed": 0, "policy_kwargs": TINY}
    params.update(kwargs)
    return MADDPG("MlpPolicy", env, **params)


def params_equal(a: MADDPG, b: MADDPG) -> bool:
    sa, sb = a.policy.state_dict(), b.policy.state_dict()
    return sa.keys() == sb.keys() and all(th.equal(sa[k], sb[k]) for k in sa)


@pytest.mark.parametrize("make", [CommitmentGameEnv, nav_env])
def test_test_envs_pass_the_checkers(make: Callable[[], gym.Env]) -> None:
    check_env(make())
    gym_check_env(make())


def test_algorithm_does_not_import_the_simulator() -> None:
    import subprocess
    import sys

    code = (
        "import sys, sb3_maddpg, sb3_maddpg.maddpg;"
        "print('pursuit_evasion' in sys.modules, 'sb3_maddpg.deploy' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "False"]


# ---------------------------------------------------------------- bad input -> clear errors


class _OneDimEnv(gym.Env):
    observation_space = spaces.Box(-1, 1, (6,), np.float32)
    action_space = spaces.Box(-1, 1, (3,), np.float32)


class _OddActionsEnv(gym.Env):
    observation_space = spaces.Box(-1, 1, (3, 4), np.float32)
    action_space = spaces.Box(-1, 1, (4,), np.float32)


class _NoAgentRewardsEnv(MultiAgentNavigationEnv):
    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = super().step(action)
        del info["agent_rewards"]
        return obs, reward, terminated, truncated, info


def test_bad_spaces_and_arguments_are_named() -> None:
    with pytest.raises(ValueError, match=r"2-D observation space .* got shape \(6,\)"):
        MADDPG("MlpPolicy", _OneDimEnv())
    with pytest.raises(ValueError, match="action dimension 4 is not a positive multiple of the number of agents 3"):
        MADDPG("MlpPolicy", _OddActionsEnv())
    with pytest.raises(ValueError, match="tau must be a number in"):
        MADDPG("MlpPolicy", nav_env(), tau=1.5)
    with pytest.raises(ValueError, match="target_update_interval must be an int >= 1, got 0"):
        MADDPG("MlpPolicy", nav_env(), target_update_interval=0)
    with pytest.raises(ValueError, match="action_noise must be"):
        MADDPG("MlpPolicy", nav_env(), action_noise="gaussian")
    with pytest.raises(TypeError, match="unexpected keyword argument 'actor_update'"):
        MADDPG("MlpPolicy", nav_env(), actor_update="with_critic")  # removed (see REMOVED_PARAMETERS)
    with pytest.raises(ValueError, match=r"layer_norm must be one of \[False, True, 'actor', 'critic'\], got 'qf'"):
        MADDPG("MlpPolicy", nav_env(), policy_kwargs={"layer_norm": "qf"})
    with pytest.raises(ValueError, match="replay_buffer_class must be MultiAgentReplayBuffer"):
        from stable_baselines3.common.buffers import ReplayBuffer

        MADDPG("MlpPolicy", nav_env(), replay_buffer_class=ReplayBuffer)
    with pytest.raises(ValueError, match="critic_input must be one of"):
        MADDPG("MlpPolicy", nav_env(), policy_kwargs={"critic_input": "central"})
    with pytest.raises(ValueError, match=r"critic_action_layer must be an int in \[0, 2\]"):
        MADDPG("MlpPolicy", nav_env(), policy_kwargs={"critic_action_layer": 3})
    with pytest.raises(ValueError, match="exactly the keys 'pi' and 'qf'"):
        MADDPG("MlpPolicy", nav_env(), policy_kwargs={"net_arch": {"pi": [8]}})


def test_reward_normalising_vecnormalize_is_refused() -> None:
    venv = VecNormalize(DummyVecEnv([nav_env]), norm_reward=True)
    with pytest.raises(ValueError, match=r"VecNormalize\(norm_reward=True\) is not supported"):
        MADDPG("MlpPolicy", venv)
    model = tiny_model(VecNormalize(DummyVecEnv([nav_env]), norm_reward=False))
    original = model.env
    with pytest.raises(ValueError, match=r"VecNormalize\(norm_reward=True\)"):
        model.set_env(VecNormalize(DummyVecEnv([nav_env]), norm_reward=True))
    assert model.env is original


def test_missing_agent_rewards_is_named() -> None:
    model = tiny_model(_NoAgentRewardsEnv())
    with pytest.raises(ValueError, match=r"no 'agent_rewards' entry .* per-agent rewards in info\['agent_rewards'\]"):
        model.learn(5)


# ---------------------------------------------------------------- learn, callbacks, logging


class _CountSteps(BaseCallback):
    """Counts the steps, and each finished episode's outcome and length from the env's dones and infos."""

    def __init__(self) -> None:
        super().__init__()
        self.calls = 0
        self.outcomes: list[bool] = []
        self.lengths: list[int] = []
        self._running = 0

    def _on_step(self) -> bool:
        self.calls += 1
        self._running += 1
        (done,), (info,) = self.locals["dones"], self.locals["infos"]
        if done:
            self.outcomes.append(bool(info["is_success"]))
            self.lengths.append(self._running)
            self._running = 0
        return True


def test_learn_with_callbacks_progress_bar_tensorboard_and_capture_logs(tmp_path: Path) -> None:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    def easy_env() -> Monitor:
        return Monitor(MultiAgentNavigationEnv(n_agents=2, goal_radius=0.9, max_steps=10))

    model = tiny_model(easy_env(), tensorboard_log=str(tmp_path / "tb"), learning_starts=30)
    counter = _CountSteps()
    eval_cb = EvalCallback(
        Monitor(MultiAgentNavigationEnv(n_agents=2, goal_radius=0.9, max_steps=10)),
        eval_freq=100,
        n_eval_episodes=4,
        log_path=str(tmp_path / "eval"),
        best_model_save_path=str(tmp_path / "best"),
    )
    checkpoints = CheckpointCallback(save_freq=100, save_path=str(tmp_path / "ckpt"), save_replay_buffer=True)
    model.learn(
        300, callback=[counter, eval_cb, checkpoints], progress_bar=True, tb_log_name="maddpg_run", log_interval=1
    )

    assert counter.calls == 300
    assert (tmp_path / "best" / "best_model.zip").exists()
    assert sorted(p.name for p in (tmp_path / "ckpt").iterdir())[:2] == [
        "rl_model_100_steps.zip",
        "rl_model_200_steps.zip",
    ]
    assert (tmp_path / "ckpt" / "rl_model_replay_buffer_300_steps.pkl").exists()
    evaluations = np.load(tmp_path / "eval" / "evaluations.npz")
    assert evaluations["successes"].shape == (3, 4)

    run_dirs = list((tmp_path / "tb").iterdir())
    assert [d.name for d in run_dirs] == ["maddpg_run_1"]
    events = EventAccumulator(str(run_dirs[0]))
    events.Reload()
    tags = set(events.Tags()["scalars"])
    for i in range(2):
        assert {f"train/actor_loss_{i}", f"train/critic_loss_{i}", f"train/q_mean_{i}"} <= tags
    assert {
        "rollout/capture_rate",
        "rollout/time_to_capture",
        "eval/success_rate",
        "train/critic_learning_rate",
    } <= tags

    # capture rate = share of captures among the last stats_window_size episodes, time to capture = mean length
    # of the last stats_window_size captures, both counted from what the env said (dones, infos)
    outcomes = counter.outcomes
    assert 0 < np.mean(outcomes) < 1, outcomes  # both kinds of episode ended: the rate tells them apart
    window = model._stats_window_size
    assert events.Scalars("rollout/capture_rate")[-1].value == pytest.approx(np.mean(outcomes[-window:]), abs=1e-6)
    captured = [length for length, ok in zip(counter.lengths, outcomes, strict=True) if ok]
    assert events.Scalars("rollout/time_to_capture")[-1].value == pytest.approx(np.mean(captured[-window:]), abs=1e-6)


def test_predict_is_deterministic_and_vectorised() -> None:
    env = nav_env()
    model = tiny_model(env)
    obs = env.reset(seed=0)[0]
    a1, state = model.predict(obs, deterministic=True)
    a2, _ = model.predict(obs, deterministic=False)  # the actor is deterministic either way
    assert state is None and a1.shape == (6,) and np.array_equal(a1, a2)
    batch, _ = model.predict(np.stack([obs, obs * 0.5]))
    assert batch.shape == (2, 6) and np.allclose(batch[0], a1)


def test_agent_action_runs_one_actor_with_that_agents_bounds() -> None:
    low = np.array([-1.0, -1.0, -3.0, 0.0, 10.0, 20.0], dtype=np.float32)
    high = np.array([1.0, 2.0, 3.0, 0.5, 11.0, 40.0], dtype=np.float32)
    env = nav_env(action_low=low, action_high=high)
    model = tiny_model(env)
    obs = env.reset(seed=1)[0]
    joint, _ = model.predict(obs)
    assert np.all(joint >= low) and np.all(joint <= high)
    policy: MADDPGPolicy = model.policy
    for i in range(3):
        single = policy.agent_action(i, obs[i])
        assert single.shape == (2,)
        np.testing.assert_allclose(single, joint[2 * i : 2 * i + 2], rtol=1e-6)
        batch = policy.agent_action(i, np.stack([obs[i], obs[i]]))
        assert batch.shape == (2, 2)
    # actor i alone: the other agents' observations do not matter
    scrambled = obs.copy()
    scrambled[[0, 2]] = 0.3
    assert np.allclose(model.predict(scrambled)[0][2:4], joint[2:4])
    with pytest.raises(ValueError, match=r"agent_index must be in \[0, 3\), got 3"):
        policy.agent_action(3, obs[0])
    with pytest.raises(ValueError, match=r"shape \(4,\) or \(batch, 4\), got \(3, 4, 1\)"):
        policy.agent_action(0, obs[:, :, None])


# ---------------------------------------------------------------- save / load


def test_save_load_predict_and_continue_learning(tmp_path: Path) -> None:
    env = nav_env()
    model = tiny_model(env)
    model.learn(150)
    path = tmp_path / "model.zip"
    model.save(path)
    obs = env.reset(seed=4)[0]

    loaded = MADDPG.load(path)  # env=None: prediction only
    assert loaded.env is None and params_equal(model, loaded)
    np.testing.assert_array_equal(model.predict(obs)[0], loaded.predict(obs)[0])
    assert loaded.critic_learning_rate == 3e-4 and loaded.maddpg_format_version == 1
    for name in ("actor", "critic"):
        saved = getattr(model, name).optimizer.state_dict()["state"]
        restored = getattr(loaded, name).optimizer.state_dict()["state"]
        assert all(th.equal(saved[k]["exp_avg"], restored[k]["exp_avg"]) for k in saved)

    resumed = MADDPG.load(path, env=nav_env())
    resumed.learn(60, reset_num_timesteps=False)
    assert resumed.num_timesteps == 210 and resumed._n_updates > model._n_updates
    assert not params_equal(model, resumed)

    policy = load_policy(path)
    np.testing.assert_array_equal(policy.predict(obs, deterministic=True)[0], model.predict(obs)[0])


def test_flush_denormal_is_set_at_setup_unless_disabled() -> None:
    # 2**-149, the smallest float32 denormal, from its bit pattern (a conversion would itself be flushed)
    denormal = th.tensor([1], dtype=th.int32).view(th.float32)
    try:
        th.set_flush_denormal(False)
        tiny_model(nav_env(), flush_denormal=None)
        assert (denormal * 1.0).item() != 0.0  # left alone
        tiny_model(nav_env())
        assert (denormal * 1.0).item() == 0.0  # flushed: denormal inputs read as zero
    finally:
        th.set_flush_denormal(True)
    with pytest.raises(ValueError, match="flush_denormal must be True, False or None, got 1"):
        tiny_model(nav_env(), flush_denormal=1)


class ConstantController:
    """A warm-up controller: the same action (in the env's units) for every env."""

    def __init__(self, action: np.ndarray) -> None:
        self.action = action
        self.calls = 0

    def predict(self, observation: np.ndarray, deterministic: bool = True) -> tuple[np.ndarray, None]:
        self.calls += 1
        return np.tile(self.action, (observation.shape[0], 1)), None


def test_warmup_policy_acts_until_learning_starts_and_is_not_saved(tmp_path: Path) -> None:
    env = MultiAgentNavigationEnv(n_agents=3, action_low=-2.0, action_high=1.0)
    controller = ConstantController(np.full(6, 0.25))
    model = tiny_model(env, learning_starts=40, action_noise=None, warmup_policy=controller)
    model.learn(60)
    assert controller.calls == 40
    actions = model.replay_buffer.actions[:60, 0]
    # 0.25 in [-2, 1] is 0.5 in the buffer's [-1, 1]
    np.testing.assert_allclose(actions[:40], 0.5, atol=1e-6)
    assert not np.allclose(actions[40:], 0.5, atol=1e-3)
    model.save(tmp_path / "m.zip")
    assert MADDPG.load(tmp_path / "m.zip").warmup_policy is None
    with pytest.raises(ValueError, match="warmup_policy must be None or have a predict"):
        tiny_model(env, warmup_policy="encircle")


def test_update_options_survive_save_load(tmp_path: Path) -> None:
    model = tiny_model(nav_env(), matmul_precision="bf16")
    model.save(tmp_path / "m.zip")
    loaded = MADDPG.load(tmp_path / "m.zip", env=nav_env())
    assert loaded.matmul_precision == "bf16"
    loaded.learn(30, reset_num_timesteps=False)
    # a zip saved before the option existed loads with the default
    del loaded.__dict__["matmul_precision"]
    loaded.learn(10, reset_num_timesteps=False)


@pytest.mark.parametrize("layer_norm", [True, "actor", "critic"])
def test_layer_norm_shapes_gradients_and_save_load(tmp_path: Path, layer_norm: bool | str) -> None:
    env = nav_env(n_agents=3)
    model = tiny_model(env, policy_kwargs={**TINY, "layer_norm": layer_norm}, learning_starts=20)
    actor, critic = model.policy.actor, model.policy.critic
    in_actor, in_critic = layer_norm in (True, "actor"), layer_norm in (True, "critic")
    # one LayerNorm per hidden layer and agent (net_arch pi=[16], qf=[32, 16]), after the layer, shape [N, 1, size]
    assert [tuple(n.weight.shape) for n in actor.norms] == ([(3, 1, 16)] if in_actor else [])
    assert [tuple(n.bias.shape) for n in critic.norms] == ([(3, 1, 32), (3, 1, 16)] if in_critic else [])
    norm_params = [*actor.norms.parameters(), *critic.norms.parameters()]
    before = [p.detach().clone() for p in norm_params]
    model.learn(60)
    # gradients flow into every LayerNorm (each scale and shift moved), the targets carry them too
    assert all(not th.equal(b, p) for b, p in zip(before, norm_params, strict=True))
    keys = set(model.policy.state_dict())
    assert {k for k in keys if "norms" in k} == {
        f"{net}{target}.norms.{k}.{p}"
        for net, n in (("actor", len(actor.norms)), ("critic", len(critic.norms)))
        for target in ("", "_target")
        for k in range(n)
        for p in ("weight", "bias")
    }
    model.save(tmp_path / "ln.zip")
    obs = env.reset(seed=2)[0]
    loaded = MADDPG.load(tmp_path / "ln.zip", env=nav_env(n_agents=3))
    np.testing.assert_array_equal(loaded.predict(obs)[0], model.predict(obs)[0])
    policy = load_policy(tmp_path / "ln.zip")
    assert policy.layer_norm == layer_norm
    np.testing.assert_allclose(
        np.concatenate([policy.agent_action(i, obs[i]) for i in range(3)]), model.predict(obs)[0], atol=1e-6
    )
    loaded.learn(20, reset_num_timesteps=False)


def test_zips_with_removed_arguments_load(tmp_path: Path, recwarn: pytest.WarningsRecorder) -> None:
    """``gradients`` and ``actor_update`` are gone: zips that hold them load, warning only where the saved value
    asked for what no longer exists; the golden zip (``actor_update="after_critic"``) loads silently."""
    model = MADDPG.load(DATA / "maddpg_golden_v1.zip")
    assert not [w for w in recwarn if "no longer exists" in str(w.message)]
    assert "actor_update" not in model.__dict__ and "gradients" not in model.__dict__
    obs = np.array(json.loads((DATA / "maddpg_golden_v1.json").read_text())["observation"], dtype=np.float32)
    _rewrite_data(DATA / "maddpg_golden_v1.zip", tmp_path / "old.zip", gradients="explicit", actor_update="with_critic")
    with pytest.warns(UserWarning, match="saved with actor_update='with_critic', an option that no longer exists"):
        old = MADDPG.load(tmp_path / "old.zip", env=nav_env(action_low=-0.5, action_high=np.array([1, 1, 2, 2, 3, 3])))
    assert "actor_update" not in old.__dict__ and "gradients" not in old.__dict__
    np.testing.assert_array_equal(old.predict(obs)[0], model.predict(obs)[0])
    old.learn(20, reset_num_timesteps=False)
    old.save(tmp_path / "resaved.zip")
    with zipfile.ZipFile(tmp_path / "resaved.zip") as z:
        assert not {"actor_update", "gradients"} & set(json.loads(z.read("data")))


def test_load_policy_allocates_no_replay_buffer(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    model = tiny_model(nav_env(), buffer_size=1_000_000)
    model.save(tmp_path / "m.zip")

    def refuse(*args: Any, **kwargs: Any) -> None:
        raise AssertionError("load_policy must not build a replay buffer")

    monkeypatch.setattr(MultiAgentReplayBuffer, "__init__", refuse)
    policy = load_policy(tmp_path / "m.zip", device="cpu")
    assert isinstance(policy, MADDPGPolicy) and not policy.training
    with pytest.raises(AssertionError, match="must not build a replay buffer"):
        MADDPG.load(tmp_path / "m.zip")


def _rewrite_data(src: Path, dst: Path, **changes: Any) -> None:
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.namelist():
            content = zin.read(item)
            if item == "data":
                data = json.loads(content)
                data.update(changes)
                content = json.dumps(data).encode()
            zout.writestr(item, content)


def test_newer_format_versions_are_refused(tmp_path: Path) -> None:
    tiny_model(nav_env()).save(tmp_path / "m.zip")
    _rewrite_data(tmp_path / "m.zip", tmp_path / "future.zip", maddpg_format_version=99)
    with pytest.raises(ValueError, match="format version 99"):
        MADDPG.load(tmp_path / "future.zip")
    with pytest.raises(ValueError, match="format version 99"):
        load_policy(tmp_path / "future.zip")


def test_load_policy_refuses_other_algorithms(tmp_path: Path) -> None:
    from stable_baselines3 import TD3

    TD3("MlpPolicy", "Pendulum-v1", buffer_size=10).save(tmp_path / "td3.zip")
    with pytest.raises(ValueError, match="is not a MADDPG model"):
        load_policy(tmp_path / "td3.zip")


def test_golden_zip_still_loads() -> None:
    """A model saved by this version; if its layout changes, old zips break: bump the format version."""
    expected = json.loads((DATA / "maddpg_golden_v1.json").read_text())
    obs = np.array(expected["observation"], dtype=np.float32)
    model = MADDPG.load(DATA / "maddpg_golden_v1.zip")
    np.testing.assert_allclose(model.predict(obs)[0], expected["action"], atol=1e-6)
    policy = load_policy(DATA / "maddpg_golden_v1.zip")
    np.testing.assert_allclose(policy.agent_action(1, obs[1]), expected["action"][2:4], atol=1e-6)
    assert sorted(policy.state_dict()) == expected["state_dict_keys"]


def test_replay_buffer_save_load_keeps_agent_rewards(tmp_path: Path) -> None:
    model = tiny_model(nav_env(max_steps=7))
    model.learn(40)
    buffer = model.replay_buffer
    assert isinstance(buffer, MultiAgentReplayBuffer) and buffer.rewards.shape[1:] == (1, 3)
    model.save_replay_buffer(tmp_path / "buffer.pkl")
    other = tiny_model(nav_env())
    other.load_replay_buffer(tmp_path / "buffer.pkl")
    assert other.replay_buffer.pos == 40
    np.testing.assert_array_equal(other.replay_buffer.rewards[:40], buffer.rewards[:40])
    np.testing.assert_array_equal(other.replay_buffer.timeouts[:40], buffer.timeouts[:40])


def test_buffer_stores_agent_rewards_and_timeouts_bootstrap() -> None:
    env = nav_env(max_steps=5)
    model = tiny_model(env, learning_starts=1000)
    model.learn(10)
    buffer = model.replay_buffer
    # the team reward Monitor saw is the mean of the stored per-agent rewards
    team = [r for ep in model.ep_info_buffer for r in [ep["r"]]]
    np.testing.assert_allclose(buffer.rewards[:5, 0].mean(axis=1).sum(), team[0], rtol=1e-5)
    assert buffer.dones[4, 0] == 1 and buffer.timeouts[4, 0] == 1 and buffer.timeouts[:4, 0].sum() == 0
    sample = buffer._get_samples(np.arange(10))
    assert sample.rewards.shape == (10, 3) and sample.observations.shape == (10, 3, 4)
    assert sample.dones.sum() == 0  # timeouts are not terminations


# ---------------------------------------------------------------- VecEnvs, noise, seeding


@pytest.mark.parametrize("vec_cls", [DummyVecEnv, SubprocVecEnv])
def test_multi_env_training(vec_cls: type[DummyVecEnv] | type[SubprocVecEnv]) -> None:
    kwargs = {"start_method": "fork"} if vec_cls is SubprocVecEnv else {}
    venv = vec_cls([nav_env, nav_env], **kwargs)
    model = tiny_model(venv)
    model.learn(120)
    assert model.num_timesteps == 120 and model.replay_buffer.rewards.shape[1:] == (2, 3)
    assert model.action_noise.__class__.__name__ == "VectorizedActionNoise"
    venv.close()


def test_vecnormalize_observations_without_reward_normalisation() -> None:
    venv = VecNormalize(DummyVecEnv([nav_env]), norm_reward=False)
    model = tiny_model(venv)
    model.learn(120)
    # the buffer keeps raw observations; the normaliser's statistics were updated
    assert np.abs(model.replay_buffer.observations[:120]).max() <= 1.0 + 1e-6
    assert venv.obs_rms.count > 100


def test_default_noise_is_the_papers_ou_process() -> None:
    model = tiny_model(nav_env())
    noise = model.action_noise
    assert isinstance(noise, OrnsteinUhlenbeckActionNoise)
    assert noise._dt == 1.0 and noise._theta == 0.15 and np.allclose(noise._sigma, 0.2) and noise._sigma.shape == (6,)
    # TF-Agents OUProcess: x <- (1 - 0.15) x + N(0, 0.2^2)
    np.random.seed(0)  # noqa: NPY002 (SB3's noise draws from the global generator)
    noise.reset()
    xs = np.array([noise() for _ in range(20000)])
    assert np.corrcoef(xs[1:, 0], xs[:-1, 0])[0, 1] == pytest.approx(0.85, abs=0.02)
    assert xs.std() == pytest.approx(0.2 / np.sqrt(1 - 0.85**2), rel=0.05)
    assert tiny_model(nav_env(), action_noise=None).action_noise is None
    custom = NormalActionNoise(np.zeros(6), 0.1 * np.ones(6))
    assert tiny_model(nav_env(), action_noise=custom).action_noise is custom


def test_target_networks_follow_every_interval_with_tau() -> None:
    """Every target parameter (critics and actors, LayerNorms included) moves to ``(1 - tau) * target + tau *
    online`` at every ``target_update_interval``-th update and stays put in between."""
    model = tiny_model(
        nav_env(), tau=0.5, target_update_interval=3, learning_starts=40, policy_kwargs={**TINY, "layer_norm": True}
    )
    model.learn(41)  # one gradient step
    model.set_logger(configure(None, []))
    pairs = [
        (name, online, dict(target.named_parameters())[name])
        for online_net, target in ((model.critic, model.critic_target), (model.actor, model.actor_target))
        for name, online in online_net.named_parameters()
    ]
    assert len(pairs) == len(list(model.critic_target.parameters())) + len(list(model.actor_target.parameters()))
    assert any(name.startswith("norms") for name, _, _ in pairs)
    history = []
    for _ in range(6):
        before = [target.detach().clone() for _, _, target in pairs]
        model.train(gradient_steps=1, batch_size=32)
        moved = [not th.equal(b, target) for b, (_, _, target) in zip(before, pairs, strict=True)]
        history.append(any(moved))
        for b, (name, online, target) in zip(before, pairs, strict=True):
            expected = 0.5 * b + 0.5 * online.detach() if history[-1] else b
            th.testing.assert_close(target, expected, rtol=0, atol=1e-6, msg=f"target {name}")
    # _n_updates went 2..7: updates at 3 and 6
    assert history == [False, True, False, False, True, False]


def test_ou_noise_restarts_per_env_at_its_own_episode_end() -> None:
    """Each env has its own OU process; it restarts from 0 when that env's episode ends, the others continue."""
    lengths = (3, 5)
    venv = DummyVecEnv([lambda n=n: nav_env(max_steps=n, goal_radius=1e-9) for n in lengths])
    model = tiny_model(venv, learning_starts=10_000)  # warm-up actions: no update needed, the noise is drawn alike
    before: list[np.ndarray] = []  # the processes' states when an action is drawn (after the previous step's resets)
    after: list[np.ndarray] = []  # ... at the end of each step (before its resets)
    dones: list[np.ndarray] = []
    sample_action = model._sample_action

    def spy(*args: Any, **kwargs: Any) -> Any:
        before.append(np.stack([noise.noise_prev.copy() for noise in model.action_noise.noises]))
        return sample_action(*args, **kwargs)

    class Record(BaseCallback):
        def _on_step(self) -> bool:
            after.append(np.stack([noise.noise_prev.copy() for noise in model.action_noise.noises]))
            dones.append(self.locals["dones"].copy())
            return True

    model._sample_action = spy  # type: ignore[method-assign]
    model.learn(2 * 16, callback=Record())
    assert np.all(before[0] == 0)
    restarts = []
    for t in range(1, len(before)):
        for k in range(len(lengths)):
            if dones[t - 1][k]:
                restarts.append((t, k))
                assert np.all(before[t][k] == 0), f"env {k}'s process did not restart after its episode ended"
            else:
                assert np.all(after[t - 1][k] != 0)
                np.testing.assert_array_equal(before[t][k], after[t - 1][k], err_msg=f"env {k} restarted mid-episode")
    assert restarts == sorted([(t, 0) for t in (3, 6, 9, 12, 15)] + [(t, 1) for t in (5, 10, 15)])


def test_same_seed_same_parameters() -> None:
    def run(seed: int) -> MADDPG:
        model = tiny_model(nav_env(), seed=seed)
        model.learn(120)
        return model

    assert params_equal(run(3), run(3))
    assert not params_equal(run(3), run(4))


def test_optional_configurations_train() -> None:
    variants = [
        {"policy_kwargs": {**TINY, "n_critics": 2}, "policy_delay": 2, "target_policy_noise": 0.2},
        {"policy_kwargs": {**TINY, "share_actor": True, "share_critic": True, "layer_norm": "critic"}},
        {"policy_kwargs": {"net_arch": [16, 16], "critic_input": "local"}, "train_freq": (1, "episode")},
        {"optimize_memory_usage": True, "replay_buffer_kwargs": {"handle_timeout_termination": False}},
    ]
    for kwargs in variants:
        model = tiny_model(nav_env(max_steps=10), **kwargs)
        model.learn(80)
        assert model._n_updates > 0


def test_logger_csv_has_per_agent_keys(tmp_path: Path) -> None:
    model = tiny_model(nav_env(max_steps=10))
    model.set_logger(configure(str(tmp_path), ["csv"]))
    model.learn(100, log_interval=1)
    with open(tmp_path / "progress.csv") as f:
        header = next(csv.reader(io.StringIO(f.read())))
    assert {"train/actor_loss_2", "train/critic_loss_0", "train/q_mean_1", "rollout/capture_rate"} <= set(header)


def test_actor_output_scale_shrinks_only_the_initial_output_layer_and_survives_save_load(tmp_path: Path) -> None:
    env = nav_env(n_agents=3)
    th.manual_seed(0)
    plain = tiny_model(env, seed=0)
    scaled = tiny_model(env, seed=0, policy_kwargs={**TINY, "actor_output_scale": 0.1})
    plain_layers, scaled_layers = plain.policy.actor.layers, scaled.policy.actor.layers
    for k, (a, b) in enumerate(zip(plain_layers, scaled_layers, strict=True)):
        factor = 0.1 if k == len(plain_layers) - 1 else 1.0  # the same draw (same seed), the last layer scaled
        th.testing.assert_close(b.weight, factor * a.weight)
        th.testing.assert_close(b.bias, factor * a.bias)
    th.testing.assert_close(scaled.policy.actor_target.layers[-1].weight, scaled_layers[-1].weight)
    obs = env.reset(seed=1)[0]
    assert np.abs(scaled.predict(obs)[0]).max() < np.abs(plain.predict(obs)[0]).max()
    scaled.save(tmp_path / "s.zip")
    assert load_policy(tmp_path / "s.zip").actor_output_scale == 0.1
    for bad in (0, -1.0, float("nan"), True, "small"):
        with pytest.raises(ValueError, match=r"actor_output_scale must be a finite number > 0, got"):
            tiny_model(env, policy_kwargs={**TINY, "actor_output_scale": bad})


def test_actor_linear_layers_factor_a_layer_and_survive_save_load(tmp_path: Path) -> None:
    env = nav_env(n_agents=3)
    kwargs = {"net_arch": {"pi": [8, 6, 8], "qf": [16]}, "actor_linear_layers": [1]}
    model = tiny_model(env, seed=0, policy_kwargs=kwargs)
    actor = model.policy.actor
    obs = th.as_tensor(env.reset(seed=1)[0], dtype=th.float32)[None]  # [B=1, N, obs_dim]
    # by hand: relu after layers 0 and 2, none after layer 1 (its map runs straight into layer 2)
    x = obs.transpose(0, 1)
    x = th.relu(actor.layers[0](x))
    x = th.relu(actor.layers[2](actor.layers[1](x)))
    by_hand = actor.layers[3](x).transpose(0, 1).reshape(obs.shape[0], -1).tanh()
    th.testing.assert_close(actor(obs), by_hand)
    plain = tiny_model(env, seed=0, policy_kwargs={"net_arch": kwargs["net_arch"]})
    assert not th.allclose(plain.policy.actor(obs), actor(obs))  # same draw (same seed), one activation fewer
    model.save(tmp_path / "f.zip")
    loaded = load_policy(tmp_path / "f.zip")
    assert loaded.actor_linear_layers == (1,)
    th.testing.assert_close(loaded.actor(obs), actor(obs))
    for bad in ([3], [1, 1], [True], 1, [-1]):
        with pytest.raises(ValueError, match=r"actor_linear_layers must be distinct indices of the actor's hidden"):
            tiny_model(env, policy_kwargs={**kwargs, "actor_linear_layers": bad})


def test_ortho_init_draws_orthogonal_layers_with_zero_biases_and_survives_save_load(tmp_path: Path) -> None:
    env = nav_env(n_agents=3)
    model = tiny_model(env, seed=0, policy_kwargs={**TINY, "critic_action_layer": 1, "ortho_init": True})
    plain = tiny_model(env, seed=0, policy_kwargs={**TINY, "critic_action_layer": 1})
    for layer in [*model.policy.actor.layers, *model.policy.critic.layers]:
        for member in range(layer.n_members):
            # the nn.Linear this member equals, extra (action) input included: [out, in + extra]
            parts = [layer.weight[member]] + ([] if layer.extra_weight is None else [layer.extra_weight[member]])
            linear = th.cat(parts, 0).T
            small = min(linear.shape)
            gram = linear @ linear.T if linear.shape[0] == small else linear.T @ linear
            th.testing.assert_close(gram, 2.0 * th.eye(small), atol=1e-4, rtol=0)  # orthogonal rows/columns, gain^2
        assert not layer.bias.any()
    assert any(layer.extra_weight is not None for layer in model.policy.critic.layers)  # the action input was drawn
    assert plain.policy.actor.layers[0].bias.any()  # the default keeps nn.Linear's draw
    for online, target in (
        (model.policy.actor, model.policy.actor_target),
        (model.policy.critic, model.policy.critic_target),
    ):
        for key, value in online.state_dict().items():
            th.testing.assert_close(target.state_dict()[key], value)
    # with actor_output_scale the orthogonal draw comes first, then the scaling: Gram = (0.1 * sqrt(2))^2 I
    both = tiny_model(env, seed=0, policy_kwargs={**TINY, "ortho_init": True, "actor_output_scale": 0.1})
    last = both.policy.actor.layers[-1]
    linear = last.weight[0].T
    th.testing.assert_close(linear @ linear.T, 0.02 * th.eye(linear.shape[0]), atol=1e-5, rtol=0)
    model.save(tmp_path / "o.zip")
    assert load_policy(tmp_path / "o.zip").ortho_init is True
    with pytest.raises(ValueError, match=r"ortho_init must be True or False, got 1"):
        tiny_model(env, policy_kwargs={**TINY, "ortho_init": 1})
