"""The observation kinds: sizes, the body-frame observation's invariances and a hand-worked case."""

import numpy as np
import pytest

from pursuit_evasion import PursuitEvasionEnv, PursuitEvasionParallelEnv, PursuitEvasionVecEnv
from pursuit_evasion.config import make_config
from pursuit_evasion.core import PursuitEvasionSimulator, sample_start
from pursuit_evasion.observations import (
    BODY_OBS_DIM,
    OBSERVATION_KINDS,
    POOLED_OBS_DIM,
    body_observation,
    observation_bounds,
    observe,
    pooled_observation,
)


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


@pytest.mark.parametrize("n_pursuers", [3, 4, 8])
def test_pooled_observation_size_does_not_depend_on_n_and_stays_in_bounds(n_pursuers):
    pursuers, evader, config = _states(n_pursuers)
    obs = pooled_observation(pursuers, evader, config)
    assert obs.shape == (16, n_pursuers, POOLED_OBS_DIM)
    low, high = observation_bounds("pooled", n_pursuers)
    assert np.all(obs >= low - 1e-6) and np.all(obs <= high + 1e-6)
    # The part it shares with "body": own pose, the evader, the control circle, eq. 13's distances.
    body = body_observation(pursuers, evader, config)
    np.testing.assert_array_equal(obs[..., :12], body[..., :12])
    np.testing.assert_array_equal(obs[..., 20:23], body[..., 22:25])


@pytest.mark.parametrize("n_pursuers", [3, 5, 8])
def test_pooled_observation_of_an_even_ring_is_the_same_for_any_n(n_pursuers):
    """Evenly spaced around the evader, every pursuer's harmonic sums are (-1, 0, -1, 0) whatever N is."""
    config = make_config(3, n_pursuers=n_pursuers)
    angles = np.linspace(0.0, 2 * np.pi, n_pursuers, endpoint=False) + 0.3
    pursuers = np.stack([5 + 10 * np.cos(angles), -3 + 10 * np.sin(angles), angles], axis=-1)[None]
    obs = pooled_observation(pursuers, np.array([[5.0, -3.0, 0.2]]), config)[0]
    np.testing.assert_allclose(obs[:, 12:16], np.tile([-1.0, 0.0, -1.0, 0.0], (n_pursuers, 1)), atol=1e-5)
    far = 2 * config.arena_radius
    np.testing.assert_allclose(obs[:, 16], 10 / far, atol=1e-6)  # mean teammate distance to the evader
    np.testing.assert_allclose(obs[:, 19], 2 * 10 * np.sin(np.pi / n_pursuers) / far, atol=1e-6)  # nearest
    # Teammates' centroid, hand-worked: (N e - p_i) / (N - 1), so (N / (N - 1)) * 10 m straight towards the evader
    # for a pursuer heading radially outwards (its own heading is its angle around the evader): behind it.
    np.testing.assert_allclose(obs[:, 17], -(n_pursuers / (n_pursuers - 1)) * 10 / far, atol=1e-5)
    np.testing.assert_allclose(obs[:, 18], 0.0, atol=1e-5)


def test_pooled_observation_does_not_depend_on_the_teammates_order():
    pursuers, evader, config = _states(5, seed=4)
    order = [3, 0, 4, 1, 2]
    a = pooled_observation(pursuers, evader, config)
    b = pooled_observation(pursuers[:, order], evader, config)
    np.testing.assert_allclose(a[:, order], b, atol=1e-5)


