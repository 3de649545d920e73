"""The scripted pursuer policies: the steering law, the soft encircler, and that the soft encircler does what its
docstring says (captures where the deadbeat encircler does not)."""

from __future__ import annotations

import numpy as np
import pytest

from pursuit_evasion import make_config
from pursuit_evasion.scripted import SOFT_FULL_TURN_ERROR, encircle, encircle_soft, make_scripted_policy, steer
from sb3_maddpg.application.evaluation import run_episodes
from sb3_maddpg.application.policies import ScriptedPursuerPolicy


def _facing(error_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """One pursuer at the origin, heading 0, and a target at ``error_deg`` degrees of heading error."""
    angle = np.deg2rad(error_deg)
    return np.zeros((1, 1, 3)), np.array([[[10 * np.cos(angle), 10 * np.sin(angle)]]])


@pytest.mark.parametrize(("error_deg", "deadbeat", "soft"), [(9, 0.5, 1 / 12), (-54, -1.0, -0.5), (150, 1.0, 1.0)])
def test_steer_turns_in_proportion_to_the_heading_error_up_to_its_full_turn_error(error_deg, deadbeat, soft):
    poses, target = _facing(error_deg)
    rate, dt = np.pi, 0.1  # one step's full turn: 18 degrees
    np.testing.assert_allclose(steer(poses, target, rate, dt), [[deadbeat]])
    np.testing.assert_allclose(steer(poses, target, rate, dt, SOFT_FULL_TURN_ERROR), [[soft]])


def test_the_soft_encircler_is_the_encircler_with_a_wider_full_turn_error():
    rng = np.random.default_rng(0)
    pursuers = np.concatenate([rng.uniform(-30, 30, (64, 3, 2)), rng.uniform(-3, 3, (64, 3, 1))], axis=2)
    evader = np.concatenate([rng.uniform(-30, 30, (64, 2)), rng.uniform(-3, 3, (64, 1))], axis=1)
    config = make_config(3)
    soft = encircle_soft(pursuers, evader, config)
    assert np.array_equal(soft, encircle(pursuers, evader, config, full_turn_error=SOFT_FULL_TURN_ERROR))
    deadbeat = encircle(pursuers, evader, config)
    assert np.all(np.abs(soft) <= np.abs(deadbeat) + 1e-12)  # never turns harder, same direction
    assert np.all(np.sign(soft) == np.sign(deadbeat))
    assert np.mean(np.abs(deadbeat) == 1.0) > 2 * np.mean(np.abs(soft) == 1.0)
    assert make_scripted_policy("encircle_soft") is encircle_soft


def test_the_soft_encircler_captures_in_condition_3_where_the_deadbeat_one_misses():
    """docs/experiments.md, session 16: 100% against 51.6% over the protocol's 500 starts; 24 starts here."""
    config = make_config(3)
    soft = run_episodes(ScriptedPursuerPolicy("encircle_soft"), config, n_episodes=24, seed=0)
    deadbeat = run_episodes(ScriptedPursuerPolicy("encircle"), config, n_episodes=24, seed=0)
    assert soft.captured.mean() >= 0.95
    assert deadbeat.captured.mean() <= 0.75
