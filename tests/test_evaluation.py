"""The paper's evaluation protocol: statistics, batching, policies (scripted and learned) and the table."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from pursuit_evasion import PursuitEvasionEnv, PursuitEvasionVecEnv, make_config
from pursuit_evasion.core import sample_start
from pursuit_evasion.observations import (
    N_INDEPENDENT_OBSERVATIONS,
    OBSERVATION_KINDS,
    observation_dim,
    observe,
    same_observation,
)
from sb3_maddpg.application.evaluation import (
    EpisodeOutcomes,
    episode_rng,
    evaluate_conditions,
    evaluate_policy_on_condition,
    format_turn_rate,
    results_json,
    results_markdown,
    run_episodes,
    summarize,
    wilson_interval,
)
from sb3_maddpg.application.policies import (
    ModelPursuerPolicy,
    ScriptedPursuerPolicy,
    decode_poses,
    infer_observation_kind,
    load_pursuer_policy,
)


class CirclingPolicy:
    """Every pursuer turns left at full rate forever (never captures a distant evader)."""

    name = "circling"
    observation = None

    def act(self, observations, pursuer_poses, evader_pose, config):
        return np.ones(pursuer_poses.shape[:2])


def test_wilson_interval_matches_published_values():
    assert wilson_interval(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)
    assert wilson_interval(10, 10) == pytest.approx((0.7225, 1.0), abs=1e-4)
    assert wilson_interval(0, 10)[0] == 0.0 and wilson_interval(10, 10)[1] == 1.0
    low, high = wilson_interval(466, 500)  # the paper's 93.2% in condition 3
    assert low < 0.932 < high and high - low < 0.05
    with pytest.raises(ValueError, match="trials must be > 0"):
        wilson_interval(0, 0)
    with pytest.raises(ValueError, match=r"successes must be in \[0, trials=3\]"):
        wilson_interval(4, 3)


def test_timeouts_are_failures_and_left_out_of_the_times():
    config = make_config(1)
    outcomes = EpisodeOutcomes(
        captured=np.array([True, False, True, False]),
        steps=np.array([10, 2500, 50, 2500]),
        returns=np.array([1.0, -2.0, 3.0, -4.0]),
        dt=0.1,
    )
    row = summarize(outcomes, config, "p", 1, "encircle", "voronoi", 0)
    assert (row.n_episodes, row.n_captured, row.n_timeouts) == (4, 2, 2)
    assert row.capture_rate == 0.5
    assert row.mean_time_to_capture_s == pytest.approx(3.0)
    assert row.median_time_to_capture_s == pytest.approx(3.0)
    assert row.mean_return == pytest.approx(-0.5)
    assert row.capture_rate_ci95 == pytest.approx(list(wilson_interval(2, 4)))
    never = summarize(
        EpisodeOutcomes(np.zeros(3, bool), np.full(3, 2500), np.zeros(3), 0.1), config, "p", 1, "encircle", "x", 0
    )
    assert never.mean_time_to_capture_s is None and never.median_time_to_capture_s is None


def test_batched_episodes_match_single_env_episodes():
    """The batched runner (with finished arenas dropped) gives exactly the episodes of the Gymnasium env."""
    config = make_config(2, max_steps=150)
    policy = ScriptedPursuerPolicy("pure_pursuit")
    batched = run_episodes(policy, config, "encircle", "voronoi", n_episodes=5, seed=4, max_batch=3)
    assert 0 < np.count_nonzero(batched.captured) < 5  # both endings occur
    for k in range(5):
        pursuers, evader = sample_start(episode_rng(4, k), config)
        env = PursuitEvasionEnv(condition=2, max_steps=150)
        env.reset(seed=0, options={"pursuers": pursuers, "evader": evader})
        steps, ret, done = 0, 0.0, False
        while not done:
            sim = env.unwrapped.simulator
            action = policy.act(None, sim.pursuers, sim.evader, config)[0]
            _, reward, terminated, truncated, _ = env.step(action)
            steps, ret, done = steps + 1, ret + reward, terminated or truncated
        assert (bool(terminated), steps) == (bool(batched.captured[k]), int(batched.steps[k]))
        assert ret == pytest.approx(batched.returns[k], rel=1e-5)


def test_runs_are_deterministic_and_paired_across_policies():
    config = make_config(1, max_steps=60)
    a = run_episodes(ScriptedPursuerPolicy("encircle"), config, n_episodes=5, seed=7, record=True)
    b = run_episodes(ScriptedPursuerPolicy("encircle"), config, n_episodes=5, seed=7, max_batch=2)
    c = run_episodes(CirclingPolicy(), config, n_episodes=5, seed=7, record=True)
    assert np.array_equal(a.steps, b.steps) and np.array_equal(a.captured, b.captured)
    for log_a, log_c in zip(a.logs, c.logs, strict=True):  # same starts for both policies
        assert np.array_equal(log_a["pursuer_poses"][0], log_c["pursuer_poses"][0])
        assert log_a["pursuer_poses"].shape[0] == len(log_a["evader_pose"]) == len(log_a["control_circle"])
    assert not np.any(c.captured) and np.all(c.steps == 60)
    assert [len(log["pursuer_poses"]) for log in a.logs] == (a.steps + 1).tolist()
    with pytest.raises(ValueError, match="n_episodes must be an int >= 1"):
        run_episodes(CirclingPolicy(), config, n_episodes=0)
    with pytest.raises(ValueError, match="seed must be an int >= 0"):
        run_episodes(CirclingPolicy(), config, seed=-1)


def test_stationary_target_is_always_caught():
    row = evaluate_policy_on_condition(
        ScriptedPursuerPolicy("pure_pursuit"), None, n_episodes=40, evader="static", evader_speed=0.0, max_steps=400
    )
    assert row.capture_rate == 1.0 and row.n_timeouts == 0
    assert 0 < row.mean_time_to_capture_s < 40.0


def test_protocol_uses_the_full_strength_evader():
    with pytest.raises(ValueError, match="full-strength evader"):
        evaluate_policy_on_condition(CirclingPolicy(), 1, n_episodes=1, evader_training_scale=0.5)
    row = evaluate_policy_on_condition(CirclingPolicy(), 3, n_episodes=2, max_steps=5)
    assert row.evader_max_turn_rate == pytest.approx(1.25 * math.pi) and row.evader_speed == 12.5
    with pytest.raises(ValueError, match=r"unknown evader 'fast'; expected one of"):
        evaluate_policy_on_condition(CirclingPolicy(), 1, evader="fast")
    with pytest.raises(ValueError, match=r"unknown condition 4; expected one of \[1, 2, 3\]"):
        evaluate_policy_on_condition(CirclingPolicy(), 4)


def test_markdown_table_is_shaped_like_table_3_and_json_round_trips():
    rows = evaluate_conditions([ScriptedPursuerPolicy("pure_pursuit")], (1, 2, 3), n_episodes=4, max_steps=50)
    table = results_markdown(rows).splitlines()
    assert table[0].startswith("| policy | C# | V_p (m/s) | ω_p (rad/s) | V_e (m/s) | ω_e (rad/s) | C_r (%) |")
    assert len(table) == 2 + 3
    assert "| 3 | 10.0 | 1.0π | 12.5 | 1.25π |" in table[4]
    assert [format_turn_rate(x * math.pi) for x in (1.0, 1.1, 1.25)] == ["1.0π", "1.1π", "1.25π"]
    data = json.loads(results_json(rows))
    assert [d["condition"] for d in data] == [1, 2, 3]
    assert data[0]["n_episodes"] == 4 and len(data[0]["episodes"]["captured"]) == 4
    assert "episodes" not in json.loads(results_json(rows, per_episode=False))[0]


def test_decode_poses_inverts_every_observation():
    config = make_config(1)
    rng = np.random.default_rng(0)
    pursuers = np.stack([sample_start(rng, config)[0] for _ in range(4)])
    evader = np.stack([sample_start(rng, config)[1] for _ in range(4)])
    for kind in OBSERVATION_KINDS:
        obs = observe(kind, pursuers, evader, config)
        assert same_observation(infer_observation_kind(obs.shape[2], 3), kind, 3)  # "neighbours" is "standard"
        p, e = decode_poses(obs, config)
        assert np.allclose(p, pursuers, atol=1e-4) and np.allclose(e, evader, atol=1e-4)
    five = make_config(1, n_pursuers=5)
    pursuers = np.stack([sample_start(rng, five)[0] for _ in range(4)])
    for kind in N_INDEPENDENT_OBSERVATIONS:
        assert infer_observation_kind(observation_dim(kind, 5), 5) == kind
        p, e = decode_poses(observe(kind, pursuers, evader, five), five)
        assert np.allclose(p, pursuers, atol=1e-4) and np.allclose(e, evader, atol=1e-4), kind
    with pytest.raises(ValueError, match="cannot tell the observation kind of size 7"):
        infer_observation_kind(7, 3)


@pytest.mark.filterwarnings("ignore:Evaluation environment is not wrapped with a ``Monitor``")
def test_scripted_policy_works_where_a_model_does():
    """SB3's evaluate_policy drives a scripted policy through its predict() on the SB3 VecEnv."""
    from stable_baselines3.common.evaluation import evaluate_policy

    env = PursuitEvasionVecEnv(n_envs=2, seed=0, condition=1, evader="static", evader_speed=0.0, max_steps=300)
    policy = ScriptedPursuerPolicy("pure_pursuit", env.config)
    obs = env.reset()
    action, _ = policy.predict(obs)
    assert action.shape == (2, 3)
    assert np.allclose(action, policy.act(obs, env.simulator.pursuers, env.simulator.evader, env.config), atol=1e-3)
    rewards, lengths = evaluate_policy(policy, env, n_eval_episodes=4, return_episode_rewards=True)
    assert len(lengths) == 4 and max(lengths) < 300


