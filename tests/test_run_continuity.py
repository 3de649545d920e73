"""A run can always go on: SIGKILL at several moments (inside a checkpoint write too), then ``--resume``.

The killed runs are real ``sb3-maddpg train`` processes; a small driver patches in the kill (a callback that
SIGKILLs itself at a step, or a checkpoint write that SIGKILLs itself before its rename). Training is deterministic
for a seed, so a killed-and-resumed run must equal the uninterrupted reference run up to the checkpoint it resumed
from, and a run killed before its first checkpoint must equal it entirely (it starts again from its config).
"""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest
import torch as th
import yaml

from sb3_maddpg.application.safe_loading import load_policy_without_unpickling
from sb3_maddpg.application.training import (
    KEPT_COMPLETE_CHECKPOINTS,
    SUMMARY_FIELDS,
    _restore_records,
    list_checkpoints,
    save_checkpoint,
)
from sb3_maddpg.cli import main

ENV_ID = "PursuitEvasion-Encircle-C1-v0"
TINY = {
    "n_timesteps": 400,
    "policy": "MlpPolicy",
    "policy_kwargs": "dict(net_arch=dict(pi=[16], qf=[32, 16]))",
    "n_envs": 4,
    "buffer_size": 5000,
    "learning_starts": 60,
    "batch_size": 32,
    "action_noise": "ornstein-uhlenbeck",
    "env_kwargs": {"evader_training_scale": 0.5, "max_steps": 40},
}
# evaluations every 60 steps and checkpoints every 120: an evaluation always lies between the last checkpoint and
# a kill, so the discarded stretch has summary rows to drop
TRAIN_FLAGS = ["--eval-freq", "60", "--eval-episodes", "2", "--save-freq", "120", "--save-interval-s", "0"]
TRAIN_FLAGS += ["--seed", "5", "--no-progress-bar"]

# Runs `sb3-maddpg train ...` with a SIGKILL patched in: argv[1] is "step:<N>" (kill at env step N, after the step's
# evaluation and checkpoint) or "write:<file name>" (kill after writing that file's .partial-* copy, before the
# rename); the rest is the command line.
KILL_DRIVER = r"""
import os, re, signal, sys
from stable_baselines3.common.callbacks import BaseCallback
import sb3_maddpg.application.training as training
from sb3_maddpg.cli import main

kind, _, target = sys.argv[1].partition(":")
if kind == "step":
    class KillAtStep(BaseCallback):
        def _on_step(self):
            if self.num_timesteps >= int(target):
                os.kill(os.getpid(), signal.SIGKILL)
            return True
    build = training.build_callbacks
    training.build_callbacks = lambda value: [*build(value), KillAtStep()]
else:
    atomic = training._atomic
    def killing_atomic(path, write):
        if path.name == target:
            tmp = path.with_name(training.PARTIAL_PREFIX + path.name)
            write(tmp)
            os.kill(os.getpid(), signal.SIGKILL)
        atomic(path, write)
    training._atomic = killing_atomic
sys.exit(main(sys.argv[2:]))
"""


def _config(folder: Path) -> Path:
    path = folder / "tiny.yml"
    path.write_text(yaml.safe_dump({ENV_ID: TINY}))
    return path


def _killed_run(folder: Path, kill: str) -> Path:
    run_dir = folder / "killed"
    command = [sys.executable, "-c", KILL_DRIVER, kill, "train", str(_config(folder)), "--run-dir", str(run_dir)]
    process = subprocess.run([*command, *TRAIN_FLAGS], capture_output=True, text=True, timeout=240)
    assert process.returncode == -9, process.stdout + process.stderr  # it was killed, not finished
    return run_dir


def _summary(run_dir: Path) -> list[dict[str, str]]:
    with open(run_dir / "summary.csv", newline="") as file:
        return [{k: v for k, v in row.items() if k != "session_time_s"} for row in csv.DictReader(file)]


def _weights(path: Path) -> dict[str, th.Tensor]:
    return load_policy_without_unpickling(path).state_dict()


def _same_weights(a: Path, b: Path) -> bool:
    wa, wb = _weights(a), _weights(b)
    return wa.keys() == wb.keys() and all(th.equal(wa[k], wb[k]) for k in wa)


@pytest.fixture(scope="module")
def reference_run(tmp_path_factory) -> Path:
    """The uninterrupted run every killed run is compared with."""
    folder = tmp_path_factory.mktemp("reference")
    run_dir = folder / "run"
    assert main(["train", str(_config(folder)), "--run-dir", str(run_dir), *TRAIN_FLAGS]) == 0
    return run_dir


