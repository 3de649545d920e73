"""The rl_zoo3 shim: ``python -m sb3_maddpg.zoo train|enjoy`` with maddpg registered (short runs)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

pytest.importorskip("rl_zoo3")

ENV_ID = "PursuitEvasion-Encircle-C1-v0"
TINY = {
    "n_timesteps": 300,
    "policy": "MlpPolicy",
    "policy_kwargs": "dict(net_arch=dict(pi=[16], qf=[32, 16]))",
    "buffer_size": 2000,
    "learning_starts": 100,
    "batch_size": 32,
    "action_noise": "ornstein-uhlenbeck",
    "normalize": False,
    "env_kwargs": {"evader_training_scale": 0.5, "max_steps": 100},
}


def _zoo(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "sb3_maddpg.zoo", *args], capture_output=True, text=True, cwd=cwd, timeout=300
    )


def test_register_maddpg_in_the_zoo():
    import rl_zoo3
    import rl_zoo3.exp_manager
    import rl_zoo3.train

    from sb3_maddpg import MADDPG
    from sb3_maddpg.zoo import ZooMADDPG, _with_defaults, register_maddpg

    register_maddpg()
    assert rl_zoo3.ALGOS["maddpg"] is ZooMADDPG and issubclass(ZooMADDPG, MADDPG)
    assert rl_zoo3.train.ALGOS["maddpg"] is ZooMADDPG and rl_zoo3.exp_manager.ALGOS["maddpg"] is ZooMADDPG
    args = _with_defaults("train", ["--env", ENV_ID])
    assert args[args.index("--algo") + 1] == "maddpg" and args[args.index("-conf") + 1].endswith("maddpg.yml")


def test_zoo_train_then_enjoy(tmp_path):
    """A residual policy trained by the zoo records its scenario in the zip (the zoo's own config.yml is a Python
    object that evaluation does not read), so evaluation adds its base; without the record it would not."""
    from sb3_maddpg.application.policies import TrainedScenario, load_pursuer_policy, recorded_scenario

    residual = {**TINY, "env_kwargs": {**TINY["env_kwargs"], "observation": "standard", "base_policy": "encircle_soft"}}
    (tmp_path / "tiny.yml").write_text(yaml.safe_dump({ENV_ID: residual}))
    train = _zoo(
        "train", "--env", ENV_ID, "-conf", "tiny.yml", "-f", "logs", "--seed", "0", "--eval-freq", "-1", cwd=tmp_path
    )
    assert train.returncode == 0, train.stdout[-2000:] + train.stderr[-2000:]
    run = tmp_path / "logs" / "maddpg" / f"{ENV_ID}_1"
    assert (run / f"{ENV_ID}.zip").is_file()
    assert "buffer_size" in (run / ENV_ID / "config.yml").read_text()
    assert recorded_scenario(run / f"{ENV_ID}.zip") == TrainedScenario("standard", "encircle", "encircle_soft", False)
    assert load_pursuer_policy(run / f"{ENV_ID}.zip").base_policy == "encircle_soft"
    enjoy = _zoo(
        "enjoy", "--env", ENV_ID, "-f", "logs", "--no-render", "-n", "120", "--env-kwargs", "max_steps:50", cwd=tmp_path
    )
    assert enjoy.returncode == 0, enjoy.stdout[-2000:] + enjoy.stderr[-2000:]
    assert "Episode Length 50" in enjoy.stdout


def test_zoo_refuses_a_bad_config_before_training(tmp_path):
    (tmp_path / "bad.yml").write_text(yaml.safe_dump({ENV_ID: {**TINY, "buffer_size": -1}}))
    result = _zoo("train", "--env", ENV_ID, "-conf", "bad.yml", "-f", "logs", cwd=tmp_path)
    assert result.returncode == 2
    assert "buffer_size must be an int >= 1, got -1" in result.stderr
    assert not (tmp_path / "logs").exists()
    usage = _zoo("fly", cwd=tmp_path)
    assert usage.returncode == 2 and "train,enjoy" in usage.stderr


@pytest.mark.slow
def test_zoo_train_with_subprocess_envs_and_evaluation(tmp_path):
    """--vec-env subproc (forkserver workers) and the zoo's EvalCallback on the full-strength scenario id."""
    (tmp_path / "tiny.yml").write_text(yaml.safe_dump({ENV_ID: {**TINY, "n_envs": 2}}))
    result = _zoo(
        "train", "--env", ENV_ID, "-conf", "tiny.yml", "-f", "logs", "--vec-env", "subproc", "--eval-freq", "200",
        "--eval-episodes", "2", "--eval-env-kwargs", "max_steps:50", "-tb", "tb", cwd=tmp_path,
    )  # fmt: skip
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    assert (tmp_path / "logs" / "maddpg" / f"{ENV_ID}_1" / "best_model.zip").is_file()