@pytest.fixture(scope="module")
def model_zips(tmp_path_factory):
    """Untrained MADDPG models (tiny networks) on both observations, saved as zips."""
    from sb3_maddpg import MADDPG

    folder = tmp_path_factory.mktemp("models")
    paths = {}
    for kind in ("encircle", "standard"):
        env = PursuitEvasionVecEnv(n_envs=1, seed=0, reward=kind)
        model = MADDPG("MlpPolicy", env, buffer_size=10, policy_kwargs={"net_arch": [8]}, seed=0)
        paths[kind] = folder / f"{kind}.zip"
        model.save(paths[kind])
    return paths


def test_learned_policy_is_evaluated_like_a_scripted_one(model_zips):
    policy = load_pursuer_policy(str(model_zips["encircle"]))
    assert isinstance(policy, ModelPursuerPolicy) and policy.observation == "paper"
    row = evaluate_policy_on_condition(policy, 1, n_episodes=6, max_steps=30)
    assert row.policy == "encircle" and row.n_episodes == 6 and row.reward == "encircle"
    standard = load_pursuer_policy(model_zips["standard"])
    assert standard.observation == "standard"
    assert evaluate_policy_on_condition(standard, 2, n_episodes=3, max_steps=10).reward == "standard"
    # A model reads its own observation whatever reward the returns are counted in.
    crossed = run_episodes(standard, make_config(1), reward="encircle", n_episodes=2, max_batch=1)
    assert crossed.captured.shape == (2,)
    # actor i sees only row i: changing another pursuer's row does not change pursuer 0's action
    obs = observe("paper", *(x[None] for x in sample_start(np.random.default_rng(1), make_config(1))), make_config(1))
    changed = obs.copy()
    changed[0, 1] += 0.3
    assert policy.act(obs, None, None, make_config(1))[0, 0] == policy.act(changed, None, None, make_config(1))[0, 0]


