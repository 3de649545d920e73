"""Residual policies: a learned part added to a scripted base (``base_policy``), on every front that runs one."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch as th

from pursuit_evasion import PursuitEvasionEnv, PursuitEvasionVecEnv, make_config
from pursuit_evasion.core import PursuitEvasionSimulator
from pursuit_evasion.scripted import encircle, residual_turns
from sb3_maddpg.application.config_checks import ConfigError
from sb3_maddpg.application.evaluation import episode_rng, run_episodes
from sb3_maddpg.application.policies import ModelPursuerPolicy, ScriptedPursuerPolicy, load_pursuer_policy
from sb3_maddpg.application.run_config import validate_entry, validate_env_kwargs


def _poses(seed: int = 0, n_arenas: int = 4) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    pursuers = np.concatenate([rng.uniform(-30, 30, (n_arenas, 3, 2)), rng.uniform(-3, 3, (n_arenas, 3, 1))], axis=2)
    evader = np.concatenate([rng.uniform(-30, 30, (n_arenas, 2)), rng.uniform(-3, 3, (n_arenas, 1))], axis=1)
    return pursuers, evader


def test_residual_turns_add_the_base_and_clip():
    config = make_config(3)
    pursuers, evader = _poses()
    base = encircle(pursuers, evader, config)
    assert np.array_equal(residual_turns("encircle", np.zeros((4, 3)), pursuers, evader, config), base)
    residual = np.full((4, 3), 0.25)
    np.testing.assert_allclose(
        residual_turns("encircle", residual, pursuers, evader, config), np.clip(base + 0.25, -1, 1)
    )
    assert np.array_equal(residual_turns(None, np.full((4, 3), 3.0), pursuers, evader, config), np.ones((4, 3)))
    with pytest.raises(ValueError, match="unknown scripted policy 'spiral'"):
        residual_turns("spiral", residual, pursuers, evader, config)


@pytest.mark.parametrize(
    "base", ["encircle", "encircle_soft", "encircle_wall", "encircle_wall_wide", "encircle_wall_pinned"]
)
def test_a_zero_residual_on_the_encircler_is_the_scripted_encircler(base):
    """The simulator with ``base_policy=base`` stepped with zero actions moves every arena exactly as the
    scripted policy does (same starts, same evader)."""
    config = make_config(3, max_steps=150)
    scripted = run_episodes(ScriptedPursuerPolicy(base), config, n_episodes=6, seed=3)
    simulator = PursuitEvasionSimulator(config, n_arenas=6, base_policy=base)
    simulator.reset_arenas(range(6), [episode_rng(3, k) for k in range(6)])
    captured_at = np.full(6, -1)
    for step in range(config.max_steps):
        result = simulator.step(np.zeros((6, 3)))
        newly = result.terminated & (captured_at < 0)
        captured_at[newly] = step + 1
        if np.all(captured_at >= 0):
            break
        simulator.captured[:] = False  # keep stepping the finished arenas; only the first capture counts
    assert np.array_equal(captured_at >= 0, scripted.captured)
    assert scripted.captured.any() and not scripted.captured.all()  # the comparison can tell them apart
    assert np.array_equal(captured_at[scripted.captured], scripted.steps[scripted.captured])


@pytest.mark.parametrize("front", ["env", "vec_env", "parallel_env"])
def test_every_front_passes_the_base_policy(front):
    from pursuit_evasion.parallel_env import PursuitEvasionParallelEnv

    if front == "env":
        env = PursuitEvasionEnv(condition=3, base_policy="encircle")
    elif front == "vec_env":
        env = PursuitEvasionVecEnv(n_envs=2, condition=3, base_policy="encircle")
    else:
        env = PursuitEvasionParallelEnv(condition=3, base_policy="encircle")
    assert env.simulator.base_policy == "encircle"
    with pytest.raises(ValueError, match="unknown base_policy 'spiral'; expected None or one of"):
        PursuitEvasionEnv(base_policy="spiral")


def test_every_front_says_what_a_policy_trained_on_it_reads_and_adds_to():
    """The scenario a trainer records on its model (the zoo's ``ZooMADDPG`` reads it through ``VecEnv.get_attr``)."""
    from pursuit_evasion import PursuitEvasionParallelEnv

    expected = {"observation": "standard", "reward": "encircle", "base_policy": "encircle_soft", "observe_base": True}
    kwargs = {"observation": "standard", "base_policy": "encircle_soft", "observe_base": True}
    assert PursuitEvasionEnv(**kwargs).pursuit_evasion_scenario == expected
    vec_env = PursuitEvasionVecEnv(n_envs=2, **kwargs)
    assert vec_env.pursuit_evasion_scenario == expected
    assert vec_env.get_attr("pursuit_evasion_scenario") == [expected, expected]  # how the trainers read it
    assert PursuitEvasionParallelEnv(**kwargs).pursuit_evasion_scenario == expected
    assert PursuitEvasionEnv().pursuit_evasion_scenario == {
        "observation": "paper",
        "reward": "encircle",
        "base_policy": None,
        "observe_base": False,
    }


def test_a_config_names_the_base_policy_and_a_bad_one_is_refused():
    validate_env_kwargs("PursuitEvasion-Encircle-C3-v0", {"base_policy": "encircle"}, "run.yml")
    with pytest.raises(ConfigError, match=r"run\.yml: env_kwargs: unknown base_policy 'spiral'; expected None or one"):
        validate_env_kwargs("PursuitEvasion-Encircle-C3-v0", {"base_policy": "spiral"}, "run.yml")
    with pytest.raises(ConfigError, match=r"env_kwargs: unknown base_policy \['encircle'\]; expected None or one"):
        validate_env_kwargs("PursuitEvasion-Encircle-C3-v0", {"base_policy": ["encircle"]}, "run.yml")
    entry = {"n_timesteps": 10, "env_kwargs": {"base_policy": "encircle"}}
    validate_entry("PursuitEvasion-Encircle-C3-v0", entry, for_zoo=True)  # the zoo's models record their base
    with pytest.raises(ConfigError, match=r"warmup_policy 'encircle' with env_kwargs\.base_policy 'encircle'"):
        validate_entry("PursuitEvasion-Encircle-C3-v0", {**entry, "warmup_policy": "encircle"})


def _zero_actor_model(env):
    from sb3_maddpg import MADDPG

    model = MADDPG("MlpPolicy", env, buffer_size=10, policy_kwargs={"net_arch": [8]}, seed=0)
    with th.no_grad():
        for parameter in model.policy.actor.parameters():
            parameter.zero_()  # tanh(0) = 0: every action is zero, the residual policy is its base
    return model


def test_a_model_of_a_residual_run_is_driven_with_its_base(tmp_path):
    """``load`` reads the base from the run's config.yml; ``act`` adds it; evaluation then matches the base."""
    env = PursuitEvasionVecEnv(n_envs=1, condition=3, observation="neighbours", base_policy="encircle")
    model = _zero_actor_model(env)
    model.save(tmp_path / "best_model.zip")
    env_kwargs = {"observation": "neighbours", "base_policy": "encircle"}
    (tmp_path / "config.yml").write_text(json.dumps({"PursuitEvasion-Encircle-C3-v0": {"env_kwargs": env_kwargs}}))
    policy = load_pursuer_policy(tmp_path / "best_model.zip")
    assert policy.base_policy == "encircle" and "base_policy='encircle'" in repr(policy)
    config = make_config(3, max_steps=300)
    pursuers, evader = _poses(1, 1)
    observations = np.zeros((1, 3, 12), dtype=np.float32)
    assert np.array_equal(policy.act(observations, pursuers, evader, config), encircle(pursuers, evader, config))
    learned = run_episodes(policy, config, n_episodes=6, seed=3)
    scripted = run_episodes(ScriptedPursuerPolicy("encircle"), config, n_episodes=6, seed=3)
    assert np.array_equal(learned.captured, scripted.captured)
    assert np.array_equal(learned.steps, scripted.steps)
    (tmp_path / "config.yml").unlink()  # without its config a zip that records nothing is driven by its actions
    alone = load_pursuer_policy(tmp_path / "best_model.zip")
    assert alone.base_policy is None
    assert np.array_equal(alone.act(observations, pursuers, evader, config), np.zeros((1, 3)))
    with pytest.raises(ValueError, match="unknown base_policy 'spiral'"):
        ModelPursuerPolicy(model.policy, base_policy="spiral")


def test_a_residual_zip_handed_over_alone_is_driven_with_the_base_it_records(tmp_path):
    """``sb3-maddpg train`` records the scenario on the model (``record_scenario``); SB3 saves it into the zip's
    JSON data, so the zip alone (no config.yml) is read with its observation, reward and base, checkpoints
    included, and ``MADDPG.load`` restores it; a garbled record is refused naming the zip."""
    from sb3_maddpg import MADDPG
    from sb3_maddpg.application.policies import recorded_scenario
    from sb3_maddpg.application.training import TrainOptions, start_training

    entry = {
        "n_timesteps": 300,
        "policy": "MlpPolicy",
        "n_envs": 2,
        "learning_starts": 100,
        "batch_size": 16,
        "policy_kwargs": "dict(net_arch=[8], share_actor=True, append_agent_id=False)",
        "env_kwargs": {"observation": "neighbours", "base_policy": "encircle_soft", "observe_base": True},
    }
    (tmp_path / "run.yml").write_text(json.dumps({"PursuitEvasion-Encircle-C3-v0": entry}))
    start_training(TrainOptions(config=tmp_path / "run.yml", run_dir=tmp_path / "run", eval_freq=0, verbose=0))
    (tmp_path / "alone").mkdir()
    alone_zip = tmp_path / "alone" / "model.zip"
    alone_zip.write_bytes((tmp_path / "run" / "final_model.zip").read_bytes())
    policy = load_pursuer_policy(alone_zip)
    assert (policy.observation, policy.reward, policy.base_policy, policy.observe_base) == (
        "neighbours",
        "encircle",
        "encircle_soft",
        True,
    )
    expected = load_pursuer_policy(tmp_path / "run" / "final_model.zip")  # through config.yml: the same reading
    assert (expected.base_policy, expected.observe_base) == ("encircle_soft", True)
    config = make_config(3, max_steps=200)
    a = run_episodes(policy, config, n_episodes=4, seed=5)
    b = run_episodes(expected, config, n_episodes=4, seed=5)
    assert np.array_equal(a.captured, b.captured) and np.array_equal(a.steps, b.steps)
    assert MADDPG.load(alone_zip).pursuit_evasion_scenario["base_policy"] == "encircle_soft"

    # a record that is not a JSON object, or names a base that does not exist, is refused (naming the zip) when no
    # config.yml stands beside it; a missing key is the env's default and a key of a later version is ignored
    good = recorded_scenario(alone_zip)._asdict()
    bad = tmp_path / "alone" / "bad.zip"
    for record, message in (
        (["encircle"], "must be a JSON object with keys .* got list"),
        ({**good, "base_policy": "spiral"}, "unknown base_policy 'spiral'"),
    ):
        _rewrite_record(alone_zip, bad, record)
        with pytest.raises(ConfigError, match=f"bad.zip.*{message}"):
            load_pursuer_policy(bad)
    _rewrite_record(alone_zip, bad, {"observation": "neighbours", "base_policy": "encircle", "added_later": 1})
    assert recorded_scenario(bad) == ("neighbours", "encircle", "encircle", False)
    # beside a config.yml that disagrees, config.yml wins with a warning
    beside = tmp_path / "run" / "final_model.zip"
    _rewrite_record(beside, beside, {**good, "base_policy": "encircle"})
    with pytest.warns(UserWarning, match="records .*'base_policy': 'encircle'.* but .*config.yml beside it says"):
        assert load_pursuer_policy(beside).base_policy == "encircle_soft"


def _rewrite_record(source, target, record) -> None:
    """A copy of the model zip ``source`` at ``target`` whose scenario record is ``record``."""
    import zipfile

    from sb3_maddpg.application.policies import SCENARIO_ATTRIBUTE

    with zipfile.ZipFile(source) as archive:
        members = {name: archive.read(name) for name in archive.namelist()}
    data = json.loads(members["data"])
    data[SCENARIO_ATTRIBUTE] = record
    members["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(target, "w") as archive:
        for name, raw in members.items():
            archive.writestr(name, raw)


def test_the_training_evaluation_drives_a_residual_model_with_its_base(tmp_path):
    """The periodic evaluation of a run whose env has a base policy scores the actions added to the base, as the
    training env steps them (a zero actor then captures exactly as the scripted encircler); a run without one
    scores the actions alone."""
    from sb3_maddpg.application.training import _callback_classes

    env = PursuitEvasionVecEnv(n_envs=1, condition=3, observation="neighbours", base_policy="encircle")
    model = _zero_actor_model(env)
    model._setup_learn(10)  # the logger and episode buffers that learn() gives the callbacks
    _, eval_class, _ = _callback_classes()
    config = make_config(3, max_steps=300)
    plain = _zero_actor_model(PursuitEvasionVecEnv(n_envs=1, condition=3, observation="neighbours"))
    plain._setup_learn(10)
    for trained, expected in ((model, ScriptedPursuerPolicy("encircle")), (plain, None)):
        callback = eval_class(tmp_path, {3: config}, "encircle", "voronoi", 1, 6, 3)
        callback.init_callback(trained)
        result = callback.evaluate()[3]
        if expected is not None:
            scripted = run_episodes(expected, config, n_episodes=6, seed=3)
            assert result.n_captured == int(scripted.captured.sum()) > 0
        else:  # zero turns: the pursuers drive straight, and the comparison above can fail
            scripted = run_episodes(ScriptedPursuerPolicy("encircle"), config, n_episodes=6, seed=3)
            assert result.n_captured < int(scripted.captured.sum())


def test_observe_base_appends_the_base_turn_the_next_step_starts_from():
    config = make_config(3)
    simulator = PursuitEvasionSimulator(
        config, n_arenas=4, observation="neighbours", base_policy="encircle", observe_base=True
    )
    simulator.reset_arenas(range(4), [episode_rng(0, k) for k in range(4)])
    obs = simulator.observe()
    assert obs.shape == (4, 3, 13) and simulator.obs_dim == 13
    assert (simulator.obs_low[:, -1] == -1).all() and (simulator.obs_high[:, -1] == 1).all()
    base = encircle(simulator.pursuers, simulator.evader, config)
    np.testing.assert_allclose(obs[..., -1], base.astype(np.float32))
    plain = PursuitEvasionSimulator(config, n_arenas=4, observation="neighbours")
    plain.pursuers, plain.evader = simulator.pursuers.copy(), simulator.evader.copy()
    np.testing.assert_array_equal(obs[..., :-1], plain.observe())
    with pytest.raises(ValueError, match="observe_base must be a bool, and True only with a base_policy; got True"):
        PursuitEvasionSimulator(config, observe_base=True)
    with pytest.raises(ConfigError, match=r"env_kwargs: observe_base must be a bool, and True only with a base_polic"):
        validate_env_kwargs("PursuitEvasion-Encircle-C3-v0", {"observe_base": True}, "run.yml")
    with pytest.raises(ConfigError, match=r"env_kwargs: observe_base .* got 'yes'"):
        validate_env_kwargs("PursuitEvasion-Encircle-C3-v0", {"base_policy": "encircle", "observe_base": "yes"}, "r")


def test_a_model_that_observes_its_base_reads_the_base_turn_everywhere(tmp_path):
    """The actors of an ``observe_base`` run read 13 values ("neighbours" plus the base turn): ``load`` (from the
    run's config), the periodic evaluation and the deploy callback append the base turn, and a zero actor then
    drives as the encircler."""
    from sb3_maddpg.application.training import _callback_classes

    env = PursuitEvasionVecEnv(
        n_envs=1, condition=3, observation="neighbours", base_policy="encircle", observe_base=True
    )
    model = _zero_actor_model(env)
    assert model.observation_space.shape == (3, 13)
    model.save(tmp_path / "best_model.zip")
    env_kwargs = {"observation": "neighbours", "base_policy": "encircle", "observe_base": True}
    (tmp_path / "config.yml").write_text(json.dumps({"PursuitEvasion-Encircle-C3-v0": {"env_kwargs": env_kwargs}}))
    policy = load_pursuer_policy(tmp_path / "best_model.zip")
    assert (policy.observation, policy.base_policy, policy.observe_base) == ("neighbours", "encircle", True)
    config = make_config(3, max_steps=300)
    learned = run_episodes(policy, config, n_episodes=6, seed=3)  # 12-value observations, the policy adds the 13th
    scripted = run_episodes(ScriptedPursuerPolicy("encircle"), config, n_episodes=6, seed=3)
    assert np.array_equal(learned.steps, scripted.steps) and np.array_equal(learned.captured, scripted.captured)
    model._setup_learn(10)
    _, eval_class, _ = _callback_classes()
    callback = eval_class(tmp_path, {3: config}, "encircle", "voronoi", 1, 6, 3)
    callback.init_callback(model)
    assert callback.evaluate()[3].n_captured == int(scripted.captured.sum())
    with pytest.raises(ValueError, match="observation 'paper' plus the base turn has 12 values per pursuer"):
        ModelPursuerPolicy(model.policy, observation="paper", base_policy="encircle", observe_base=True)
    with pytest.raises(ValueError, match="observe_base must be a bool, and True only with a base_policy"):
        ModelPursuerPolicy(model.policy, observe_base=True)


@pytest.mark.parametrize("observe_base", [False, True])
def test_a_trained_residual_drives_the_same_in_evaluation_as_in_its_training_env(observe_base):
    """The training side (the simulator adds the base in ``step`` and, with ``observe_base``, appends the base turn
    in ``observe``) and the evaluation side (``ModelPursuerPolicy.act`` does both) give the same episodes, from
    the same starts, for an actor with random weights (whose residual is not zero)."""
    env = PursuitEvasionVecEnv(
        n_envs=1, condition=3, observation="neighbours", base_policy="encircle", observe_base=observe_base
    )
    from sb3_maddpg import MADDPG

    model = MADDPG("MlpPolicy", env, buffer_size=10, policy_kwargs={"net_arch": [16]}, seed=4)
    config = make_config(3, max_steps=400)
    simulator = PursuitEvasionSimulator(
        config, n_arenas=6, observation="neighbours", base_policy="encircle", observe_base=observe_base
    )
    simulator.reset_arenas(range(6), [episode_rng(5, k) for k in range(6)])
    captured_at = np.full(6, -1)
    observations = simulator.observe()
    for step in range(config.max_steps):
        actions, _ = model.policy.predict(observations, deterministic=True)
        result = simulator.step(np.asarray(actions).reshape(6, 3))
        observations = result.observations
        captured_at[result.terminated & (captured_at < 0)] = step + 1
        simulator.captured[:] = False
        if np.all(captured_at >= 0):
            break
    policy = ModelPursuerPolicy(model.policy, base_policy="encircle", observe_base=observe_base)
    evaluated = run_episodes(policy, config, n_episodes=6, seed=5)
    assert np.array_equal(evaluated.captured, captured_at >= 0)
    assert np.array_equal(evaluated.steps[evaluated.captured], captured_at[captured_at >= 0])
    scripted = run_episodes(ScriptedPursuerPolicy("encircle"), config, n_episodes=6, seed=5)
    assert not np.array_equal(scripted.steps, evaluated.steps)  # the residual is not zero: the test can fail
