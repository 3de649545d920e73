"""``sb3-maddpg train --eval-condition``: every periodic evaluation runs in several conditions, the best model is
chosen on the worst of them, the records keep each, and training itself is the same as with one condition."""

from __future__ import annotations

import csv
import json
import re
from pathlib import Path

import numpy as np
import pytest
import torch as th
import yaml
from test_run_continuity import ENV_ID
from test_run_continuity import TINY as RUN_CONTINUITY_TINY

from pursuit_evasion.config import make_config
from sb3_maddpg.application.evaluation import EpisodeOutcomes, summarize
from sb3_maddpg.application.run_config import ConfigError
from sb3_maddpg.application.safe_loading import load_policy_without_unpickling
from sb3_maddpg.application.training import (
    SUMMARY_FIELDS,
    TrainOptions,
    _append_summary,
    read_run_json,
    selection_score,
    start_training,
)
from sb3_maddpg.cli import main

# the kill-and-resume tests' tiny run, shorter and trained in a mixture of conditions 1 and 3
TINY = {**RUN_CONTINUITY_TINY, "n_timesteps": 160}
TINY["env_kwargs"] = {**RUN_CONTINUITY_TINY["env_kwargs"], "condition": "1+3"}
FLAGS = ["--eval-freq", "80", "--eval-episodes", "2", "--save-interval-s", "0", "--seed", "2", "--no-progress-bar"]


def _config(folder: Path) -> Path:
    path = folder / "tiny.yml"
    path.write_text(yaml.safe_dump({ENV_ID: TINY}))
    return path


def _rows(run_dir: Path) -> list[dict[str, str]]:
    with open(run_dir / "summary.csv", newline="") as file:
        return list(csv.DictReader(file))


def _result(condition: int, captured: list[bool], seconds: list[float]):
    config = make_config(condition)
    outcomes = EpisodeOutcomes(
        captured=np.array(captured),
        steps=np.round(np.array(seconds) / config.dt).astype(int),
        returns=np.zeros(len(captured)),
        dt=config.dt,
    )
    return summarize(outcomes, config, "model", condition, "encircle", "voronoi", 0)


def test_the_score_is_the_worst_conditions_capture_rate_then_the_mean_time():
    limits = {1: 2500, 3: 2500}
    fast_but_misses_c1 = {3: _result(3, [True] * 4, [20.0] * 4), 1: _result(1, [True, True, True, False], [5.0] * 4)}
    slow_everywhere = {3: _result(3, [True] * 4, [60.0] * 4), 1: _result(1, [True] * 4, [40.0] * 4)}
    quicker = {3: _result(3, [True] * 4, [30.0] * 4), 1: _result(1, [True] * 4, [30.0] * 4)}
    assert selection_score(fast_but_misses_c1, limits) == [0.75, pytest.approx(-12.5)]
    assert selection_score(slow_everywhere, limits) == [1.0, pytest.approx(-50.0)]
    assert selection_score(slow_everywhere, limits) > selection_score(fast_but_misses_c1, limits)
    assert selection_score(quicker, limits) > selection_score(slow_everywhere, limits)
    # a condition without a capture counts its whole limit; one condition reduces to (capture rate, -its time)
    none_in_c1 = {3: _result(3, [True] * 4, [20.0] * 4), 1: _result(1, [False] * 4, [250.0] * 4)}
    assert selection_score(none_in_c1, limits) == [0.0, pytest.approx(-(20.0 + 2500) / 2)]
    assert selection_score({3: quicker[3]}, {3: 2500}) == [1.0, pytest.approx(-30.0)]


def test_a_run_evaluates_in_every_condition_and_trains_as_with_one(tmp_path):
    config = _config(tmp_path)
    both, one = tmp_path / "both", tmp_path / "one"
    assert main(["train", str(config), "--run-dir", str(both), "--eval-condition", "3", "1", *FLAGS]) == 0
    assert main(["train", str(config), "--run-dir", str(one), *FLAGS]) == 0

    assert read_run_json(both)["eval_conditions"] == [3, 1]
    assert read_run_json(one)["eval_conditions"] == [1]  # the first of the training mixture "1+3"
    rows, single = _rows(both), _rows(one)
    assert [r["timesteps"] for r in rows] == [r["timesteps"] for r in single] == ["80", "160"]
    for row in rows:  # eval_* are the first condition's; both conditions have their columns, condition 2 none
        assert row["eval_capture_rate"] == row["eval_c3_capture_rate"] != ""
        assert row["eval_c1_capture_rate"] != "" and row["eval_c2_capture_rate"] == ""
    # the evaluations in another condition change nothing in training: the condition-1 figures and weights agree
    assert [r["eval_c1_capture_rate"] for r in rows] == [r["eval_capture_rate"] for r in single]
    assert [r["eval_c1_mean_time_to_capture_s"] for r in rows] == [r["eval_mean_time_to_capture_s"] for r in single]
    wa = load_policy_without_unpickling(both / "final_model.zip").state_dict()
    wb = load_policy_without_unpickling(one / "final_model.zip").state_dict()
    assert wa.keys() == wb.keys() and all(th.equal(wa[k], wb[k]) for k in wa)

    # the best model is the row with the best score, and best.json keeps every condition's figures
    best = json.loads((both / "best.json").read_text())
    scores = [selection_score(_row_results(row), {1: 2500, 3: 2500}) for row in rows]
    first_best = max(range(len(rows)), key=lambda i: (scores[i], -i))
    assert [r["new_best"] for r in rows].count("True") >= 1
    assert best["timesteps"] == int(rows[first_best]["timesteps"])
    assert set(best["conditions"]) == {"1", "3"}
    assert best["score"] == pytest.approx(scores[first_best])


