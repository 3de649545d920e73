"""Zoo-format configs: the shipped YAMLs, validation messages, and the objects built from an entry."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml
from stable_baselines3.common.noise import OrnsteinUhlenbeckActionNoise
from stable_baselines3.common.utils import ConstantSchedule, LinearSchedule

from pursuit_evasion.registration import SCENARIO_ENV_IDS, registered_kwargs, scenario_env_id
from sb3_maddpg.application.run_config import (
    ConfigError,
    accepted_keys,
    algorithm_keys,
    build_model_kwargs,
    load_run_config,
    load_yaml,
    select_entry,
    validate_entry,
    validate_file,
)

ROOT = Path(__file__).resolve().parents[1]
MADDPG_YML = ROOT / "zoo_configs" / "maddpg.yml"
QUICK_YML = ROOT / "zoo_configs" / "quick.yml"
BASE = {"n_timesteps": 1000, "policy": "MlpPolicy"}


def test_scenario_ids_are_registered_with_condition_and_reward():
    assert sorted(SCENARIO_ENV_IDS) == sorted(
        f"PursuitEvasion-{r}-C{c}-v0" for r in ("Encircle", "Standard") for c in (1, 2, 3)
    )
    assert registered_kwargs("PursuitEvasion-Standard-C3-v0") == {"condition": 3, "reward": "standard"}
    env = gym.make("PursuitEvasion-Encircle-C2-v0")
    assert env.unwrapped.config.evader_speed == 11.0
    assert env.observation_space.shape == (3, 11)
    assert gym.make("PursuitEvasion-Standard-C1-v0").observation_space.shape == (3, 12)
    with pytest.raises(ValueError, match=r"expected one of \[1, 2, 3\]"):
        scenario_env_id("encircle", 4)


def test_shipped_configs_validate_and_hold_table_1():
    data = validate_file(MADDPG_YML)
    assert sorted(data) == sorted(SCENARIO_ENV_IDS)
    validate_file(QUICK_YML)
    validate_file(MADDPG_YML, for_zoo=True)
    for entry in data.values():
        assert entry["buffer_size"] == 1_000_000
        assert entry["batch_size"] == 256
        assert entry["learning_rate"] == 1e-4
        assert entry["critic_learning_rate"] == 3e-4
        assert entry["gamma"] == 0.99
        assert entry["tau"] == 0.001
        assert entry["target_update_interval"] == 100
        assert entry["action_noise"] == "ornstein-uhlenbeck"
        assert entry["env_kwargs"] == {"evader_training_scale": 0.5, "max_steps": 2500}
        assert isinstance(entry["policy_kwargs"], str)  # the zoo's format: a string it evals


def test_entry_builds_the_papers_noise_and_schedules():
    from sb3_maddpg import MADDPG
    from sb3_maddpg.application.training import make_train_env

    run_config = load_run_config(MADDPG_YML, "PursuitEvasion-Encircle-C3-v0", {"buffer_size": 1000})
    env = make_train_env(run_config, seed=0)
    assert env.config.evader_speed == 12.5 and env.config.evader_turn_rate == pytest.approx(0.5 * 1.25 * np.pi)
    policy, kwargs = build_model_kwargs(run_config.hyperparams, 3)
    assert isinstance(kwargs["learning_rate"], ConstantSchedule)
    model = MADDPG(policy, env, **kwargs)
    noise = model.action_noise
    assert isinstance(noise, OrnsteinUhlenbeckActionNoise)
    assert noise._dt == 1.0 and noise._theta == 0.15 and np.allclose(noise._sigma, 0.2)
    assert model.policy.critic_arch == [256, 128] and model.policy.actor_arch == [64, 64]
    assert model.target_update_interval == 100 and model.tau == 0.001


def test_zoo_noise_keys_build_what_the_zoo_builds():
    entry = {
        **BASE,
        "noise_type": "ornstein-uhlenbeck",
        "noise_std": 0.3,
        "learning_rate": "lin_0.001",
        "critic_learning_rate": "lin_0.003",
    }
    validate_entry("PursuitEvasion-v0", entry)
    _, kwargs = build_model_kwargs({**entry, "train_freq": [2, "episode"]}, 3)
    noise = kwargs["action_noise"]
    assert isinstance(noise, OrnsteinUhlenbeckActionNoise) and noise._dt == 0.01 and np.allclose(noise._sigma, 0.3)
    assert isinstance(kwargs["learning_rate"], LinearSchedule) and kwargs["learning_rate"](0.5) == pytest.approx(5e-4)
    critic_lr = kwargs["critic_learning_rate"]
    assert isinstance(critic_lr, LinearSchedule) and critic_lr(0.5) == pytest.approx(1.5e-3)
    assert kwargs["train_freq"] == (2, "episode")
    assert "noise_type" not in kwargs and "n_timesteps" not in kwargs


@pytest.mark.parametrize(
    ("env_id", "change", "message"),
    [
        ("PursuitEvasion-v0", {"bufer_size": 10}, r"unknown key\(s\) \['bufer_size'\]; accepted: .*'buffer_size'"),
        ("PursuitEvasion-v0", {"batch_size": "256"}, r"batch_size must be an int >= 1, got '256'"),
        ("PursuitEvasion-v0", {"buffer_size": -1}, r"buffer_size must be an int >= 1, got -1"),
        ("PursuitEvasion-v0", {"n_envs": 0}, r"n_envs must be an int >= 1, got 0"),
        ("PursuitEvasion-v0", {"n_timesteps": -5}, r"n_timesteps must be an int >= 1"),
        ("PursuitEvasion-v0", {"learning_starts": -1}, r"learning_starts must be an int >= 0"),
        ("PursuitEvasion-v0", {"tau": 2.0}, r"tau must be a number in \[0.0, 1.0\], got 2.0"),
        (
            "PursuitEvasion-v0",
            {"learning_rate": "fast"},
            r"learning_rate must be a number > 0, a schedule \(progress remaining -> rate\), got 'fast'",
        ),
        (
            "PursuitEvasion-v0",
            {"train_freq": [1, "year"]},
            r"train_freq must be an int >= 1 or a tuple \(int >= 1, 'step' \| 'episode'\), got \(1, 'year'\)",
        ),
        ("PursuitEvasion-v0", {"seed": 3}, r"'seed' cannot be set in the YAML \(use --seed\)"),
        ("PursuitEvasion-v0", {"frame_stack": 2}, r"unknown key\(s\) \['frame_stack'\] \(zoo wrappers"),
        ("PursuitEvasion-v0", {"noise_type": "pink"}, r"noise_type must be one of \['normal', 'ornstein-uhlenbeck'\]"),
        ("PursuitEvasion-v0", {"noise_type": "normal"}, r"noise_type needs noise_std"),
        (
            "PursuitEvasion-v0",
            {"action_noise": "gauss"},
            r"action_noise must be an SB3 ActionNoise, None or one of \('ornstein-uhlenbeck', 'ou', 'pink'\), "
            r"got 'gauss'",
        ),
        ("PursuitEvasion-v0", {"normalize": True}, r"normalize: 'true' normalises the reward too"),
        ("PursuitEvasion-v0", {"policy": "CnnPolicy"}, r"policy must be one of \['MlpPolicy'\]"),
        ("PursuitEvasion-v0", {"policy_kwargs": "dict(net_arc=[64])"}, r"unknown policy_kwargs key\(s\) \['net_arc'\]"),
        ("PursuitEvasion-v0", {"policy_kwargs": "dict(net_arch=[64"}, r"policy_kwargs: .* is not a Python expression"),
        (
            "PursuitEvasion-v0",
            {"env_kwargs": {"condition": 4}},
            r"env_kwargs.condition: unknown condition 4; expected one of \[1, 2, 3\]",
        ),
        (
            "PursuitEvasion-v0",
            {"env_kwargs": {"condition": "3+3"}},
            r"unknown condition '3\+3'; expected .* two different",
        ),
        (
            "PursuitEvasion-Encircle-C3-v0",
            {"env_kwargs": {"condition": "1+3"}},
            r"condition='1\+3' contradicts the env id .*a mixture of conditions starts with the id's",
        ),
        (
            "PursuitEvasion-Encircle-C3-v0",
            {"n_envs": 2, "env_kwargs": {"condition": [3, 1], "evader_speed": 5.0}},
            r"the mixture of conditions '3\+1' sets the evader's speed and turn rate; drop \['evader_speed'\]",
        ),
        ("PursuitEvasion-v0", {"env_kwargs": {"reward": "dense"}}, r"reward must be one of \['encircle', 'standard'\]"),
        (
            "PursuitEvasion-v0",
            {"env_kwargs": {"evader": "fast"}},
            r"env_kwargs.evader: unknown evader 'fast'; expected a callable, one of \['area_gradient', 'flee'",
        ),
        ("PursuitEvasion-v0", {"env_kwargs": {"arena": 9}}, r"unknown env_kwargs key\(s\) \['arena'\]; accepted: \["),
        ("PursuitEvasion-v0", {"env_kwargs": {"n_boundary_points": -1}}, r"n_boundary_points must be an int >= 3"),
        ("PursuitEvasion-v0", {"env_kwargs": {"max_steps": 0}}, r"max_steps must be an int >= 1, got 0"),
        ("PursuitEvasion-v0", {"env_kwargs": {"arena_radius": -70.0}}, r"arena_radius must be a finite number > 0"),
        ("PursuitEvasion-v0", {"env_kwargs": {"evader_training_scale": 1.5}}, r"evader_training_scale must be in"),
        ("PursuitEvasion-Encircle-C1-v0", {"env_kwargs": {"condition": 2}}, r"contradicts the env id"),
        (
            "PursuitEvasion-Encircle-C3-v0",
            {"n_envs": 2, "env_kwargs": {"condition": "3+1+2"}},
            r"condition='3\+1\+2' mixes 3 and needs n_envs >= 3 \(arena b runs member b mod 3\), got n_envs=2",
        ),
        (
            "PursuitEvasion-Encircle-C3-v0",
            {"n_envs": 4, "env_kwargs": {"condition": "3+1", "evader": "voronoi+flee"}},
            r"env_kwargs: evader 'voronoi\+flee' \(2 evaders\) and condition '3\+1' \(2 entries\) never run "
            r"voronoi with condition 1, flee with condition 3",
        ),
        ("PursuitEvasion-v0", {"env_kwargs": [1, 2]}, r"env_kwargs must be a mapping"),
        (
            "PursuitEvasion-v0",
            {"warmup_policy": "random"},
            r"warmup_policy must be null or one of \['pure_pursuit', 'encircle', 'encircle_soft', 'encircle_wall', "
            r"'encircle_wall_wide', 'encircle_wall_pinned'\], got 'random'",
        ),
        (
            "PursuitEvasion-v0",
            {"matmul_precision": "fp8"},
            r"matmul_precision must be None or one of \['bf16', 'ieee', 'tf32'\], got 'fp8'",
        ),
        ("PursuitEvasion-v0", {"learning_rate": "lin_x"}, r"'lin_<number>' needs a number > 0 after 'lin_'"),
        ("PursuitEvasion-v0", {"critic_learning_rate": float("inf")}, r"critic_learning_rate must be a number > 0"),
        (
            "PursuitEvasion-v0",
            {"critic_learning_rate": "lin_-1"},
            r"critic_learning_rate 'lin_-1': 'lin_<number>' needs a number > 0",
        ),
        (
            "PursuitEvasion-v0",
            {"gradient_steps": 0},
            r"gradient_steps \(or -1: as many as env steps\) must be an int >= 1",
        ),
        ("PursuitEvasion-v0", {"policy_kwargs": "dict(net_arch=[-1])"}, r"net_arch\['pi'\] must be a list of positive"),
        ("PursuitEvasion-v0", {"policy_kwargs": {"layer_norm": "qf"}}, r"layer_norm must be one of \[False, True"),
        ("PursuitEvasion-v0", {"gradients": "auto"}, r"unknown key\(s\) \[.gradients.\]; accepted"),
    ],
)
def test_bad_entries_name_the_key_and_the_accepted_values(env_id, change, message):
    with pytest.raises(ConfigError, match=message):
        validate_entry(env_id, {**BASE, **change})


def test_yaml_errors_are_the_constructors():
    """One check per hyper-parameter: the YAML path reports MADDPG's own message, after the entry's name."""
    from sb3_maddpg import MADDPG
    from sb3_maddpg.common.envs import MultiAgentNavigationEnv

    for change in ({"tau": 2.0}, {"batch_size": 0}, {"policy_kwargs": {"n_critics": 0}}):
        with pytest.raises(ValueError) as direct:
            MADDPG("MlpPolicy", MultiAgentNavigationEnv(), **change)
        with pytest.raises(ConfigError) as from_yaml:
            validate_entry("PursuitEvasion-v0", {**BASE, **change}, source="c.yml")
        # the constructor's own message, after the entry's name (and the policy_kwargs it came from)
        message = str(from_yaml.value)
        assert message.startswith("c.yml [PursuitEvasion-v0]: ") and message.endswith(str(direct.value))


def test_zoo_only_keys_are_accepted_for_the_zoo():
    validate_entry("PursuitEvasion-v0", {**BASE, "frame_stack": 2}, for_zoo=True)
    assert "frame_stack" in accepted_keys(for_zoo=True) and "frame_stack" not in accepted_keys()
    assert {"critic_learning_rate", "target_update_interval", "policy_delay"} <= set(algorithm_keys())


def test_entry_selection(tmp_path):
    path = tmp_path / "two.yml"
    path.write_text(yaml.safe_dump({"PursuitEvasion-Encircle-C1-v0": BASE, "default": {**BASE, "n_envs": 2}}))
    data = load_yaml(path)
    assert select_entry(data, None, "two.yml")[0] == "PursuitEvasion-Encircle-C1-v0"
    env_id, entry = select_entry(data, "PursuitEvasion-Standard-C2-v0")
    assert env_id == "PursuitEvasion-Standard-C2-v0" and entry["n_envs"] == 2
    path.write_text(yaml.safe_dump({"PursuitEvasion-Encircle-C1-v0": BASE, "PursuitEvasion-Encircle-C2-v0": BASE}))
    with pytest.raises(ConfigError, match=r"choose one with --env-id"):
        select_entry(load_yaml(path), None)
    with pytest.raises(ConfigError, match=r"no entry for env id 'X-v0' and no 'default'"):
        select_entry(load_yaml(path), "X-v0")
    with pytest.raises(ConfigError, match=r"sb3-maddpg train runs the pursuit-evasion envs"):
        load_run_config(_write(tmp_path, {"CartPole-v1": BASE}))
    with pytest.raises(ConfigError, match=r"does not exist"):
        load_yaml(tmp_path / "missing.yml")
    (tmp_path / "list.yml").write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match=r"expected a mapping of env id"):
        load_yaml(tmp_path / "list.yml")


def _write(folder: Path, data: dict) -> Path:
    path = folder / "config.yml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_overrides_are_validated_too(tmp_path):
    path = _write(tmp_path, {"PursuitEvasion-Encircle-C1-v0": BASE})
    assert load_run_config(path, overrides={"n_envs": 3}).n_envs == 3
    with pytest.raises(ConfigError, match=r"n_envs must be an int >= 1, got -2"):
        load_run_config(path, overrides={"n_envs": -2})
    resolved = load_run_config(path, overrides={"n_timesteps": 77})
    assert yaml.safe_load(resolved.to_yaml()) == {"PursuitEvasion-Encircle-C1-v0": {**BASE, "n_timesteps": 77}}


@pytest.mark.parametrize(
    "name", ["encircle", "encircle_soft", "encircle_wall", "encircle_wall_wide", "encircle_wall_pinned"]
)
def test_warmup_policy_names_become_scripted_controllers_in_the_training_layer(tmp_path, name):
    from sb3_maddpg import MADDPG
    from sb3_maddpg.application.policies import ScriptedPursuerPolicy
    from sb3_maddpg.application.training import attach_warmup_policy, make_train_env

    path = tmp_path / "c.yml"
    entry = {**BASE, "warmup_policy": name, "learning_starts": 30, "buffer_size": 100}
    path.write_text(yaml.safe_dump({"PursuitEvasion-Encircle-C3-v0": entry}))
    run_config = load_run_config(path)
    policy, kwargs = build_model_kwargs(run_config.hyperparams, 3)
    assert "warmup_policy" not in kwargs
    model = MADDPG(policy, make_train_env(run_config, 0), **kwargs)
    attach_warmup_policy(model, run_config)
    assert isinstance(model.warmup_policy, ScriptedPursuerPolicy) and model.warmup_policy.name == name
    assert model.warmup_policy.config.evader_speed == 12.5  # condition 3's scenario
    with pytest.raises(ConfigError, match="warmup_policy names are resolved by `sb3-maddpg train` only"):
        validate_entry("PursuitEvasion-v0", {**BASE, "warmup_policy": "encircle"}, for_zoo=True)
    with pytest.raises(ConfigError, match=r"critic_learning_rate 'lin_0.001': the zoo converts only learning_rate's"):
        validate_entry("PursuitEvasion-v0", {**BASE, "critic_learning_rate": "lin_0.001"}, for_zoo=True)


def test_evaluation_scenario_uses_the_protocol_limit_and_full_strength_evader(tmp_path):
    from pursuit_evasion.config import make_config
    from sb3_maddpg.application.run_config import load_run_config
    from sb3_maddpg.application.training import eval_scenario

    path = tmp_path / "short.yml"
    path.write_text(
        "PursuitEvasion-Encircle-C3-v0:\n  n_timesteps: 100\n  policy: MlpPolicy\n  n_envs: 6\n"
        "  env_kwargs:\n    max_steps: 500\n    evader_training_scale: 0.5\n    observation: body\n"
    )
    config, reward, evader = eval_scenario(load_run_config(path))
    assert config.max_steps == 2500 and config.evader_turn_rate == make_config(3).evader_turn_rate
    assert (reward, evader) == ("encircle", "voronoi")
    path.write_text(path.read_text() + "    evader: voronoi+flee\n")  # trains against both, evaluated on the first
    assert eval_scenario(load_run_config(path))[2] == "voronoi"
    path.write_text(path.read_text() + "    condition: 3+1+2\n")  # trains in the three, evaluated in the id's
    assert eval_scenario(load_run_config(path))[0] == make_config(3)


def test_the_zoo_refuses_mixtures_its_single_arena_envs_cannot_run():
    for env_kwargs in ({"condition": "3+1"}, {"evader": "voronoi+flee"}):
        with pytest.raises(ConfigError, match=r"is a mixture, which needs one batched env \(sb3-maddpg train\)"):
            validate_entry(
                "PursuitEvasion-Encircle-C3-v0", {**BASE, "n_envs": 8, "env_kwargs": env_kwargs}, for_zoo=True
            )
    validate_entry("PursuitEvasion-Encircle-C3-v0", {**BASE, "n_envs": 8, "env_kwargs": {"condition": "3+1"}})


@pytest.mark.parametrize(
    "path",
    sorted((ROOT / "zoo_configs" / "encircle_study").glob("*.yml"))
    + sorted(ROOT.glob("trained_agents/**/train_config.yml")),
    ids=lambda p: str(p.relative_to(ROOT)),
)
def test_every_study_and_shipped_training_config_validates(path):
    """The ledger (docs/experiments.md) names these files as the runs' configs: each must still load and pass the
    validation a `sb3-maddpg train` of it would run, so that a later schema change cannot strand a recorded run."""
    data = validate_file(path)
    assert data, path
