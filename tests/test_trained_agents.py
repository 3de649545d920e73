"""The models shipped in trained_agents/ load, and still do what their evaluation tables say."""

import json
from pathlib import Path

import numpy as np
import pytest

from sb3_maddpg import MADDPG
from sb3_maddpg.application.evaluation import evaluate_policy_on_condition
from sb3_maddpg.application.policies import load_pursuer_policy
from sb3_maddpg.maddpg import load_policy

AGENTS = Path(__file__).resolve().parents[1] / "trained_agents"
SHIPPED = sorted(p.parent for p in AGENTS.glob("*/model.zip"))


def test_there_are_shipped_agents():
    assert SHIPPED, f"no trained_agents/*/model.zip under {AGENTS}"


@pytest.mark.parametrize("agent", SHIPPED, ids=lambda p: p.name)
def test_shipped_agent_loads_and_matches_its_table(agent):
    model = MADDPG.load(agent / "model.zip", env=None, device="cpu")
    assert model.observation_space.shape[0] == 3
    policy = load_policy(agent / "model.zip", device="cpu")  # policy only (the deploy path)
    obs = np.zeros(model.observation_space.shape, dtype=np.float32)
    np.testing.assert_allclose(policy.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0])
    table = json.loads((agent / "evaluation.json").read_text())
    rows = table["results"] if isinstance(table, dict) else table
    # The first 50 of the table's 500 episodes (same seed, so the same starts) end exactly as the table says:
    # the same outcome at the same step (episodes, simulator and actors alike, are independent of the batch they
    # run in; tests/test_batch_independence.py). Condition 1 always, condition 3 where the agent captures (fast to run).
    policy = load_pursuer_policy(agent / "model.zip")
    for condition in (1, 3):
        row = next(r for r in rows if r["policy"] in ("model", agent.name) and r["condition"] == condition)
        if condition == 3 and row["capture_rate"] < 0.9:
            continue
        result = evaluate_policy_on_condition(policy, condition=condition, n_episodes=50)
        assert result.episodes["captured"] == row["episodes"]["captured"][:50], condition
        assert result.episodes["time_s"] == row["episodes"]["time_s"][:50], condition


@pytest.mark.parametrize("agent", SHIPPED, ids=lambda p: p.name)
def test_shipped_agent_captures_on_the_simulated_fleet(agent):
    """The deploy path end to end: policy only from the zip, each actor on its own robot's observation,
    a 2 m arena with the realistic preset's noise, latency, drops and slip."""
    from sb3_maddpg.deploy.fleet_config import default_fleet_config
    from sb3_maddpg.deploy.policies import make_policy
    from sb3_maddpg.deploy.runner import run_simulated_episodes

    table = json.loads((agent / "evaluation.json").read_text())
    if next(r for r in table if r["condition"] == 1)["capture_rate"] < 0.9:
        pytest.skip(f"{agent.name} does not capture reliably in simulation either (see its evaluation.md)")
    policy = make_policy(agent / "model.zip", None)
    config = default_fleet_config(condition=1, observation=policy.observation, preset="realistic", seed=1)
    results = run_simulated_episodes(config, policy, n_episodes=2, handle_signals=False)
    assert [r.status for r in results] == ["captured", "captured"]


def test_the_wide_encircler_drives_eight_pursuers_through_the_episode_its_first_base_lost():
    """docs/experiments.md, session 19: with 8 pursuers, condition 3's protocol episode 61 was a stalemate by the wall
    while ``encircle_wall_wide`` measured its largest gap in units of the even gap (45 degrees); in units of three
    pursuers' even gap the agent captures all 500 episodes with 4-8 pursuers."""
    from pursuit_evasion.config import make_config
    from sb3_maddpg.application.evaluation import run_episodes

    policy = load_pursuer_policy(AGENTS / "encircle-c3-wide" / "model.zip")
    outcomes = run_episodes(policy, make_config(3, n_pursuers=8), n_episodes=62, seed=0)
    assert outcomes.captured.all(), np.flatnonzero(~outcomes.captured)
