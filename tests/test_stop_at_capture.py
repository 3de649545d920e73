"""``sb3-maddpg train --stop-at-capture RATE``: training stops at the first periodic evaluation that reaches the
rate (the time-to-result benchmark's stop), the run records it, a resumed run keeps it unless told another rate or
``off``, and a bad rate is a one-line error before anything is made."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
import yaml
from test_run_continuity import ENV_ID
from test_run_continuity import TINY as RUN_CONTINUITY_TINY

from sb3_maddpg.application.run_config import ConfigError
from sb3_maddpg.application.training import TrainOptions, start_training
from sb3_maddpg.cli import main

TINY = {**RUN_CONTINUITY_TINY, "n_timesteps": 240}
FLAGS = ["--eval-freq", "80", "--eval-episodes", "2", "--save-interval-s", "0", "--seed", "2", "--no-progress-bar"]


def _config(folder: Path) -> Path:
    path = folder / "tiny.yml"
    path.write_text(yaml.safe_dump({ENV_ID: TINY}))
    return path


def _steps(run_dir: Path) -> list[int]:
    with open(run_dir / "summary.csv", newline="") as file:
        return [int(row["timesteps"]) for row in csv.DictReader(file)]


def test_training_stops_at_the_first_evaluation_that_reaches_the_rate(tmp_path, capsys):
    run_dir = tmp_path / "run"
    # any capture rate is >= 0: the first evaluation (at 80 steps) stops the run
    assert main(["train", str(_config(tmp_path)), "--run-dir", str(run_dir), "--stop-at-capture", "0", *FLAGS]) == 0
    assert "stopping: capture rate" in capsys.readouterr().out
    assert _steps(run_dir) == [80]
    run = json.loads((run_dir / "run.json").read_text())
    assert run["stop_at_capture_rate"] == 0.0
    assert run["sessions"][-1]["stopped_at_capture_rate"] == 80 and run["sessions"][-1]["num_timesteps"] == 80
    assert (run_dir / "final_model.zip").is_file()
    # resumed, it keeps the rate: it stops again at the next evaluation
    assert main(["train", "--resume", str(run_dir), "--no-progress-bar"]) == 0
    assert _steps(run_dir) == [80, 160]


def test_without_it_or_above_every_evaluation_the_whole_budget_is_trained(tmp_path):
    run_dir = tmp_path / "run"
    # a capture rate of 1 (every one of 2 episodes) is not what this tiny run reaches
    assert main(["train", str(_config(tmp_path)), "--run-dir", str(run_dir), "--stop-at-capture", "1", *FLAGS]) == 0
    assert _steps(run_dir) == [80, 160, 240]
    assert "stopped_at_capture_rate" not in json.loads((run_dir / "run.json").read_text())["sessions"][-1]


@pytest.mark.parametrize("rate", [1.5, -0.1, True, float("nan")])
def test_a_bad_rate_is_refused_before_the_run_directory_is_made(tmp_path, rate):
    run_dir = tmp_path / "run"
    options = TrainOptions(config=str(_config(tmp_path)), run_dir=str(run_dir), stop_at_capture_rate=rate)
    with pytest.raises(ConfigError, match=r"--stop-at-capture must be a capture rate in \[0, 1\]"):
        start_training(options)
    assert not run_dir.exists()


def test_resume_with_off_lifts_the_runs_rate_and_trains_the_whole_budget(tmp_path):
    run_dir = tmp_path / "run"
    assert main(["train", str(_config(tmp_path)), "--run-dir", str(run_dir), "--stop-at-capture", "0", *FLAGS]) == 0
    assert _steps(run_dir) == [80]
    assert main(["train", "--resume", str(run_dir), "--stop-at-capture", "off", "--no-progress-bar"]) == 0
    assert _steps(run_dir) == [80, 160, 240]
    run = json.loads((run_dir / "run.json").read_text())
    assert run["stop_at_capture_rate"] is None
    assert run["sessions"][-1]["stop_at_capture_rate"] is None
    assert "stopped_at_capture_rate" not in run["sessions"][-1]


def test_resume_with_a_rate_replaces_the_runs(tmp_path):
    run_dir = tmp_path / "run"
    # no rate at first, and a budget of 80 steps; extended, it gets one
    assert main(["train", str(_config(tmp_path)), "--run-dir", str(run_dir), "--n-timesteps", "80", *FLAGS]) == 0
    assert json.loads((run_dir / "run.json").read_text())["stop_at_capture_rate"] is None
    args = ["train", "--resume", str(run_dir), "--n-timesteps", "240", "--stop-at-capture", "0", "--no-progress-bar"]
    assert main(args) == 0
    assert _steps(run_dir) == [80, 160]
    run = json.loads((run_dir / "run.json").read_text())
    assert run["stop_at_capture_rate"] == 0.0 and run["sessions"][-1]["stopped_at_capture_rate"] == 160
    assert run["sessions"][-1]["stop_at_capture_rate"] == 0.0  # the change, in the session that made it


def test_a_run_killed_before_its_first_checkpoint_restarts_with_the_new_rate(tmp_path):
    run_dir = tmp_path / "run"
    assert main(["train", str(_config(tmp_path)), "--run-dir", str(run_dir), "--stop-at-capture", "0", *FLAGS]) == 0
    for path in [*run_dir.glob("checkpoints/*"), run_dir / "summary.csv", run_dir / "final_model.zip"]:
        path.unlink()  # as if killed before its first checkpoint
    assert main(["train", "--resume", str(run_dir), "--stop-at-capture", " OFF", "--no-progress-bar"]) == 0
    assert _steps(run_dir) == [80, 160, 240]
    run = json.loads((run_dir / "run.json").read_text())
    assert "restarted" in run["sessions"][-1] and run["sessions"][-1]["stop_at_capture_rate"] is None
    assert run["stop_at_capture_rate"] is None


@pytest.mark.parametrize("rate", ["1.5", "-0.1", "nan", "often", ""])
def test_a_bad_rate_on_resume_is_named_and_the_run_is_left_alone(tmp_path, capsys, rate):
    run_dir = tmp_path / "run"
    assert main(["train", str(_config(tmp_path)), "--run-dir", str(run_dir), "--stop-at-capture", "0", *FLAGS]) == 0
    before = (run_dir / "run.json").read_text()
    try:
        status = main(["train", "--resume", str(run_dir), "--stop-at-capture", rate])
    except SystemExit as exc:  # argparse's usage error, for what is not a number
        status = exc.code
    err = capsys.readouterr().err
    if rate in ("often", ""):
        assert status == 2 and f"expected a capture rate in [0, 1] or 'off', got {rate!r}" in err
    else:  # a number outside [0, 1]: the one range check, before anything is written
        assert status != 0 and "--stop-at-capture must be a capture rate in [0, 1]" in err
        assert f"got {float(rate)}" in err
    assert (run_dir / "run.json").read_text() == before
    assert _steps(run_dir) == [80]


@pytest.mark.parametrize(
    "flags",
    [["--dry-run"], ["--eval-freq", "10"], ["--save-freq", "0"], ["--name", "x"], ["--env-id", "PursuitEvasion-v0"]],
)
def test_resume_refuses_what_it_cannot_change_before_touching_the_run(tmp_path, capsys, flags):
    run_dir = tmp_path / "run"
    assert main(["train", str(_config(tmp_path)), "--run-dir", str(run_dir), "--stop-at-capture", "0", *FLAGS]) == 0
    before = (run_dir / "run.json").read_text()
    assert main(["train", "--resume", str(run_dir), "--stop-at-capture", "off", *flags]) != 0
    assert flags[0] in capsys.readouterr().err
    assert (run_dir / "run.json").read_text() == before