def test_pooled_observation_is_continuous_where_body_neighbours_swap():
    """Teammate 1 crosses teammate 2 in angle around the evader (seen from pursuer 0): "body" jumps (its two
    neighbour slots swap), the pooled teammates move by as little as the poses do."""
    config = make_config(1)
    evader = np.array([[0.0, 0.0, 0.0]])

    def scene(angle_of_teammate_1):
        return np.array(
            [
                [
                    [10.0, 0.0, 0.0],
                    [30 * np.cos(angle_of_teammate_1), 30 * np.sin(angle_of_teammate_1), 0.0],
                    [-8.0, 0.0, 0.0],
                ]
            ]
        )

    before, after = scene(np.pi - 1e-3), scene(np.pi + 1e-3)
    body_jump = np.abs(body_observation(after, evader, config) - body_observation(before, evader, config))[0, 0]
    pooled_jump = np.abs(pooled_observation(after, evader, config) - pooled_observation(before, evader, config))[0, 0]
    assert body_jump.max() > 0.1  # 30 m against 8 m in the swapped slots
    assert pooled_jump.max() < 1e-2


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


@pytest.mark.parametrize("n_pursuers", [3, 8])
def test_relative_observation_is_pooled_without_the_world_frame_and_the_control_circle(n_pursuers):
    pursuers, evader, config = _states(n_pursuers)
    relative = observe("relative", pursuers, evader, config)
    pooled = pooled_observation(pursuers, evader, config)
    assert relative.shape == (16, n_pursuers, 16)
    np.testing.assert_array_equal(relative, np.concatenate([pooled[..., :8], pooled[..., 12:20]], axis=-1))
    low, high = observation_bounds("relative", n_pursuers)
    assert np.all(relative >= low - 1e-6) and np.all(relative <= high + 1e-6)


def test_nearest_observation_holds_the_standard_observations_poses_with_three_pursuers():
    """With N = 3 "nearest" carries what "standard" carries (the relative pose of both teammates and the evader),
    the teammates in distance order; with N = 8 it keeps the two nearest."""
    from pursuit_evasion.observations import NEAREST_OBS_DIM, standard_observation

    pursuers, evader, config = _states(3)
    nearest, standard = observe("nearest", pursuers, evader, config), standard_observation(pursuers, evader, config)
    np.testing.assert_allclose(nearest[..., 12:14], standard[..., 9:11], atol=1e-6)  # the evader, forward / left
    teammates = nearest[..., 4:12].reshape(16, 3, 2, 4)
    np.testing.assert_allclose(np.sort(teammates[..., 0], axis=-1), np.sort(standard[..., [3, 6]], axis=-1), atol=1e-6)
    distance = np.hypot(teammates[..., 0], teammates[..., 1])
    assert np.all(distance[..., 0] <= distance[..., 1])  # nearest first
    eight, _, config8 = _states(8)
    obs = observe("nearest", eight, _states(8)[1], config8)
    assert obs.shape == (16, 8, NEAREST_OBS_DIM)
    low, high = observation_bounds("nearest", 8)
    assert np.all(obs >= low - 1e-6) and np.all(obs <= high + 1e-6)


def test_angular_observation_hand_worked_case():
    """Evader at the origin; pursuers 10 m away at 0, 90 and 200 degrees around it. Pursuer 0's counter-clockwise
    neighbour is pursuer 1 (90 degrees on), its clockwise one pursuer 2 (160 degrees back)."""
    config = make_config(1)
    angles = np.deg2rad([0.0, 90.0, 200.0])
    pursuers = np.stack([10 * np.cos(angles), 10 * np.sin(angles), [np.pi, -np.pi / 2, 0.0]], axis=-1)[None]
    evader = np.array([[0.0, 0.0, np.pi / 2]])
    obs = observe("angular", pursuers, evader, config)[0]
    far = 2 * config.arena_radius
    # Pursuer 0 at (10, 0) heading -x: pursuer 1 at (0, 10) is 10 m ahead and 10 m to its right.
    np.testing.assert_allclose(obs[0, 4:6], [10 / far, -10 / far], atol=1e-6)
    np.testing.assert_allclose(obs[0, 6:8], [np.cos(-1.5 * np.pi), np.sin(-1.5 * np.pi)], atol=1e-6)
    ahead = 10 - 10 * np.cos(np.deg2rad(200.0))  # pursuer 2 is ahead along -x ...
    right = 10 * np.sin(np.deg2rad(200.0))  # ... and below, which is to the left of a pursuer heading -x
    np.testing.assert_allclose(obs[0, 8:10], [ahead / far, -right / far], atol=1e-6)
    np.testing.assert_allclose(obs[0, 12:14], [10 / far, 0.0], atol=1e-6)  # the evader straight ahead
    np.testing.assert_allclose(obs[0, 16], 10 / far, atol=1e-6)
    np.testing.assert_allclose(obs[:, 17:19] * 180, [[90, 160], [110, 90], [160, 110]], atol=1e-4)


