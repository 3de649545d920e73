"""Reward equations (9)-(12) and observation (13) on hand-built states."""

import math

import numpy as np
import pytest

from pursuit_evasion.config import ArenaConfig
from pursuit_evasion.geometry import incircle
from pursuit_evasion.observations import encircle_observation, standard_observation
from pursuit_evasion.rewards import bearing_concentration, encircle_reward, standard_reward

CONFIG = ArenaConfig()


def _equilateral(side: float, centre=(0.0, 0.0)) -> np.ndarray:
    r = side / np.sqrt(3)  # circumradius
    angles = np.array([np.pi / 2, np.pi / 2 + 2 * np.pi / 3, np.pi / 2 + 4 * np.pi / 3])
    return np.stack([centre[0] + r * np.cos(angles), centre[1] + r * np.sin(angles)], axis=-1)[None]


def test_evader_centred_in_equilateral_formation():
    pursuers = _equilateral(30.0)
    circle = incircle(pursuers)
    evader = np.zeros((1, 2))
    reward = encircle_reward(pursuers, evader, circle, np.array([False]), CONFIG)
    d = 30.0 / np.sqrt(3)  # every pursuer's distance to the incircle centre
    closeness = 1 - d / 70.0
    expected = -0.0 - 0.0 - math.e + closeness * math.exp(closeness)  # P_r = E_r = 0, beta = -1
    np.testing.assert_allclose(reward, expected, atol=1e-12)
    assert np.all(reward < 0)  # c = alpha * e keeps the base reward negative


def test_evader_outside_control_circle_gets_no_closeness_bonus():
    pursuers = _equilateral(30.0)
    circle = incircle(pursuers)
    evader = np.array([[40.0, 0.0]])
    reward = encircle_reward(pursuers, evader, circle, np.array([False]), CONFIG)
    np.testing.assert_allclose(reward, -40.0 / 140.0 - math.e, atol=1e-12)  # P_r = 40 / Delta_max, E_r = 0


def test_evenness_term_and_capture_bonus():
    pursuers = np.array([[[0.0, 0.0], [4.0, 0.0], [0.0, 3.0]]])  # 3-4-5 triangle, incircle (1, 1) r = 1
    circle = incircle(pursuers)
    evader = np.array([[1.0, 1.0]])
    config = ArenaConfig(w_c=2.0, alpha=0.5, c=3.0)
    reward = encircle_reward(pursuers, evader, circle, np.array([True]), config)
    d = np.linalg.norm(pursuers[0] - np.array([1.0, 1.0]), axis=1)
    evenness = np.abs(d - d.mean()) / (d.mean() * 2)
    closeness = 1 - d / 70.0
    expected = -0.0 - evenness - 3.0 + 0.5 * closeness * np.exp(closeness) + 100.0
    np.testing.assert_allclose(reward[0], expected, atol=1e-12)


def test_spread_term_penalises_a_pack_and_not_an_even_ring():
    evader = np.array([[5.0, -3.0], [5.0, -3.0], [0.0, 0.0]])
    ring = _equilateral(30.0, centre=(5.0, -3.0))[0]  # evenly around the evader
    pack = np.array([[15.0, -3.0], [25.0, -3.0], [40.0, -3.0]])  # all due east of it
    # two east, one north (hand-worked: mean of (1, 0), (1, 0), (0, 1) is (2/3, 1/3)); one pursuer on the evader
    mixed = np.array([[10.0, 0.0], [20.0, 0.0], [0.0, 0.0]])
    pursuers = np.stack([ring, pack, mixed])
    pursuers[2, 2] = [0.0, 7.0]
    np.testing.assert_allclose(bearing_concentration(pursuers, evader), [0.0, 1.0, math.hypot(2, 1) / 3], atol=1e-12)
    on_evader = np.array([[[0.0, 0.0], [10.0, 0.0], [20.0, 0.0]]])
    np.testing.assert_allclose(bearing_concentration(on_evader, np.zeros((1, 2))), [2 / 3])

    circle = incircle(pursuers)
    captured = np.zeros(3, dtype=bool)
    plain = encircle_reward(pursuers, evader, circle, captured, CONFIG)
    spread = encircle_reward(pursuers, evader, circle, captured, ArenaConfig(w_spread=0.5))
    expected = np.repeat(-0.5 * bearing_concentration(pursuers, evader)[:, None], 3, axis=1)
    np.testing.assert_allclose(spread - plain, expected, atol=1e-12)
    with pytest.raises(ValueError, match=r"w_spread must be a finite number >= 0, got -1.0"):
        ArenaConfig(w_spread=-1.0)