def test_missing_model_names_the_accepted_values(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"does not exist; give a .zip, a run directory, or a scripted policy"):
        load_pursuer_policy(str(tmp_path / "nope.zip"))
    with pytest.raises(FileNotFoundError, match=r"neither best_model.zip nor final_model.zip"):
        load_pursuer_policy(str(tmp_path))


def test_near_wall_capture_share_counts_captures_within_ten_metres_of_the_wall():
    outcomes = EpisodeOutcomes(
        captured=np.array([True, True, True, False, True]),
        steps=np.array([10, 20, 30, 2500, 40]),
        returns=np.zeros(5),
        dt=0.1,
        wall_distance=np.array([2.0, 9.99, 10.0, 1.0, 35.0]),  # the timeout near the wall does not count
    )
    row = summarize(outcomes, make_config(1), "p", 1, "encircle", "voronoi", 0)
    assert row.near_wall_capture_share == pytest.approx(2 / 4)
    assert row.episodes["wall_distance_m"] == [2.0, 9.99, 10.0, 1.0, 35.0]
    assert "| 50.0 |" in results_markdown([row])
    none = summarize(
        EpisodeOutcomes(np.zeros(2, bool), np.full(2, 9), np.zeros(2), 0.1), make_config(1), "p", 1, "encircle", "v", 0
    )
    assert none.near_wall_capture_share is None