def test_angular_observation_keeps_its_slots_where_nearest_swaps():
    """Three pursuers evenly spaced around the evader: both teammates are equally far, so a small move swaps
    "nearest"'s slots (a jump of the full spacing) while "angular"'s follow the move continuously."""
    config = make_config(1)
    evader = np.array([[0.0, 0.0, 0.0]])

    def scene(shift):
        angles = np.deg2rad([0.0, 120.0 + shift, 240.0 - shift])
        return np.stack([20 * np.cos(angles), 20 * np.sin(angles), np.zeros(3)], axis=-1)[None]

    before, after = scene(-0.01), scene(0.01)
    nearest_jump = np.abs(observe("nearest", after, evader, config) - observe("nearest", before, evader, config))
    angular_jump = np.abs(observe("angular", after, evader, config) - observe("angular", before, evader, config))
    assert nearest_jump[0, 0].max() > 0.2  # the teammates 35 m to the left and to the right swap
    assert angular_jump.max() < 1e-3


@pytest.mark.parametrize("n_pursuers", [3, 8])
def test_angular_observation_picks_bodys_neighbours_and_stays_in_bounds(n_pursuers):
    from pursuit_evasion.observations import ANGULAR_OBS_DIM

    pursuers, evader, config = _states(n_pursuers)
    angular, body = observe("angular", pursuers, evader, config), body_observation(pursuers, evader, config)
    assert angular.shape == (16, n_pursuers, ANGULAR_OBS_DIM)
    np.testing.assert_allclose(angular[..., 4:8], body[..., 12:16], atol=1e-6)  # counter-clockwise neighbour
    np.testing.assert_allclose(angular[..., 8:12], body[..., 17:21], atol=1e-6)  # clockwise neighbour
    np.testing.assert_allclose(angular[..., 17:19], body[..., [16, 21]], atol=1e-6)
    np.testing.assert_array_equal(
        angular[..., [0, 1, 2, 3, 12, 13, 14, 15, 16]],
        observe("nearest", pursuers, evader, config)[..., [0, 1, 2, 3, 12, 13, 14, 15, 16]],
    )
    low, high = observation_bounds("angular", n_pursuers)
    assert np.all(angular >= low - 1e-6) and np.all(angular <= high + 1e-6)


def test_neighbours_observation_is_standard_with_three_pursuers():
    from pursuit_evasion.observations import same_observation, standard_observation

    pursuers, evader, config = _states(3, n=64)
    np.testing.assert_array_equal(
        observe("neighbours", pursuers, evader, config), standard_observation(pursuers, evader, config)
    )
    assert same_observation("standard", "neighbours", 3) and not same_observation("standard", "neighbours", 4)