def _check_resumed(run_dir: Path, reference: Path, resumed_from: int) -> None:
    """Records after kill + resume: no repeated or discarded rows, the killed session marked, the checkpoint the
    run resumed from equal to the reference's, and a best model from the kept records."""
    rows = _summary(run_dir)
    steps = [int(row["timesteps"]) for row in rows]
    assert steps == sorted(set(steps)) and steps[-1] == TINY["n_timesteps"], steps
    kept = [row for row in rows if int(row["timesteps"]) <= resumed_from]
    assert kept == [row for row in _summary(reference) if int(row["timesteps"]) <= resumed_from]
    run = json.loads((run_dir / "run.json").read_text())
    assert run["sessions"][0]["status"] == "killed" and run["sessions"][0]["ended_abnormally"] is True
    assert run["sessions"][0]["discarded_after_steps"] == resumed_from
    assert run["sessions"][-1]["status"] == "finished" and run["sessions"][-1]["from_steps"] == resumed_from
    if resumed_from > 0:
        name = f"model_{resumed_from}_steps.zip"
        assert _same_weights(run_dir / "checkpoints" / name, reference / "checkpoints" / name)
    best = json.loads((run_dir / "best.json").read_text())
    last_best_row = [row for row in rows if row["new_best"] == "True"][-1]
    assert best["timesteps"] == int(last_best_row["timesteps"])
    assert best["capture_rate"] == float(last_best_row["eval_capture_rate"])
    assert not list(run_dir.rglob(".partial-*"))


def test_kill_inside_a_checkpoint_write_resumes_from_the_previous_one(tmp_path, reference_run):
    run_dir = _killed_run(tmp_path, "write:replay_buffer_240_steps.pkl")
    assert [c.steps for c in list_checkpoints(run_dir)] == [120]  # the killed checkpoint is not complete
    assert (run_dir / "checkpoints" / ".partial-replay_buffer_240_steps.pkl").is_file()
    assert max(int(row["timesteps"]) for row in _summary(run_dir)) == 240  # evaluated at 180 and 240: discarded
    (run_dir / "checkpoints" / ".partial-model_999_steps.zip").write_bytes(b"left by a kill")
    assert main(["train", "--resume", str(run_dir), "--no-progress-bar"]) == 0
    _check_resumed(run_dir, reference_run, resumed_from=120)


def test_kill_before_the_first_checkpoint_starts_the_run_again(tmp_path, reference_run):
    run_dir = _killed_run(tmp_path, "step:100")
    assert not list_checkpoints(run_dir) and (run_dir / "summary.csv").is_file()
    assert main(["train", "--resume", str(run_dir), "--no-progress-bar"]) == 0
    _check_resumed(run_dir, reference_run, resumed_from=0)
    assert _summary(run_dir) == _summary(reference_run)  # nothing was kept, so the run is the reference run
    assert _same_weights(run_dir / "final_model.zip", reference_run / "final_model.zip")
    assert json.loads((run_dir / "run.json").read_text())["sessions"][1]["restarted"]


@pytest.mark.slow
@pytest.mark.parametrize(
    ("kill", "resumed_from"),
    [
        ("step:300", 240),  # mid-training, after a complete checkpoint and an evaluation past it
        ("write:model_240_steps.zip", 120),  # buffer written, model (the completion mark) not yet renamed
        ("write:best.json", 0),  # inside the first evaluation's write: before any checkpoint
        ("write:model_120_steps.zip", 0),  # inside the first checkpoint
    ],
)
def test_kill_at_other_moments(tmp_path, reference_run, kill, resumed_from):
    run_dir = _killed_run(tmp_path, kill)
    assert main(["train", "--resume", str(run_dir), "--no-progress-bar"]) == 0
    _check_resumed(run_dir, reference_run, resumed_from)


@pytest.mark.slow
@pytest.mark.parametrize("broken", ["replay_buffer_240_steps.pkl", "model_240_steps.zip"])
def test_a_broken_newest_checkpoint_falls_back_to_the_previous_one(tmp_path, reference_run, broken, capsys):
    run_dir = _killed_run(tmp_path, "step:300")
    path = run_dir / "checkpoints" / broken
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])  # truncated, as by a full disk
    assert main(["train", "--resume", str(run_dir), "--no-progress-bar"]) == 0
    assert "warning: checkpoint model_240_steps.zip" in capsys.readouterr().err
    _check_resumed(run_dir, reference_run, resumed_from=120)


