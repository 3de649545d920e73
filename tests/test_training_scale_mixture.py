"""A training scale per entry of a mixture of conditions (``evader_training_scale: "0.5+1+1"`` beside ``condition:
"3+1+1"``): each arena's evader turn rate, the trajectories against envs built at one scale, the curriculum's
setter, and the one-line errors of every front and of the YAML."""

from __future__ import annotations

import numpy as np
import pytest

from pursuit_evasion import PursuitEvasionVecEnv
from pursuit_evasion.config import CONDITIONS, parse_training_scales
from pursuit_evasion.env import PursuitEvasionEnv
from pursuit_evasion.parallel_env import PursuitEvasionParallelEnv
from sb3_maddpg.application.run_config import ConfigError, validate_env_kwargs


@pytest.mark.parametrize("scales", ["0.5+1+1", [0.5, 1, 1], (0.5, 1.0, 1.0)])
def test_each_arena_turns_at_its_entrys_scale(scales):
    env = PursuitEvasionVecEnv(n_envs=6, condition="3+1+1", evader_training_scale=scales)
    turn = [0.5 * CONDITIONS[3][1], CONDITIONS[1][1], CONDITIONS[1][1]] * 2
    np.testing.assert_allclose(env.simulator.evader_ctx.max_turn_rate, turn)
    np.testing.assert_allclose(env.simulator.evader_ctx.speed, [CONDITIONS[c][0] for c in (3, 1, 1) * 2])
    # the scenario a run is evaluated in is the first entry's: condition 3, its scale 0.5
    assert env.config.evader_training_scale == 0.5 and env.config.evader_speed == CONDITIONS[3][0]


def test_one_scale_beside_a_mixture_is_what_it_was():
    single = PursuitEvasionVecEnv(n_envs=3, condition="3+1+1", evader_training_scale=0.5)
    listed = PursuitEvasionVecEnv(n_envs=3, condition="3+1+1", evader_training_scale="0.5+0.5+0.5")
    np.testing.assert_array_equal(single.simulator.evader_ctx.max_turn_rate, listed.simulator.evader_ctx.max_turn_rate)
    assert single.simulator.training_scales is None


def test_every_arena_runs_as_an_env_built_at_its_condition_and_scale():
    mixed = PursuitEvasionVecEnv(n_envs=3, seed=3, condition="3+1+1", evader_training_scale="0.5+1+0.7")
    alone = [
        PursuitEvasionVecEnv(n_envs=1, seed=3 + b, condition=condition, evader_training_scale=scale)
        for b, (condition, scale) in enumerate([(3, 0.5), (1, 1.0), (1, 0.7)])
    ]
    first = mixed.reset()
    for b, env in enumerate(alone):
        np.testing.assert_array_equal(env.reset()[0], first[b])
    actions = np.random.default_rng(0).uniform(-1, 1, (40, 3, 3))
    for action in actions:
        observations = mixed.step(action)[0]
        for b, env in enumerate(alone):
            np.testing.assert_array_equal(env.step(action[b : b + 1])[0][0], observations[b])
    # the evaders really differ: condition 3 at 50% and condition 1 at 70% are not the same evader
    assert not np.allclose(mixed.simulator.evader_ctx.max_turn_rate[1], mixed.simulator.evader_ctx.max_turn_rate[2])


def test_the_curriculum_setter_replaces_the_mixture_in_every_arena():
    env = PursuitEvasionVecEnv(n_envs=3, condition="3+1+1", evader_training_scale="0.5+1+1")
    env.env_method("set_evader_training_scale", 0.8)
    np.testing.assert_allclose(env.simulator.evader_ctx.max_turn_rate, [0.8 * CONDITIONS[c][1] for c in (3, 1, 1)])
    assert env.simulator.training_scales is None and env.config.evader_training_scale == 0.8


