"""The observation kinds: sizes, the body-frame observation's invariances and a hand-worked case."""

import numpy as np
import pytest

from pursuit_evasion import PursuitEvasionEnv, PursuitEvasionParallelEnv, PursuitEvasionVecEnv
from pursuit_evasion.config import make_config
from pursuit_evasion.core import PursuitEvasionSimulator, sample_start
from pursuit_evasion.observations import BODY_OBS_DIM, OBSERVATION_KINDS, body_observation, observation_bounds


def _states(n_pursuers, n=16, seed=0):
    config = make_config(1, n_pursuers=n_pursuers)
    rng = np.random.default_rng(seed)
    starts = [sample_start(rng, config) for _ in range(n)]
    return np.stack([s[0] for s in starts]), np.stack([s[1] for s in starts]), config


@pytest.mark.parametrize("n_pursuers", [3, 4, 8])
def test_body_observation_size_does_not_depend_on_n_and_stays_in_bounds(n_pursuers):
    pursuers, evader, config = _states(n_pursuers)
    obs = body_observation(pursuers, evader, config)
    assert obs.shape == (16, n_pursuers, BODY_OBS_DIM)
    low, high = observation_bounds("body", n_pursuers)
    assert np.all(obs >= low - 1e-6) and np.all(obs <= high + 1e-6)


def test_body_observation_hand_worked_case():
    config = make_config(1)
    # Evader at the origin heading +y; pursuers at angles 0, 90 and 200 degrees around it, 10 m away.
    angles = np.deg2rad([0.0, 90.0, 200.0])
    pursuers = np.stack([10 * np.cos(angles), 10 * np.sin(angles), [np.pi, -np.pi / 2, 0.0]], axis=-1)[None]
    evader = np.array([[0.0, 0.0, np.pi / 2]])
    obs = body_observation(pursuers, evader, config)[0]
    far = 2 * config.arena_radius
    # Pursuer 0 at (10, 0) heading -x: the evader is 10 m straight ahead.
    np.testing.assert_allclose(obs[0, 4:6], [10 / far, 0.0], atol=1e-6)
    np.testing.assert_allclose(obs[0, 2:4], [-1.0, 0.0], atol=1e-6)
    # Its evader heading relative to its own: pi/2 - pi = -pi/2.
    np.testing.assert_allclose(obs[0, 6:8], [0.0, -1.0], atol=1e-6)
    # Counter-clockwise neighbour of pursuer 0 is pursuer 1 (90 deg away), clockwise is pursuer 2 (160 deg away).
    np.testing.assert_allclose(obs[0, 16], 90 / 180, atol=1e-6)
    np.testing.assert_allclose(obs[0, 21], 160 / 180, atol=1e-6)
    # Pursuer 1 at (0, 10), seen from pursuer 0 at (10, 0) heading -x: 10 m ahead, 10 m to the right.
    np.testing.assert_allclose(obs[0, 12:14], [10 / far, -10 / far], atol=1e-6)
    # Pursuer 2's neighbours: counter-clockwise pursuer 0 (160 deg), clockwise pursuer 1 (110 deg).
    np.testing.assert_allclose(obs[2, [16, 21]], [160 / 180, 110 / 180], atol=1e-6)


def test_body_observation_is_invariant_to_rotating_the_scene_except_world_positions():
    pursuers, evader, config = _states(5, seed=3)
    turn = 0.7
    rot = np.array([[np.cos(turn), -np.sin(turn)], [np.sin(turn), np.cos(turn)]])
    p2, e2 = pursuers.copy(), evader.copy()
    p2[..., :2] = pursuers[..., :2] @ rot.T
    p2[..., 2] += turn
    e2[:, :2] = evader[:, :2] @ rot.T
    e2[:, 2] += turn
    a, b = body_observation(pursuers, evader, config), body_observation(p2, e2, config)
    body_frame = [4, 5, 6, 7, 10, 11] + list(range(12, 25))
    np.testing.assert_allclose(a[..., body_frame], b[..., body_frame], atol=1e-5)


@pytest.mark.parametrize("observation", OBSERVATION_KINDS)
def test_every_front_takes_the_observation_beside_the_reward(observation):
    env = PursuitEvasionVecEnv(n_envs=2, seed=0, reward="encircle", observation=observation)
    size = observation_bounds(observation, 3)[0].shape[1]
    assert env.reset().shape[2] == size
    assert PursuitEvasionEnv(observation=observation).reset(seed=0)[0].shape == (3, size)
    parallel_obs, _ = PursuitEvasionParallelEnv(observation=observation).reset(seed=0)
    assert parallel_obs["pursuer_0"].shape == (size,)
    sim = PursuitEvasionSimulator(make_config(1), reward="standard", observation=observation)
    assert sim.observation_kind == observation


def test_default_observation_is_the_rewards_own_and_a_bad_one_is_named():
    assert PursuitEvasionSimulator(make_config(1), reward="encircle").observation_kind == "paper"
    assert PursuitEvasionSimulator(make_config(1), reward="standard").observation_kind == "standard"
    with pytest.raises(ValueError, match="unknown observation 'bodi'"):
        PursuitEvasionSimulator(make_config(1), observation="bodi")
