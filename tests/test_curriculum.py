"""The evader-strength curriculum: the simulator's scale setter on every front, the schedule, the callback inside
``model.learn`` and a resumed run, and the YAML ``callback`` key."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from stable_baselines3.common.callbacks import BaseCallback

from pursuit_evasion import PursuitEvasionVecEnv
from pursuit_evasion.config import CONDITIONS
from pursuit_evasion.env import PursuitEvasionEnv
from pursuit_evasion.parallel_env import PursuitEvasionParallelEnv
from sb3_maddpg import MADDPG
from sb3_maddpg.application.curriculum import EvaderCurriculumCallback, EvaderScaleSchedule
from sb3_maddpg.application.run_config import ConfigError, build_callbacks, validate_entry
from sb3_maddpg.cli import main

CALLBACK = "sb3_maddpg.application.curriculum.EvaderCurriculumCallback"


@pytest.mark.parametrize(
    "make_env",
    [
        lambda: PursuitEvasionVecEnv(n_envs=2, condition=2, evader_training_scale=0.5),
        lambda: PursuitEvasionEnv(condition=2, evader_training_scale=0.5),
        lambda: PursuitEvasionParallelEnv(condition=2, evader_training_scale=0.5),
    ],
    ids=["vec_env", "gymnasium", "pettingzoo"],
)
def test_every_front_changes_the_evaders_turn_rate_and_its_config(make_env):
    env = make_env()
    full_turn = CONDITIONS[2][1]
    assert env.simulator.evader_ctx.max_turn_rate == pytest.approx(0.5 * full_turn)
    env.set_evader_training_scale(0.8)
    assert env.config.evader_training_scale == 0.8 and env.config.evader_turn_rate == pytest.approx(0.8 * full_turn)
    assert env.simulator.evader_ctx.max_turn_rate == pytest.approx(0.8 * full_turn)
    with pytest.raises(ValueError, match=r"evader_training_scale must be in \(0, 1\], got 1.5"):
        env.set_evader_training_scale(1.5)
    assert env.config.evader_training_scale == 0.8  # a refused value changes nothing


def test_a_mixture_of_conditions_scales_each_arenas_own_turn_rate():
    env = PursuitEvasionVecEnv(n_envs=3, condition="3+1", evader_training_scale=0.5)
    env.env_method("set_evader_training_scale", 0.75)
    turn = [CONDITIONS[c][1] for c in (3, 1, 3)]
    np.testing.assert_allclose(env.simulator.evader_ctx.max_turn_rate, 0.75 * np.array(turn))
    np.testing.assert_allclose(env.simulator.evader_ctx.speed, [CONDITIONS[c][0] for c in (3, 1, 3)])
    with pytest.raises(ValueError, match=r"every arena at once, got indices=\[0\]"):
        env.env_method("set_evader_training_scale", 0.9, indices=[0])


def test_the_scaled_evader_turns_exactly_as_one_built_at_that_scale():
    stepped = PursuitEvasionVecEnv(n_envs=2, seed=3, condition=1, evader_training_scale=0.5)
    built = PursuitEvasionVecEnv(n_envs=2, seed=3, condition=1, evader_training_scale=0.7)
    stepped.reset(), built.reset()
    stepped.set_evader_training_scale(0.7)
    actions = np.random.default_rng(0).uniform(-1, 1, (30, 2, 3))
    for action in actions:
        a, b = stepped.step(action)[0], built.step(action)[0]
        np.testing.assert_array_equal(a, b)


def test_schedule_holds_ramps_and_holds():
    schedule = EvaderScaleSchedule(start_scale=0.5, end_scale=1.0, start_step=100, end_step=300)
    assert [schedule(t) for t in (0, 100, 200, 300, 10_000)] == [0.5, 0.5, 0.75, 1.0, 1.0]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"start_scale": 1.5}, r"start_scale: Input should be less than or equal to 1, got 1.5$"),
        ({"end_scale": 0}, r"end_scale: Input should be greater than 0, got 0$"),
        ({"start_scale": True}, r"start_scale: Input should be a valid number, got True$"),
        ({"end_scale": "0.5"}, r"end_scale: Input should be a valid number, got '0.5'$"),
        ({"start_step": -1}, r"start_step: Input should be greater than or equal to 0, got -1$"),
        ({"end_step": 2.5}, r"end_step: Input should be a valid integer, got 2.5$"),
        (
            {"start_step": 10, "end_step": 10},
            r"EvaderCurriculumCallback end_step \(10\) must be greater than start_step \(10\)$",
        ),
    ],
)
def test_bad_curriculum_values_are_one_line_errors_naming_them(kwargs, message):
    with pytest.raises(ValueError, match=message) as error:
        EvaderCurriculumCallback(**{"start_step": 0, "end_step": 10, **kwargs})
    assert "\n" not in str(error.value)


class _RecordTurnRate(BaseCallback):
    """The training evader's turn rate at the start of training and after every step (placed after the curriculum
    in the callback list, it sees what the curriculum set)."""

    def __init__(self) -> None:
        super().__init__()
        self.at_start: float | None = None
        self.turn_rates: list[tuple[int, float]] = []

    def _rate(self) -> float:
        return float(self.training_env.get_attr("simulator")[0].evader_ctx.max_turn_rate)

    def _on_training_start(self) -> None:
        self.at_start = self._rate()

    def _on_step(self) -> bool:
        self.turn_rates.append((self.num_timesteps, self._rate()))
        return True


def test_the_callback_moves_the_training_evader_during_learn_and_after_a_resume():
    env = PursuitEvasionVecEnv(n_envs=4, seed=0, condition=1, evader_training_scale=0.5, max_steps=30)
    model = MADDPG("MlpPolicy", env, learning_starts=40, batch_size=16, policy_kwargs={"net_arch": [8]}, seed=0)
    curriculum = EvaderCurriculumCallback(start_scale=0.5, end_scale=1.0, start_step=40, end_step=120)
    record = _RecordTurnRate()
    model.learn(80, callback=[curriculum, record])
    full_turn = CONDITIONS[1][1]
    for steps, rate in record.turn_rates:
        assert rate == pytest.approx(curriculum.schedule(steps) * full_turn)
    assert record.at_start == record.turn_rates[0][1] == pytest.approx(0.5 * full_turn)
    assert record.turn_rates[-1][1] == pytest.approx(0.75 * full_turn)

    # a resumed run (a new callback, the model's step count, an env built at the YAML's 0.5) starts where the
    # schedule says, before its first step, not at start_scale
    env.set_evader_training_scale(0.5)
    resumed = EvaderCurriculumCallback(start_scale=0.5, end_scale=1.0, start_step=40, end_step=120)
    record = _RecordTurnRate()
    model.learn(80, callback=[resumed, record], reset_num_timesteps=False)
    assert record.at_start == pytest.approx(curriculum.schedule(80) * full_turn) == pytest.approx(0.75 * full_turn)
    assert record.turn_rates[-1] == (160, pytest.approx(full_turn))
    assert env.config.evader_training_scale == 1.0

    # the same callback again on a fresh env: past end_step, but the new env still gets the end scale
    fresh = PursuitEvasionVecEnv(n_envs=4, seed=1, condition=1, evader_training_scale=0.5, max_steps=30)
    model.set_env(fresh)
    model.learn(8, callback=[resumed], reset_num_timesteps=False)
    assert fresh.config.evader_training_scale == 1.0


def test_an_env_scale_other_than_the_start_scale_is_warned_about():
    env = PursuitEvasionVecEnv(n_envs=2, seed=0, condition=1, evader_training_scale=1.0, max_steps=30)
    model = MADDPG("MlpPolicy", env, learning_starts=40, batch_size=16, policy_kwargs={"net_arch": [8]}, seed=0)
    with pytest.warns(UserWarning, match=r"evader_training_scale 1.0 is not the curriculum's start_scale 0.5"):
        model.learn(4, callback=EvaderCurriculumCallback(start_step=100, end_step=200))
    assert env.config.evader_training_scale == 0.5


def test_yaml_callback_key_builds_the_curriculum_and_validation_refuses_bad_values():
    kwargs = {"start_scale": 0.5, "end_scale": 1.0, "start_step": 1000, "end_step": 2000}
    entry = {"n_timesteps": 100, "policy": "MlpPolicy", "callback": [{CALLBACK: kwargs}]}
    validate_entry("PursuitEvasion-Encircle-C3-v0", entry)
    (callback,) = build_callbacks(entry["callback"])
    assert isinstance(callback, EvaderCurriculumCallback) and callback.schedule(1500) == 0.75
    # validation (what `train --dry-run` and `train` run before making the run directory) builds the callback
    bad = {**entry, "callback": [{CALLBACK: {**kwargs, "start_scale": 2}}]}
    with pytest.raises(ConfigError, match=r"callback '.*EvaderCurriculumCallback': .*start_scale: Input.*, got 2"):
        validate_entry("PursuitEvasion-Encircle-C3-v0", bad)
    missing = {**entry, "callback": [{CALLBACK: {"start_scale": 0.5}}]}
    with pytest.raises(ConfigError, match=r"does not take \{'start_scale': 0.5\}"):
        validate_entry("PursuitEvasion-Encircle-C3-v0", missing)


def test_a_bad_curriculum_fails_before_the_run_directory_is_made(tmp_path: Path, capsys):
    config = {
        "PursuitEvasion-Encircle-C1-v0": {
            "n_timesteps": 100,
            "policy": "MlpPolicy",
            "callback": [{CALLBACK: {"start_step": 50, "end_step": 10}}],
        }
    }
    path = tmp_path / "bad.yml"
    path.write_text(yaml.safe_dump(config))
    assert main(["train", str(path), "--run-dir", str(tmp_path / "run"), "--no-progress-bar"]) != 0
    assert "end_step (10) must be greater than start_step (50)" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


def test_train_with_a_curriculum_yaml_logs_the_scale(tmp_path: Path):
    config = {
        "PursuitEvasion-Encircle-C1-v0": {
            "n_timesteps": 160,
            "policy": "MlpPolicy",
            "policy_kwargs": "dict(net_arch=dict(pi=[8], qf=[16, 8]))",
            "n_envs": 4,
            "learning_starts": 40,
            "batch_size": 16,
            "env_kwargs": {"evader_training_scale": 0.5, "max_steps": 30},
            "callback": [{CALLBACK: {"start_scale": 0.5, "end_scale": 1.0, "start_step": 40, "end_step": 120}}],
        }
    }
    path = tmp_path / "curriculum.yml"
    path.write_text(yaml.safe_dump(config))
    run_dir = tmp_path / "run"
    flags = ["--seed", "0", "--eval-freq", "80", "--eval-episodes", "1", "--no-progress-bar"]
    assert main(["train", str(path), "--run-dir", str(run_dir), *flags]) == 0
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    values = []
    for folder in sorted({p.parent for p in run_dir.rglob("events.out.tfevents.*")}):
        accumulator = EventAccumulator(str(folder))
        accumulator.Reload()
        if "train/evader_training_scale" in accumulator.Tags()["scalars"]:
            values += [event.value for event in accumulator.Scalars("train/evader_training_scale")]
    assert values and values[-1] == pytest.approx(1.0)