@pytest.mark.parametrize(
    "make_env",
    [
        lambda **kw: PursuitEvasionVecEnv(n_envs=3, **kw),
        lambda **kw: PursuitEvasionEnv(**kw),
        lambda **kw: PursuitEvasionParallelEnv(**kw),
    ],
    ids=["vec_env", "gymnasium", "pettingzoo"],
)
@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"condition": 3, "evader_training_scale": "0.5+1"}, r"'0.5\+1' has 2 entries.*got condition '3'"),
        ({"condition": "3+1+1", "evader_training_scale": "0.5+1"}, r"'0.5\+1' has 2 entries.*got condition '3\+1\+1'"),
        ({"condition": "3+1+1", "evader_training_scale": "0.5+1.5+1"}, r"must be in \(0, 1\].*got '0.5\+1.5\+1'"),
        ({"condition": "3+1+1", "evader_training_scale": [0.5, True, 1]}, r"must be in \(0, 1\].*got \[0.5, True, 1\]"),
        ({"condition": "3+1+1", "evader_training_scale": "0.5+nan+1"}, r"must be in \(0, 1\].*got '0.5\+nan\+1'"),
        ({"condition": "3+1+1", "evader_training_scale": "half"}, r"must be in \(0, 1\].*got 'half'"),
    ],
)
def test_a_bad_mixture_of_scales_is_one_line_naming_it(make_env, kwargs, message):
    with pytest.raises(ValueError, match=message) as info:
        make_env(**kwargs)
    assert "\n" not in str(info.value)


def test_the_yaml_validation_takes_the_mixture_and_refuses_a_bad_one():
    config = validate_env_kwargs(
        "PursuitEvasion-Encircle-C3-v0", {"condition": "3+1+1", "evader_training_scale": "0.5+1+1"}, "f.yml"
    )
    assert config.evader_training_scale == 0.5 and config.evader_speed == CONDITIONS[3][0]
    with pytest.raises(ConfigError, match=r"^f.yml: env_kwargs: evader_training_scale '0.5\+1' has 2 entries"):
        validate_env_kwargs(
            "PursuitEvasion-Encircle-C3-v0", {"condition": "3+1+1", "evader_training_scale": "0.5+1"}, "f.yml"
        )


def test_parse_training_scales_reads_every_form():
    assert parse_training_scales(0.5, None) == (0.5,)
    assert parse_training_scales(1, (3,)) == (1.0,)
    assert parse_training_scales("0.5+1+1", (3, 1, 1)) == (0.5, 1.0, 1.0)
    assert parse_training_scales([0.25, 1], (3, 1)) == (0.25, 1.0)


def test_an_evader_mixture_must_meet_every_condition_at_its_scale():
    # arena b: evader b mod 2, entry b mod 4: voronoi only meets entries 0 and 2 (both at 0.5), flee 1 and 3 (1.0)
    with pytest.raises(ValueError, match=r"never run voronoi with condition 3 at scale 1, .*flee with condition 3 at"):
        PursuitEvasionVecEnv(n_envs=4, condition="3+3+1+1", evader="voronoi+flee", evader_training_scale="0.5+1+0.5+1")
    # the same sizes without the scales meet every condition
    PursuitEvasionVecEnv(n_envs=4, condition="3+3+1+1", evader="voronoi+flee")


def test_a_curriculum_beside_a_mixture_of_scales_is_refused_by_the_yaml_validation():
    from sb3_maddpg.application.run_config import validate_entry

    entry = {
        "n_timesteps": 1000,
        "n_envs": 3,
        "env_kwargs": {"condition": "3+1+1", "evader_training_scale": "0.5+1+1"},
        "callback": [{"sb3_maddpg.application.curriculum.EvaderCurriculumCallback": {"start_step": 0, "end_step": 10}}],
    }
    with pytest.raises(ConfigError, match=r"EvaderCurriculumCallback sets one evader_training_scale in every arena"):
        validate_entry("PursuitEvasion-Encircle-C3-v0", entry)
    validate_entry("PursuitEvasion-Encircle-C3-v0", {**entry, "env_kwargs": {"condition": "3+1+1"}})


def test_numpy_scales_are_read_as_numbers():
    assert parse_training_scales(np.array([0.5, 1.0, 1.0]), (3, 1, 1)) == (0.5, 1.0, 1.0)
    assert parse_training_scales(np.float64(0.5), None) == (0.5,)