def _tiny_model():
    from pursuit_evasion import PursuitEvasionVecEnv
    from sb3_maddpg import MADDPG

    return MADDPG("MlpPolicy", PursuitEvasionVecEnv(n_envs=1, seed=0), buffer_size=10, policy_kwargs={"net_arch": [4]})


def test_checkpoints_keep_the_previous_complete_one_and_the_best_model_as_it_was(tmp_path):
    model = _tiny_model()
    for steps in (100, 200, 300):
        model.num_timesteps = steps
        (tmp_path / "best.json").write_text(json.dumps({"timesteps": steps, "capture_rate": steps / 1000}))
        model.save(tmp_path / "best_model.zip")
        save_checkpoint(model, tmp_path)
    buffers = sorted(p.name for p in (tmp_path / "checkpoints").glob("replay_buffer_*"))
    assert buffers == ["replay_buffer_200_steps.pkl", "replay_buffer_300_steps.pkl"] and KEPT_COMPLETE_CHECKPOINTS == 2
    assert [c.steps for c in list_checkpoints(tmp_path)] == [100, 200, 300]  # model zips all stay
    assert json.loads((tmp_path / "checkpoints" / "best_200_steps.json").read_text())["timesteps"] == 200
    assert not (tmp_path / "checkpoints" / "best_100_steps.json").exists()


def test_restore_records_drops_the_discarded_stretch(tmp_path):
    (tmp_path / "checkpoints").mkdir()
    rows = [dict.fromkeys(SUMMARY_FIELDS, "") | {"timesteps": t, "new_best": t == 300} for t in (100, 200, 300)]
    with open(tmp_path / "summary.csv", "w", newline="") as file:
        writer = csv.DictWriter(file, fieldnames=SUMMARY_FIELDS)
        writer.writeheader()
        writer.writerows(rows)
    (tmp_path / "best.json").write_text(json.dumps({"timesteps": 300}))  # from after the checkpoint
    (tmp_path / "best_model.zip").write_bytes(b"model of step 300")
    (tmp_path / "checkpoints" / "best_200_steps.json").write_text(json.dumps({"timesteps": 100}))
    (tmp_path / "checkpoints" / "best_model_200_steps.zip").write_bytes(b"model of step 100")
    (tmp_path / "checkpoints" / "replay_buffer_300_steps.pkl").write_bytes(b"orphan of a killed checkpoint")
    _restore_records(tmp_path, 200)
    assert [row["timesteps"] for row in _summary(tmp_path)] == ["100", "200"]
    assert json.loads((tmp_path / "best.json").read_text()) == {"timesteps": 100}
    assert (tmp_path / "best_model.zip").read_bytes() == b"model of step 100"
    assert not (tmp_path / "checkpoints" / "replay_buffer_300_steps.pkl").exists()
    (tmp_path / "checkpoints" / "best_100_steps.json").write_text("null")  # no best model yet at step 100
    _restore_records(tmp_path, 100)
    assert not (tmp_path / "best.json").exists() and not (tmp_path / "best_model.zip").exists()


def test_restore_records_drops_the_discarded_stretchs_tensorboard_events(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
    from torch.utils.tensorboard import SummaryWriter

    (tmp_path / "checkpoints").mkdir()
    folder = tmp_path / "tensorboard" / "MADDPG_1"
    writer = SummaryWriter(str(folder))
    for step in (100, 200, 300, 400):
        writer.add_scalar("eval/capture_rate", step / 1000, step)
    writer.close()
    _restore_records(tmp_path, 200)
    events = EventAccumulator(str(folder))
    events.Reload()
    assert [e.step for e in events.Scalars("eval/capture_rate")] == [100, 200]
    assert not [p for p in folder.iterdir() if "tfevents" not in p.name]  # no partial file left beside it


def test_time_based_checkpoints_come_without_a_step_count(tmp_path):
    run_dir = tmp_path / "run"
    args = ["train", str(_config(tmp_path)), "--run-dir", str(run_dir), "--n-timesteps", "200", "--eval-freq", "0"]
    assert main([*args, "--save-freq", "0", "--save-interval-s", "1e-9", "--no-progress-bar"]) == 0
    steps = [c.steps for c in list_checkpoints(run_dir)]
    assert steps[:3] == [4, 8, 12] and steps[-1] == 200  # every step is "10 minutes later" at 1e-9 s
    assert json.loads((run_dir / "run.json").read_text())["save_interval_s"] == 1e-9
