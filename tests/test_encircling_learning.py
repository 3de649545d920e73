"""The encircling solution learns: the shipped agent's configuration, trained briefly, captures the full-strength
condition-3 evader far more often than an untrained policy (slow: ~5 CPU minutes)."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from sb3_maddpg.cli import main

CONFIG = Path(__file__).resolve().parents[1] / "trained_agents" / "encircle-c3" / "train_config.yml"


@pytest.mark.slow
def test_the_encircling_configuration_learns_to_capture_in_condition_3(tmp_path):
    """Incircle reward, standard observation, MATD3 options (trained_agents/encircle-c3), seed 0, 37.5k env steps
    (6,876 updates): the periodic evaluation (100 condition-3 episodes, full-strength Voronoi evader, deterministic
    actions) must capture in >= 30% of the episodes. Measured 50% (docs/experiments.md, standard_obs_matd3-s0);
    untrained policies capture in 0-6% (the study's runs that did not learn)."""
    run_dir = tmp_path / "run"
    args = ["train", str(CONFIG), "--seed", "0", "--n-timesteps", "37504", "--run-dir", str(run_dir)]
    assert main([*args, "--eval-freq", "37500", "--eval-episodes", "100", "--no-progress-bar"]) == 0
    with open(run_dir / "summary.csv", newline="") as file:
        rates = [float(row["eval_capture_rate"]) for row in csv.DictReader(file)]
    assert len(rates) == 1 and rates[0] >= 0.30, f"capture rate {rates} after 37.5k env steps"