@pytest.mark.parametrize("kind", N_INDEPENDENT_OBSERVATIONS)
def test_shared_actor_on_an_n_independent_observation_drives_any_number_of_pursuers(tmp_path, kind):
    from sb3_maddpg import MADDPG

    env = PursuitEvasionVecEnv(n_envs=1, seed=0, observation=kind)
    kwargs = {"net_arch": [8], "share_actor": True, "append_agent_id": False}
    MADDPG("MlpPolicy", env, buffer_size=10, policy_kwargs=kwargs, seed=0).save(tmp_path / "body.zip")
    policy = load_pursuer_policy(tmp_path / "body.zip")
    assert policy.observation == kind and policy.drives_any_number
    five = evaluate_policy_on_condition(policy, 3, n_episodes=2, max_steps=20, n_pursuers=5)
    assert five.n_episodes == 2
    # Each row gets the shared actor's action on that row alone: the 3-pursuer path agrees with it.
    obs = observe(kind, *(x[None] for x in sample_start(np.random.default_rng(2), make_config(1))), make_config(1))
    np.testing.assert_allclose(
        policy.act(obs, None, None, make_config(1)),
        policy.policy.agent_action(0, obs[0]).reshape(1, 3),
        atol=1e-6,
    )
    # A model with one actor per pursuer does not.
    MADDPG("MlpPolicy", env, buffer_size=10, policy_kwargs={"net_arch": [8]}, seed=0).save(tmp_path / "own.zip")
    with pytest.raises(ValueError, match="the model controls 3 pursuers, the scenario has 5"):
        evaluate_policy_on_condition(load_pursuer_policy(tmp_path / "own.zip"), 3, n_episodes=1, n_pursuers=5)


def test_a_shared_actor_trained_on_the_standard_observation_drives_any_number_through_neighbours(tmp_path):
    """With 3 pursuers "standard" and "neighbours" are the same values, so a shared actor without index trained on
    "standard" is read as "neighbours" and drives 5 pursuers; one actor per pursuer stays "standard" (3 only)."""
    from sb3_maddpg import MADDPG
    from sb3_maddpg.deploy.policies import make_policy

    env = PursuitEvasionVecEnv(n_envs=1, seed=0, reward="encircle", observation="standard")
    kwargs = {"net_arch": [8], "share_actor": True, "append_agent_id": False}
    MADDPG("MlpPolicy", env, buffer_size=10, policy_kwargs=kwargs, seed=0).save(tmp_path / "shared.zip")
    shared = load_pursuer_policy(tmp_path / "shared.zip")
    assert shared.observation == "neighbours" and shared.drives_any_number
    assert evaluate_policy_on_condition(shared, 3, n_episodes=2, max_steps=20, n_pursuers=5).n_episodes == 2
    assert make_policy(tmp_path / "shared.zip", None, "standard").observation == "neighbours"  # a fleet file's name
    with pytest.raises(ValueError, match="reads the 'neighbours' observation, not 'paper'"):
        make_policy(tmp_path / "shared.zip", None, "paper")
    with_id = {**kwargs, "append_agent_id": True}
    MADDPG("MlpPolicy", env, buffer_size=10, policy_kwargs=with_id, seed=0).save(tmp_path / "with_id.zip")
    assert load_pursuer_policy(tmp_path / "with_id.zip").observation == "standard"


def test_a_normalising_shared_actor_drives_only_its_trained_number_of_pursuers(tmp_path):
    """VecNormalize keeps statistics per trained pursuer (shape (3, obs_dim)): with another number of pursuers there
    is no row to normalise a pursuer with, so such a model is refused for it, before anything moves, naming why; it
    still drives 3."""
    from sb3_maddpg import MADDPG
    from sb3_maddpg.application.policies import ModelPursuerPolicy, ObservationNormalizer

    env = PursuitEvasionVecEnv(n_envs=1, seed=0, observation="neighbours")
    kwargs = {"net_arch": [8], "share_actor": True, "append_agent_id": False}
    model = MADDPG("MlpPolicy", env, buffer_size=10, policy_kwargs=kwargs, seed=0)
    normalizer = ObservationNormalizer(np.zeros((3, 12)), np.ones((3, 12)), 10.0, 1e-8)
    policy = ModelPursuerPolicy(model.policy, normalizer=normalizer)
    assert policy.drives_any_number
    with pytest.raises(ValueError, match=r"VecNormalize statistics of shape \(3, 12\).*drives 3 pursuers, not 5"):
        evaluate_policy_on_condition(policy, 3, n_episodes=1, max_steps=5, n_pursuers=5)
    assert evaluate_policy_on_condition(policy, 3, n_episodes=1, max_steps=5).n_episodes == 1
    assert evaluate_policy_on_condition(ModelPursuerPolicy(model.policy), 3, 1, max_steps=5, n_pursuers=5).n_episodes


