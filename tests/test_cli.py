"""The sb3-maddpg command end to end: train (run directory, resume after SIGTERM), evaluate, record, plot, deploy."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from sb3_maddpg.cli import main

TINY = {
    "n_timesteps": 800,
    "policy": "MlpPolicy",
    "policy_kwargs": "dict(net_arch=dict(pi=[16], qf=[32, 16]))",
    "n_envs": 4,
    "buffer_size": 20000,
    "learning_starts": 100,
    "batch_size": 32,
    "action_noise": "ornstein-uhlenbeck",
    "env_kwargs": {"evader_training_scale": 0.5, "max_steps": 60},
}
ENV_ID = "PursuitEvasion-Encircle-C1-v0"


def _config(folder: Path, **changes) -> Path:
    path = folder / "tiny.yml"
    path.write_text(yaml.safe_dump({ENV_ID: {**TINY, **changes}}))
    return path


@pytest.fixture(scope="module")
def trained_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("train")
    run_dir = folder / "run"
    args = ["train", str(_config(folder)), "--run-dir", str(run_dir), "--eval-freq", "300", "--eval-episodes", "4"]
    assert main([*args, "--save-freq", "400", "--seed", "3", "--no-progress-bar"]) == 0
    return run_dir


def test_help_of_every_command(capsys):
    for command in ("train", "evaluate", "record", "plot", "deploy"):
        with pytest.raises(SystemExit) as exc:
            main([command, "--help"])
        assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "--resume RUN_DIR" in out and "--save-episodes DIR" in out and "--from-log" in out and "--fleet" in out


def test_train_writes_the_run_directory(trained_run):
    names = {p.name for p in trained_run.iterdir()}
    assert {"config.yml", "run.json", "best_model.zip", "final_model.zip", "summary.csv", "tensorboard"} <= names
    assert {"checkpoints", "best.json"} <= names
    run = json.loads((trained_run / "run.json").read_text())
    assert run["seed"] == 3 and run["env_id"] == ENV_ID and run["n_timesteps"] == 800
    assert {"python", "torch", "stable_baselines3", "gymnasium", "numpy", "sb3_maddpg"} <= set(run["versions"])
    assert run["sessions"][0]["status"] == "finished"
    resolved = yaml.safe_load((trained_run / "config.yml").read_text())
    assert resolved[ENV_ID]["buffer_size"] == 20000
    rows = list(csv.DictReader((trained_run / "summary.csv").open()))
    assert [int(r["timesteps"]) for r in rows] == [300, 600, 800]  # the last: the final model
    assert all(0.0 <= float(r["eval_capture_rate"]) <= 1.0 for r in rows)
    checkpoints = sorted(p.name for p in (trained_run / "checkpoints").iterdir())
    assert checkpoints == [
        "best_400_steps.json",
        "best_800_steps.json",
        "best_model_400_steps.zip",
        "best_model_800_steps.zip",
        "model_400_steps.zip",
        "model_800_steps.zip",
        "replay_buffer_400_steps.pkl",  # the previous complete checkpoint stays
        "replay_buffer_800_steps.pkl",
    ]
    assert list((trained_run / "tensorboard").glob("MADDPG_1/events.out.tfevents.*"))


def test_bad_config_fails_before_training(tmp_path, capsys):
    path = _config(tmp_path, batch_size=-4)
    assert main(["train", str(path), "--run-dir", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert "batch_size must be an int >= 1, got -4" in err
    assert not (tmp_path / "run").exists()
    path.write_text(yaml.safe_dump({"PursuitEvasion-v0": {**TINY, "env_kwargs": {"condition": 7}}}))
    assert main(["train", str(path), "--dry-run"]) == 2
    assert "env_kwargs.condition: unknown condition 7; expected one of [1, 2, 3]" in capsys.readouterr().err
    path.write_text(yaml.safe_dump({ENV_ID: {**TINY, "policy_kwargs": "dict(net_arch=[-3])"}}))
    assert main(["train", str(path), "--run-dir", str(tmp_path / "run")]) == 2  # refused by MADDPGPolicy itself
    assert "-3" in capsys.readouterr().err and not (tmp_path / "run").exists()
    assert main(["train"]) == 2
    assert main(["train", str(path), "--resume", str(tmp_path)]) == 2


def test_dry_run_prints_the_resolved_config(tmp_path, capsys):
    assert main(["train", str(_config(tmp_path)), "--dry-run", "--n-envs", "2", "--seed", "5"]) == 0
    out = capsys.readouterr().out
    assert "is valid" in out and f"{ENV_ID}-seed5" in out
    assert yaml.safe_load(out)[ENV_ID]["n_envs"] == 2


def test_killed_run_resumes_from_its_checkpoint(tmp_path):
    """SIGTERM writes a checkpoint (model + replay buffer); --resume continues it without losing a transition."""
    from sb3_maddpg import MADDPG
    from sb3_maddpg.application.training import latest_checkpoint

    run_dir = tmp_path / "run"
    command = [sys.executable, "-m", "sb3_maddpg", "train", str(_config(tmp_path, n_timesteps=100_000))]
    command += ["--run-dir", str(run_dir), "--save-freq", "400", "--eval-freq", "0", "--no-progress-bar"]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + 90
    while not list((run_dir / "checkpoints").glob("replay_buffer_*_steps.pkl")):
        assert process.poll() is None and time.monotonic() < deadline, process.communicate()[0]
        time.sleep(0.2)
    process.send_signal(signal.SIGTERM)
    out = process.communicate(timeout=60)[0]
    assert process.returncode == 130, out
    assert "train --resume" in out
    checkpoint = latest_checkpoint(run_dir)
    assert checkpoint.steps >= 400 and not (run_dir / "final_model.zip").exists()
    old_buffer = MADDPG.load(checkpoint.model, device="cpu")
    old_buffer.load_replay_buffer(checkpoint.replay_buffer)
    old = old_buffer.replay_buffer

    target = checkpoint.steps + 400
    assert main(["train", "--resume", str(run_dir), "--n-timesteps", str(target), "--no-progress-bar"]) == 0
    final = MADDPG.load(run_dir / "final_model.zip", device="cpu")
    assert final.num_timesteps == target
    resumed = MADDPG.load(latest_checkpoint(run_dir).model, device="cpu")
    resumed.load_replay_buffer(latest_checkpoint(run_dir).replay_buffer)
    new = resumed.replay_buffer
    assert new.pos == old.pos + 400 // 4
    assert np.array_equal(new.observations[: old.pos], old.observations[: old.pos])
    assert np.array_equal(new.rewards[: old.pos], old.rewards[: old.pos])
    run = json.loads((run_dir / "run.json").read_text())
    assert [s["status"] for s in run["sessions"]] == ["interrupted", "finished"]
    assert run["sessions"][1]["from_steps"] == checkpoint.steps
    assert [p.name for p in (run_dir / "tensorboard").iterdir()] == ["MADDPG_1"]  # same curves, continued
    assert main(["train", "--resume", str(run_dir), "--no-progress-bar"]) == 2  # nothing left to do at target


def test_evaluate_a_run_beside_the_scripted_baselines(trained_run, tmp_path, capsys):
    args = ["evaluate", str(trained_run), "--policy", "pure_pursuit", "--condition", "1", "3", "--episodes", "6"]
    assert (
        main([*args, "--max-steps", "80", "--out", str(tmp_path / "ev"), "--save-episodes", str(tmp_path / "eps")]) == 0
    )
    out = capsys.readouterr().out
    lines = [line for line in out.splitlines() if line.startswith("| ")]
    assert len(lines) == 1 + 4 and "run/best_model" in lines[1] and lines[-1].startswith("| pure_pursuit | 3 |")
    assert "6 episodes per row" in out
    data = json.loads((tmp_path / "ev" / "evaluation.json").read_text())
    assert [(d["policy"], d["condition"]) for d in data][-1] == ("pure_pursuit", 3)
    assert (tmp_path / "ev" / "evaluation.md").read_text().startswith("| policy | C# |")
    assert len(list((tmp_path / "eps").glob("*/c3_ep*.npz"))) == 12
    assert main(["evaluate", "--policy", "encircle", "--condition", "2", "--episodes", "3", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)[0]["evader_speed"] == 11.0


def test_evaluate_errors(tmp_path, capsys):
    assert main(["evaluate"]) == 2
    assert "give a MODEL" in capsys.readouterr().err
    assert main(["evaluate", str(tmp_path / "none.zip")]) == 2
    names = (
        "['encircle', 'encircle_soft', 'encircle_wall', 'encircle_wall_pinned', 'encircle_wall_wide', 'pure_pursuit']"
    )
    assert f"scripted policy {names}" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["evaluate", "--policy", "pure_pursuit", "--condition", "4"])
    assert "invalid choice: 4" in capsys.readouterr().err


def test_record_then_replay_the_log(tmp_path, capsys):
    out = tmp_path / "rec"
    args = ["record", "--policy", "encircle", "--condition", "1", "--episodes", "2", "--max-steps", "30"]
    assert main([*args, "--out", str(out), "--stride", "6"]) == 0
    assert {p.name for p in out.iterdir()} == {
        "c1_ep0.gif",
        "c1_ep1.gif",
        "c1_ep0.npz",
        "c1_ep1.npz",
        "trajectories.png",
    }
    assert "c1_ep0: " in capsys.readouterr().out
    replay = tmp_path / "replay"
    assert main(["record", "--from-log", str(out / "c1_ep1.npz"), "--out", str(replay), "--no-video"]) == 0
    assert {p.name for p in replay.iterdir()} == {"trajectories.png"}
    assert main(["record", "--from-log", str(out), "--policy", "encircle"]) == 2
    assert main(["record", "--from-log", str(tmp_path / "nothing.npz")]) == 2


def test_plot_a_run(trained_run, tmp_path, capsys):
    assert main(["plot", str(trained_run), "--out", str(tmp_path / "curves.png")]) == 0
    assert (tmp_path / "curves.png").read_bytes()[:4] == b"\x89PNG"
    assert main(["plot", str(tmp_path / "missing")]) == 2


def test_python_dash_m_and_version():
    result = subprocess.run(
        [sys.executable, "-m", "sb3_maddpg", "--version"], capture_output=True, text=True, check=True, env=os.environ
    )
    assert result.stdout.startswith("sb3-maddpg ")
