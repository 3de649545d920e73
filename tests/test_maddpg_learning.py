"""Learning tests: they fail if the algorithm does not learn.

``CommitmentGameEnv`` (see its docstring) has a known optimum (return 1.0) that needs a central critic: with
the same budget and hyper-parameters, MADDPG must commit fully (return >= 0.9) and independent DDPG critics
(``critic_input="local"``) must settle for the safe payoff (return 0.5, below 0.6).
"""

from __future__ import annotations

import pytest

from sb3_maddpg import MADDPG
from sb3_maddpg.common.envs import CommitmentGameEnv

#: Short-budget settings for the commitment game (faster critic and targets than Table 1's, which are tuned
#: for 2M-step runs): ~3000 env steps, ~15 s on a shared 2-core CPU.
GAME_STEPS = 3000
GAME_KWARGS = {
    "learning_rate": 3e-4,
    "critic_learning_rate": 3e-3,
    "tau": 0.05,
    "target_update_interval": 1,
    "buffer_size": 20_000,
    "learning_starts": 200,
    "batch_size": 128,
    "seed": 0,
}
GAME_NETS = {"net_arch": {"pi": [32, 32], "qf": [64, 64]}}


def play(model: MADDPG) -> tuple[float, float]:
    """Deterministic return and the leader's commitment ``u``."""
    env = CommitmentGameEnv()
    obs, _ = env.reset(seed=0)
    first, _ = model.predict(obs)
    obs, r0, *_ = env.step(first)
    second, _ = model.predict(obs)
    _, r1, terminated, _, _ = env.step(second)
    assert terminated
    return r0 + r1, float((first[0] + 1) / 2)


def train_game(critic_input: str, **policy_kwargs: object) -> MADDPG:
    policy_kwargs = {**GAME_NETS, "critic_input": critic_input, **policy_kwargs}
    return MADDPG("MlpPolicy", CommitmentGameEnv(), policy_kwargs=policy_kwargs, **GAME_KWARGS).learn(GAME_STEPS)


def test_untrained_policy_is_far_from_the_optimum() -> None:
    model = MADDPG("MlpPolicy", CommitmentGameEnv(), policy_kwargs=GAME_NETS, **GAME_KWARGS)
    ret, _ = play(model)
    assert ret < 0.9


@pytest.mark.parametrize("layer_norm", [False, "critic"])
def test_central_critic_finds_the_commitment_optimum(layer_norm: bool | str) -> None:
    ret, commitment = play(train_game("joint", layer_norm=layer_norm))
    assert ret >= 0.9, f"MADDPG return {ret:.3f} (commitment {commitment:.2f}); the optimum is 1.0"
    assert commitment >= 0.8


def test_independent_critics_settle_for_the_safe_payoff() -> None:
    ret, commitment = play(train_game("local"))
    assert ret < 0.6, f"independent DDPG return {ret:.3f}; expected the safe 0.5"
    assert commitment < 0.2


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_commitment_game_other_seeds(seed: int) -> None:
    kwargs = {**GAME_KWARGS, "seed": seed}
    joint = MADDPG("MlpPolicy", CommitmentGameEnv(), policy_kwargs=GAME_NETS, **kwargs).learn(GAME_STEPS)
    local = MADDPG(
        "MlpPolicy", CommitmentGameEnv(), policy_kwargs={**GAME_NETS, "critic_input": "local"}, **kwargs
    ).learn(GAME_STEPS)
    assert play(joint)[0] >= 0.9
    assert play(local)[0] < 0.6