def test_a_normalising_zip_handed_over_without_its_statistics_warns(tmp_path):
    """``sb3-maddpg train`` records in the zip that its env normalised the observations: handed over without a
    vecnormalize.pkl the zip loads with a warning that its actors read raw observations (before, nothing told); a
    run that does not normalise records so and loads silently."""
    import json
    import warnings

    from sb3_maddpg.application.training import TrainOptions, start_training

    entry = {
        "n_timesteps": 200,
        "policy": "MlpPolicy",
        "n_envs": 2,
        "learning_starts": 100,
        "batch_size": 16,
        "policy_kwargs": "dict(net_arch=[8])",
        "normalize": "dict(norm_obs=True, norm_reward=False)",
    }
    (tmp_path / "run.yml").write_text(json.dumps({"PursuitEvasion-Encircle-C1-v0": entry}))
    start_training(TrainOptions(config=tmp_path / "run.yml", run_dir=tmp_path / "run", eval_freq=0, verbose=0))
    from sb3_maddpg.application.policies import ObservationNormalizer

    run = tmp_path / "run"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # each of a run's models with its own statistics, read without unpickling (the used spaces' generators
        # pickle a SeedSequence): final_model.zip with vecnormalize_final.pkl, a checkpoint with
        # vecnormalize_<k>_steps.pkl (before, neither was found, and a vecnormalize.pkl was refused as untrusted)
        final = load_pursuer_policy(run / "final_model.zip")
        checkpoint = load_pursuer_policy(run / "checkpoints" / "model_200_steps.zip")
    np.testing.assert_array_equal(
        final.normalizer.mean, ObservationNormalizer.load(run / "vecnormalize_final.pkl").mean
    )
    own = ObservationNormalizer.load(run / "checkpoints" / "vecnormalize_200_steps.pkl")
    np.testing.assert_array_equal(checkpoint.normalizer.mean, own.mean)
    assert not np.array_equal(final.normalizer.mean, np.zeros_like(final.normalizer.mean))
    (tmp_path / "alone").mkdir()
    (tmp_path / "alone" / "model.zip").write_bytes((tmp_path / "run" / "final_model.zip").read_bytes())
    with pytest.warns(UserWarning, match=r"model\.zip was trained on normalised observations .* no vecnormalize\.pkl"):
        assert load_pursuer_policy(tmp_path / "alone" / "model.zip").normalizer is None
    entry["normalize"] = False
    (tmp_path / "plain.yml").write_text(json.dumps({"PursuitEvasion-Encircle-C1-v0": entry}))
    start_training(TrainOptions(config=tmp_path / "plain.yml", run_dir=tmp_path / "plain", eval_freq=0, verbose=0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert load_pursuer_policy(tmp_path / "plain" / "final_model.zip").normalizer is None


def test_a_subset_of_a_mixture_of_conditions_is_refused():
    """Arena b of a mixture runs condition b mod k: a subset would hand its arenas other conditions."""
    from pursuit_evasion.core import make_simulator
    from sb3_maddpg.application.evaluation import _subset

    mixed = make_simulator("3+1", n_arenas=4)
    with pytest.raises(ValueError, match=r"cannot take a subset of a simulator with a mixture of conditions \(3, 1\)"):
        _subset(mixed, np.array([True, False, True, True]))
    single = make_simulator(3, n_arenas=4)
    assert _subset(single, np.array([True, False, True, True])).n_arenas == 3


def test_a_model_is_read_with_the_observation_its_run_config_names(tmp_path):
    """The run's config.yml (beside the model, or above checkpoints/) names the observation the model was trained
    on: it is the one the model is read with, a kind of another size is refused naming the file, and without a
    config (or with one that is not a pursuit-evasion run's) the kind is told from the size."""
    from sb3_maddpg import MADDPG

    env = PursuitEvasionVecEnv(n_envs=1, seed=0, reward="standard")  # 12 values: "standard" by its size
    model = MADDPG("MlpPolicy", env, buffer_size=10, policy_kwargs={"net_arch": [8]}, seed=0)
    for folder in ("checkpoints", "exports"):
        (tmp_path / folder).mkdir()
        model.save(tmp_path / folder / "model.zip")
    model.save(tmp_path / "best_model.zip")
    checkpoint, beside, elsewhere = (
        tmp_path / "checkpoints/model.zip",
        tmp_path / "best_model.zip",
        tmp_path / "exports/model.zip",
    )

    def write_config(env_kwargs, env_id="PursuitEvasion-Encircle-C3-v0"):
        (tmp_path / "config.yml").write_text(json.dumps({env_id: {"n_timesteps": 10, "env_kwargs": env_kwargs}}))

    # "neighbours" has "standard"'s size with 3 pursuers: only the config can tell it
    write_config({"observation": "neighbours", "condition": "3+1+1"})
    assert load_pursuer_policy(checkpoint).observation == "neighbours"
    assert load_pursuer_policy(beside).observation == "neighbours"
    assert load_pursuer_policy(elsewhere).observation == "standard"  # a run's config is read above checkpoints/ only
    write_config({"reward": "standard"}, env_id="PursuitEvasion-v0")  # the reward's own observation
    assert load_pursuer_policy(beside).observation == "standard"
    write_config({"observation": "angular"})  # 19 values, the model reads 12
    with pytest.raises(ValueError, match=r"config\.yml \(the run of .*observation 'angular' has 19 values per pursuer"):
        load_pursuer_policy(checkpoint)
    write_config({})  # the Encircle id's reward comes with eq. 13 (11 values)
    with pytest.raises(ValueError, match="observation 'paper' has 11 values"):
        load_pursuer_policy(beside)
    write_config({"observation": "sideways"})
    with pytest.raises(ValueError, match=r"config\.yml: env_kwargs\.observation must be one of .*, got 'sideways'"):
        load_pursuer_policy(checkpoint)
    (tmp_path / "config.yml").write_text("PursuitEvasion-v0:\n  env_kwargs: [observation, neighbours]\n")
    with pytest.raises(ValueError, match=r"config\.yml: env_kwargs must be a mapping"):
        load_pursuer_policy(checkpoint)
    # not a pursuit-evasion run's config, or rl_zoo3's OrderedDict form: the size tells
    write_config({"observation": "neighbours"}, env_id="Pendulum-v1")
    assert load_pursuer_policy(checkpoint).observation == "standard"
    (tmp_path / "config.yml").write_text(
        "!!python/object/apply:collections.OrderedDict\n- - - env_kwargs\n    - observation: neighbours\n"
    )
    assert load_pursuer_policy(checkpoint).observation == "standard"
    (tmp_path / "config.yml").unlink()
    assert load_pursuer_policy(checkpoint).observation == "standard"


def test_a_models_returns_are_scored_with_the_reward_its_run_trained_with(tmp_path):
    """A model trained with the incircle reward on the standard observation (the study's configurations) is
    scored with the incircle reward, as its run's config.yml says; the registered id's reward counts (a
    ``PursuitEvasion-Standard-*`` id trains the standard reward), and without a config the observation decides."""
    from sb3_maddpg import MADDPG
    from sb3_maddpg.application.evaluation import default_reward

    env = PursuitEvasionVecEnv(n_envs=1, seed=0, reward="standard")
    model = MADDPG("MlpPolicy", env, buffer_size=10, policy_kwargs={"net_arch": [8]}, seed=0)
    model.save(tmp_path / "best_model.zip")
    config_file = tmp_path / "config.yml"

    config_file.write_text(json.dumps({"PursuitEvasion-Encircle-C3-v0": {"env_kwargs": {"observation": "standard"}}}))
    trained_incircle = load_pursuer_policy(tmp_path / "best_model.zip")
    assert (trained_incircle.observation, trained_incircle.reward) == ("standard", "encircle")
    assert default_reward(trained_incircle) == "encircle"
    row = evaluate_policy_on_condition(trained_incircle, condition=3, n_episodes=2, max_steps=20)
    assert row.reward == "encircle"
    incircle_return = row.mean_return
    config_file.write_text(json.dumps({"PursuitEvasion-Standard-C3-v0": {"env_kwargs": {}}}))
    trained_standard = load_pursuer_policy(tmp_path / "best_model.zip")
    assert trained_standard.reward == "standard"
    row = evaluate_policy_on_condition(trained_standard, condition=3, n_episodes=2, max_steps=20)
    assert row.reward == "standard"
    assert row.mean_return != incircle_return  # the same episodes, another reward
    config_file.unlink()
    assert load_pursuer_policy(tmp_path / "best_model.zip").reward is None
    assert default_reward(load_pursuer_policy(tmp_path / "best_model.zip")) == "standard"  # by the observation
    with pytest.raises(ValueError, match="unknown reward 'incircle'"):
        ModelPursuerPolicy(model.policy, reward="incircle")