@pytest.mark.parametrize("n_pursuers", [4, 8])
def test_neighbours_observation_reads_the_angular_neighbours_in_index_order(n_pursuers):
    """With N > 3: standard's encoding of the two angular neighbours around the evader (lower index first)."""
    from pursuit_evasion.observations import standard_observation

    pursuers, evader, config = _states(n_pursuers)
    obs = observe("neighbours", pursuers, evader, config)
    assert obs.shape == (16, n_pursuers, 12)
    standard = standard_observation(pursuers, evader, config)  # every other pursuer in index order, then the evader
    body = body_observation(pursuers, evader, config)
    for b in range(16):
        for i in range(n_pursuers):
            ccw = np.flatnonzero(
                np.all(np.isclose(pursuer_frame(pursuers, b, i), body[b, i, 12:14], atol=1e-6), axis=1)
            )
            cw = np.flatnonzero(np.all(np.isclose(pursuer_frame(pursuers, b, i), body[b, i, 17:19], atol=1e-6), axis=1))
            pair = sorted([int(ccw[0]), int(cw[0])])
            slots = [j - (j > i) for j in pair]  # a teammate's slot in the standard observation
            expected = np.concatenate([standard[b, i, :3]] + [standard[b, i, 3 + 3 * k : 6 + 3 * k] for k in slots])
            np.testing.assert_array_equal(obs[b, i, :9], expected)
            np.testing.assert_array_equal(obs[b, i, 9:], standard[b, i, -3:])  # the evader
    low, high = observation_bounds("neighbours", n_pursuers)
    assert np.all(obs >= low) and np.all(obs <= high)


def pursuer_frame(pursuers, b, i):
    """Every pursuer's position in pursuer i's frame / 2R (arena b), as body_observation encodes a neighbour."""
    far = 2 * make_config(1).arena_radius
    yaw = pursuers[b, i, 2]
    rel = pursuers[b, :, :2] - pursuers[b, i, :2]
    forward = np.cos(yaw) * rel[:, 0] + np.sin(yaw) * rel[:, 1]
    left = -np.sin(yaw) * rel[:, 0] + np.cos(yaw) * rel[:, 1]
    return np.stack([forward, left], axis=1) / far


def test_neighbours_speed_is_neighbours_and_the_evaders_speed_of_each_condition():
    """Hand-worked: Table 3's evaders run at 1, 1.1 and 1.25 times the pursuers' 10 m/s, so 4 (v_e / v_p - 1) is
    0, 0.4 and 1; the other 12 values are "neighbours"' to the bit."""
    from pursuit_evasion.observations import evader_speed_feature

    pursuers, evader, _ = _states(5)
    for condition, expected in ((1, 0.0), (2, 0.4), (3, 1.0)):
        config = make_config(condition, n_pursuers=5)
        obs = observe("neighbours_speed", pursuers, evader, config)
        assert obs.shape == (16, 5, 13) and obs.dtype == np.float32
        np.testing.assert_array_equal(obs[..., :12], observe("neighbours", pursuers, evader, config))
        np.testing.assert_allclose(obs[..., 12], expected, atol=1e-6)
        low, high = observation_bounds("neighbours_speed", 5)
        assert np.all(obs >= low) and np.all(obs <= high)
    config = make_config(1)
    assert evader_speed_feature(0.0, config) == -1.0 and evader_speed_feature(30.0, config) == 1.0  # clipped


def test_neighbours_speed_gives_each_arena_of_a_mixture_its_own_conditions_speed():
    """With ``condition="3+1+2"`` arena b runs condition (3, 1, 2)[b mod 3]: the value follows the arena, on every
    step (the evader's speed, not its turn rate, which the training scale changes)."""
    env = PursuitEvasionVecEnv(
        n_envs=6, seed=0, condition="3+1+2", observation="neighbours_speed", evader_training_scale=0.5
    )
    expected = np.array([1.0, 0.0, 0.4, 1.0, 0.0, 0.4])
    obs = env.reset()
    np.testing.assert_allclose(obs[..., 12], np.repeat(expected[:, None], 3, axis=1), atol=1e-6)
    obs, *_ = env.step(np.zeros((6, 3), dtype=np.float32))
    np.testing.assert_allclose(obs[..., 12], np.repeat(expected[:, None], 3, axis=1), atol=1e-6)
    env.env_method("set_evader_training_scale", 0.75)  # the curriculum's path: the turn rates change, not the speeds
    obs, *_ = env.step(np.zeros((6, 3), dtype=np.float32))
    np.testing.assert_allclose(obs[..., 12], np.repeat(expected[:, None], 3, axis=1), atol=1e-6)
