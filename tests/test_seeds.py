"""Several seeds: ``sb3-maddpg train --seeds`` and ``sb3-maddpg evaluate --aggregate`` (IQM, bootstrap interval)."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.stats import trim_mean

from sb3_maddpg.application.aggregate import bootstrap_iqm_interval, interquartile_mean
from sb3_maddpg.cli import main

ENV_ID = "PursuitEvasion-Encircle-C1-v0"
TINY = {
    "n_timesteps": 80,
    "policy": "MlpPolicy",
    "policy_kwargs": "dict(net_arch=dict(pi=[16], qf=[32, 16]))",
    "buffer_size": 1000,
    "learning_starts": 60,
    "batch_size": 16,
    "action_noise": "ornstein-uhlenbeck",
    "env_kwargs": {"evader_training_scale": 0.5, "max_steps": 40},
}


def test_interquartile_mean_and_its_bootstrap_interval():
    assert interquartile_mean([0, 1, 2, 3, 4, 5, 6, 7]) == 3.5  # the middle half: 2, 3, 4, 5
    assert interquartile_mean([0.2, 0.9, 0.5]) == pytest.approx(1.6 / 3)  # under 4 runs nothing is trimmed
    assert bootstrap_iqm_interval([0.4, 0.4, 0.4]) == pytest.approx((0.4, 0.4))
    # five runs: the 3125 equally likely resamples give the exact bootstrap distribution of the IQM
    scores = [0.1, 0.3, 0.5, 0.6, 0.9]
    exact = trim_mean(np.array(list(itertools.product(scores, repeat=len(scores)))), 0.25, axis=1)
    low, high = bootstrap_iqm_interval(scores)
    assert low == pytest.approx(np.percentile(exact, 2.5, method="inverted_cdf"), abs=0.01)
    assert high == pytest.approx(np.percentile(exact, 97.5, method="inverted_cdf"), abs=0.01)
    assert 0.1 < low < interquartile_mean(scores) < high < 0.9
    assert bootstrap_iqm_interval(scores, seed=1) == bootstrap_iqm_interval(scores, seed=1)
    with pytest.raises(ValueError, match="non-empty list of finite numbers"):
        interquartile_mean([])


def test_train_seeds_then_evaluate_them_with_an_aggregate(tmp_path: Path, capsys):
    config = tmp_path / "tiny.yml"
    config.write_text(yaml.safe_dump({ENV_ID: TINY}))
    runs = tmp_path / "runs"
    common = [str(config), "--runs-root", str(runs), "--eval-freq", "0", "--save-freq", "0"]
    assert main(["train", *common, "--seeds", "0", "1", "--run-dir", str(tmp_path / "one")]) == 2
    assert "--seeds trains one new run directory per seed; it cannot take --run-dir" in capsys.readouterr().err
    assert main(["train", *common, "--seeds", "3", "3"]) == 2
    assert "--seeds has repeated seeds [3, 3]" in capsys.readouterr().err
    assert main(["train", *common, "--seeds", "0", "1"]) == 0
    out = capsys.readouterr().out
    run_dirs = sorted(runs.iterdir())
    assert [d.name.split("-seed")[1].split("-")[0] for d in run_dirs] == ["0", "1"]
    assert f"next: sb3-maddpg evaluate {' '.join(map(str, run_dirs))} --aggregate" in out
    seeds = [json.loads((d / "run.json").read_text())["seed"] for d in run_dirs]
    assert seeds == [0, 1]
    evaluate = ["evaluate", *map(str, run_dirs), "--condition", "1", "2", "--episodes", "3", "--max-steps", "25"]
    assert main([*evaluate[:2], "--aggregate"]) == 2
    assert "--aggregate needs the runs of at least 2 seeds, got 1 MODEL" in capsys.readouterr().err
    assert main([*evaluate, "--aggregate", "--json", "--out", str(tmp_path / "eval")]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [item["condition"] for item in data["aggregate"]] == [1, 2]
    for item in data["aggregate"]:
        rates = [row["capture_rate"] for row in data["evaluations"] if row["condition"] == item["condition"]]
        assert item["capture_rates"] == rates and len(rates) == 2
        assert item["iqm"] == pytest.approx(np.mean(rates))
        assert item["iqm_ci95"][0] <= item["iqm"] <= item["iqm_ci95"][1]
    markdown = (tmp_path / "eval" / "evaluation.md").read_text()
    assert "| C# | seeds | per-seed C_r (%) | IQM C_r (%) | 95% bootstrap CI (%) |" in markdown
