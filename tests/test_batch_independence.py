"""An arena's trajectory does not depend on how many arenas are stepped together.

Bit-identical, not within a tolerance: the dynamics are chaotic (the evader's turn is a discontinuous function of
the state), so any rounding difference between batch sizes, even 1e-16 m, grows into a different episode within a
few hundred steps. Every per-arena quantity is therefore computed with elementwise numpy operations only (no
matmul or BLAS call, whose blocking and rounding depend on the batch size), and each arena's arithmetic is the
same whatever the others hold.
"""

import numpy as np
import pytest

from pursuit_evasion.config import make_config
from pursuit_evasion.core import PursuitEvasionSimulator, sample_start
from pursuit_evasion.geometry import wrap_angle

N_STEPS = 2500


def _pure_pursuit(simulator: PursuitEvasionSimulator) -> np.ndarray:
    config = simulator.config
    delta = simulator.evader[:, None, :2] - simulator.pursuers[..., :2]
    error = wrap_angle(np.arctan2(delta[..., 1], delta[..., 0]) - simulator.pursuers[..., 2])
    return np.clip(error / (config.pursuer_max_turn_rate * config.dt), -1.0, 1.0)


def _trajectories(starts, config, reward="encircle"):
    simulator = PursuitEvasionSimulator(config, reward=reward, n_arenas=len(starts))
    for k, (pursuers, evader) in enumerate(starts):
        simulator.pursuers[k], simulator.evader[k] = pursuers, evader
    poses, observations = [], []
    for _ in range(N_STEPS):
        result = simulator.step(_pure_pursuit(simulator))
        poses.append(np.concatenate([simulator.pursuers.reshape(len(starts), -1), simulator.evader], axis=1))
        observations.append(result.observations.reshape(len(starts), -1))
    return np.stack(poses, axis=1), np.stack(observations, axis=1)  # [B, T, ...]


@pytest.mark.parametrize("condition, n_pursuers", [(3, 3), pytest.param(1, 5, marks=pytest.mark.slow)])
def test_trajectory_is_bit_identical_for_batch_sizes_1_7_64(condition, n_pursuers):
    config = make_config(condition, n_pursuers=n_pursuers)
    starts = [sample_start(np.random.default_rng(k), config) for k in range(64)]
    poses_64, obs_64 = _trajectories(starts, config)
    poses_7, obs_7 = _trajectories(starts[:7], config)
    poses_1, obs_1 = _trajectories(starts[3:4], config)
    np.testing.assert_array_equal(poses_7, poses_64[:7])
    np.testing.assert_array_equal(obs_7, obs_64[:7])
    np.testing.assert_array_equal(poses_1, poses_64[3:4])
    np.testing.assert_array_equal(obs_1, obs_64[3:4])
    # The pursuers merge (pure pursuit) and the evader keeps running: the test covers the long, uncaptured
    # episodes where the coincident-pursuer cell used to go wrong.
    moved = np.abs(np.diff(poses_64[:, :, -3:-1], axis=1)).sum()
    assert moved > 0


@pytest.mark.parametrize(
    "policy_kwargs",
    [
        dict(share_actor=True, append_agent_id=False),
        dict(share_actor=True, append_agent_id=False, layer_norm=True),
        dict(share_actor=True, append_agent_id=True),
        dict(),  # one actor per pursuer
    ],
)
def test_policy_action_is_bit_identical_for_any_batch(policy_kwargs):
    # The simulator's side is above; this is the policy's: BLAS picks its matmul kernel (and its rounding) by
    # shape, so without the fixed-shape acting path an arena's action changes in the 7th digit with the number
    # of arenas evaluated beside it (a shared actor already at 2), and its chaotic episode with it.
    import pursuit_evasion
    from sb3_maddpg import MADDPG

    env = pursuit_evasion.PursuitEvasionVecEnv(2, seed=0, observation="nearest")
    model = MADDPG("MlpPolicy", env, seed=0, buffer_size=100, policy_kwargs=dict(net_arch=[64, 64], **policy_kwargs))
    observations = np.random.default_rng(0).normal(size=(300, 3, env.observation_space.shape[1])).astype(np.float32)
    reference, _ = model.predict(observations, deterministic=True)
    for batch in (1, 2, 7, 64, 65, 130):
        actions, _ = model.predict(observations[:batch], deterministic=True)
        np.testing.assert_array_equal(actions, reference[:batch], err_msg=f"batch {batch}")
    # deploy's per-robot path gives each robot the action the joint path gives it
    for agent in range(3):
        np.testing.assert_array_equal(
            model.policy.agent_action(agent, observations[:5, agent]), reference[:5, agent : agent + 1]
        )


def test_policy_forward_stays_differentiable():
    # SB3's policies are nn.Modules whose forward gives actions with gradients (export wrappers trace it);
    # the fixed-shape acting path must not take that away.
    import torch as th

    import pursuit_evasion
    from sb3_maddpg import MADDPG

    env = pursuit_evasion.PursuitEvasionVecEnv(2, seed=0, observation="nearest")
    model = MADDPG("MlpPolicy", env, seed=0, buffer_size=100)
    actions = model.policy(th.zeros(3, *env.observation_space.shape))
    assert actions.shape == (3, 3) and actions.requires_grad
    actions.sum().backward()
    assert model.policy.actor.layers[0].weight.grad is not None