def test_standard_reward():
    pursuers = np.array([[[10.0, 0.0], [0.0, 20.0], [-30.0, 0.0]]])
    reward = standard_reward(pursuers, np.zeros((1, 2)), np.array([False]), CONFIG)
    np.testing.assert_allclose(reward, [[-10 / 140, -20 / 140, -30 / 140]])


def test_encircle_observation_values():
    pursuers = np.array([[[0.0, 0.0, 0.0], [4.0, 0.0, np.pi / 2], [0.0, 3.0, -np.pi / 2]]])
    evader = np.array([[1.0, 3.0, np.pi / 4]])
    obs = encircle_observation(pursuers, evader, CONFIG)
    assert obs.shape == (1, 3, 11) and obs.dtype == np.float32
    d = np.linalg.norm(pursuers[0, :, :2] - np.array([1.0, 1.0]), axis=1)
    np.testing.assert_allclose(obs[0, 1, :3], [4 / 70, 0.0, 0.5], atol=1e-7)
    np.testing.assert_allclose(obs[0, :, 3:6], [[1 / 70, 3 / 70, 0.25]] * 3, atol=1e-7)
    np.testing.assert_allclose(obs[0, :, 6:8], [[1 / 70, 1 / 70]] * 3, atol=1e-7)
    np.testing.assert_allclose(obs[0, :, 8], d.mean() / 70, atol=1e-7)
    np.testing.assert_allclose(obs[0, :, 9], d / 70, atol=1e-7)
    np.testing.assert_allclose(obs[0, :, 10], (2.0 - 1.0) / 70, atol=1e-7)  # |e - ic| - r


def test_standard_observation_is_relative_to_self():
    pursuers = np.array([[[0.0, 0.0, np.pi / 2], [10.0, 0.0, 0.0], [0.0, 5.0, 0.0]]])
    evader = np.array([[0.0, 20.0, np.pi]])
    obs = standard_observation(pursuers, evader, CONFIG)
    assert obs.shape == (1, 3, 12)
    # Pursuer 0 faces +y: pursuer 1 (at +x) is to its right (left coordinate -10), the evader 20 m ahead.
    np.testing.assert_allclose(obs[0, 0, 3:6], [0.0, -10 / 140, -0.5], atol=1e-7)
    np.testing.assert_allclose(obs[0, 0, 9:12], [20 / 140, 0.0, 0.5], atol=1e-7)


def test_config_validation_messages():
    with pytest.raises(ValueError, match="n_pursuers"):
        ArenaConfig(n_pursuers=2)
    with pytest.raises(ValueError, match="condition"):
        ArenaConfig.from_condition(4)
    with pytest.raises(ValueError, match="evader_training_scale"):
        ArenaConfig(evader_training_scale=0.0)
    with pytest.raises(ValueError, match="arena_radius"):
        ArenaConfig(arena_radius=-1.0)
    from pursuit_evasion.config import make_config

    with pytest.raises(ValueError, match="unknown scenario parameter.*'evader_sped'"):
        make_config(1, evader_sped=3.0)
    config = ArenaConfig.from_condition(3)
    assert config.evader_speed == 12.5 and config.evader_max_turn_rate == pytest.approx(1.25 * np.pi)
    assert ArenaConfig(evader_training_scale=0.5).evader_turn_rate == pytest.approx(np.pi / 2)