def _row_results(row: dict[str, str]):
    """The two conditions' (capture rate, mean time) of a summary row, as results ``selection_score`` reads."""
    results = {}
    for condition in (3, 1):
        rate = float(row[f"eval_c{condition}_capture_rate"])
        time_s = row[f"eval_c{condition}_mean_time_to_capture_s"]
        n_captured = round(rate * 2)
        seconds = float(time_s) if time_s else 4.0
        results[condition] = _result(condition, [True] * n_captured + [False] * (2 - n_captured), [seconds] * 2)
    return results


def test_resuming_keeps_the_conditions_and_refuses_new_ones(tmp_path, capsys):
    run_dir = tmp_path / "run"
    flags = [*FLAGS, "--n-timesteps", "80"]
    assert main(["train", str(_config(tmp_path)), "--run-dir", str(run_dir), "--eval-condition", "1", "2", *flags]) == 0
    assert main(["train", "--resume", str(run_dir), "--eval-condition", "3"]) != 0
    assert "--eval-condition cannot change when resuming" in capsys.readouterr().err
    assert main(["train", "--resume", str(run_dir), "--n-timesteps", "160", "--no-progress-bar"]) == 0
    rows = _rows(run_dir)
    assert [r["timesteps"] for r in rows] == ["80", "160"]
    assert all(r["eval_c1_capture_rate"] != "" and r["eval_c2_capture_rate"] != "" for r in rows)


@pytest.mark.parametrize("conditions", [[3, 3], [4], []])
def test_bad_conditions_are_refused_with_the_value(tmp_path, conditions):
    with pytest.raises(ConfigError, match=r"--eval-condition must be distinct conditions among 1, 2, 3, got"):
        start_training(TrainOptions(config=str(_config(tmp_path)), eval_conditions=conditions))
    assert not (tmp_path / "runs").exists()


def test_the_command_line_refuses_a_repeated_condition_before_anything_else(tmp_path, capsys):
    assert main(["train", str(_config(tmp_path)), "--eval-condition", "3", "3", "--dry-run"]) != 0
    captured = capsys.readouterr()
    assert "--eval-condition must be distinct conditions among 1, 2, 3, got [3, 3]" in captured.err
    assert "is valid" not in captured.out


def test_a_run_json_with_bad_conditions_names_the_file(tmp_path):
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / "config.yml").write_text(_config(tmp_path).read_text())
    run = {"env_id": ENV_ID, "seed": 0, "eval_freq": 80, "eval_episodes": 2, "save_freq": 80, "sessions": []}
    (run_dir / "run.json").write_text(json.dumps(run | {"eval_conditions": [1, "2"]}))
    with pytest.raises(ConfigError, match=r"run\.json: eval_conditions must be distinct conditions .* got \[1, '2'\]"):
        read_run_json(run_dir)


def test_a_summary_from_before_the_condition_columns_gets_them_when_it_grows(tmp_path):
    path = tmp_path / "summary.csv"
    old_fields = [f for f in SUMMARY_FIELDS if not re.match(r"eval_c\d_", f)]
    with open(path, "w", newline="") as file:
        writer = csv.DictWriter(file, fieldnames=old_fields)
        writer.writeheader()
        writer.writerow(dict.fromkeys(old_fields, "") | {"timesteps": 100, "eval_capture_rate": 0.5, "new_best": True})
    _append_summary(path, {"timesteps": 200, "eval_capture_rate": 0.75, "eval_c3_capture_rate": 0.75, "new_best": 0})
    rows = _rows(tmp_path)
    assert list(rows[0]) == list(SUMMARY_FIELDS)
    assert [(r["timesteps"], r["eval_capture_rate"], r["eval_c3_capture_rate"]) for r in rows] == [
        ("100", "0.5", ""),
        ("200", "0.75", "0.75"),
    ]
