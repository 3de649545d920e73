"""The encircling solution learns: a shipped agent's configuration, trained from scratch, captures the
full-strength condition-3 evader far more often than an untrained policy (slow)."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from sb3_maddpg.cli import main

AGENTS = Path(__file__).resolve().parents[1] / "trained_agents"


def _eval_capture_rates(
    config: Path, run_dir: Path, n_timesteps: int, seed: int = 0, eval_freq: int = 37500
) -> list[float]:
    """Train ``config`` with ``seed`` for ``n_timesteps`` env steps, evaluating every ``eval_freq`` steps on 100
    condition-3 episodes (full-strength Voronoi evader, deterministic actions); the evaluations' capture rates."""
    args = ["train", str(config), "--seed", str(seed), "--n-timesteps", str(n_timesteps), "--run-dir", str(run_dir)]
    assert main([*args, "--eval-freq", str(eval_freq), "--eval-episodes", "100", "--no-progress-bar"]) == 0
    with open(run_dir / "summary.csv", newline="") as file:
        return [float(row["eval_capture_rate"]) for row in csv.DictReader(file) if row["eval_capture_rate"]]


@pytest.mark.slow
def test_the_standard_observation_configuration_learns_to_capture_in_condition_3(tmp_path):
    """Incircle reward, standard observation, MATD3 options (trained_agents/encircle-c3-standard), 37.5k env steps
    (6,876 updates, ~5 CPU minutes): the evaluation must capture in >= 30% of the episodes. Measured 50%
    (docs/experiments.md, standard_obs_matd3-s0); untrained policies capture in 0-6% (the study's runs that did
    not learn)."""
    rates = _eval_capture_rates(AGENTS / "encircle-c3-standard" / "train_config.yml", tmp_path / "run", 37504)
    assert len(rates) == 1 and rates[0] >= 0.30, f"capture rate {rates} after 37.5k env steps"


@pytest.mark.slow
def test_the_from_scratch_encircling_configuration_learns_to_capture_in_condition_3(tmp_path):
    """The from-scratch encircling agent's configuration (trained_agents/encircle-c3-scratch, shipped as encircle-c3
    until session 17: one shared actor, N-independent,
    trained across conditions 3+1+1 against the voronoi+flee mixture), its full 300k env steps (72,500 updates;
    25-55 minutes): the best of its eight evaluations must capture in >= 50% of the episodes. Measured: every
    seed of this configuration (4) and of its 3+1+2 predecessor (6) reached 75-100% within 300k, seed 0 100% at
    262.5k (docs/experiments.md; the latest, seed 3 here, only at 300k); untrained policies capture in 0-6%.
    Session 9 ran it: passed in 54 minutes beside a training run, its eight evaluations 4 / 2 / 10 / 29 / 50 / 20
    / 100 / 87%, the study's seed 0 to the digit."""
    rates = _eval_capture_rates(AGENTS / "encircle-c3-scratch" / "train_config.yml", tmp_path / "run", 300000)
    assert len(rates) == 8 and max(rates) >= 0.50, f"capture rates {rates} in 300k env steps"


@pytest.mark.slow
def test_the_shipped_residual_configuration_keeps_its_base_through_its_first_actor_updates(tmp_path):
    """The shipped encircling agent's configuration (trained_agents/encircle-c3: a residual on the scripted
    encircle_wall_pinned, the critics' burn-in to env step 30k, action_l2: 1), seed 1, 35k env steps (6,250 gradient
    steps, the last 1,250 with actor updates; 2-4 minutes), evaluated every 5k on 100 condition-3 episodes: the base
    with the random initial residual captures 100% (the study's six seeds all do), and the first actor updates must
    keep it at >= 97% (the study's six seeds: 100% at 35k, where three of their best models come from; session 19
    ran it: passed in 1.7 minutes). A residual that moves
    before its critic knows the base, or without its penalty, drifts off it: without the burn-in the soft residual
    fell to 3% within 625 updates (session 16)."""
    rates = _eval_capture_rates(AGENTS / "encircle-c3" / "train_config.yml", tmp_path / "run", 35000, 1, 5000)
    assert len(rates) == 7, rates
    assert min(rates[:6]) >= 0.97 and rates[-1] >= 0.97, f"capture rates {rates} in 35k env steps"


@pytest.mark.slow
def test_the_wall_residual_configuration_learns_from_its_initial_weights(tmp_path):
    """trained_agents/encircle-c3-wall's configuration (a residual on the scripted encircle_wall, the critics'
    burn-in to env step 30k, action_l2: 1), seed 1, 40k env steps (7,500 gradient steps; 3-5 minutes), evaluated
    every 5k: the evaluations before any actor update are the initial weights' (the base plus a random residual, 88%
    of the 100 episodes in the study's run, all six identical), and the learning after the burn-in must lift
    condition 3 above them, to the paper's 93.2% at least (the study's seed 1, trained with numpy's AVX-512 kernels:
    94% at 35k, 100% at 40k; with the AVX2 kernels the tests select, 95% / 94%, session 18; the six seeds: 71-97%
    at 35k, 82-100% at 40k). A broken burn-in, penalty or base loses it: without the burn-in the soft residual fell
    to 3% within 625 updates (session 16). (Session 17's configuration on encircle_soft,
    trained_agents/encircle-c3-soft's, passed this test with its seed 1.)"""
    rates = _eval_capture_rates(AGENTS / "encircle-c3-wall" / "train_config.yml", tmp_path / "run", 40000, 1, 5000)
    assert len(rates) == 8, rates
    before, after = rates[:6], rates[6:]
    assert len(set(before)) == 1 and before[0] < 0.932, f"initial weights: {rates}"
    assert max(after) >= 0.932 and max(after) > before[0], f"capture rates {rates} in 40k env steps"
