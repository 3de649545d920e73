"""``sb3-maddpg deploy`` / ``python -m sb3_maddpg.deploy`` on the simulated fleet."""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import pursuit_evasion  # noqa: F401 (registers PursuitEvasion-v0)
from pursuit_evasion.episode_log import load_episode_log
from sb3_maddpg.deploy.cli import add_deploy_subparser, main, run_deploy

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "deploy" / "fleet.example.yaml"


@pytest.fixture(scope="module")
def model_zip(tmp_path_factory) -> Path:
    from sb3_maddpg import MADDPG

    env = gym.make("PursuitEvasion-v0", max_steps=20)
    model = MADDPG("MlpPolicy", env, buffer_size=100, seed=0, policy_kwargs=dict(net_arch=dict(pi=[8], qf=[8])))
    path = tmp_path_factory.mktemp("model") / "model.zip"
    model.save(path)
    return path


def test_scripted_policy_on_the_simulated_fleet(tmp_path, capsys):
    rc = main(
        [
            "--fleet",
            str(EXAMPLE),
            "--simulated",
            "--policy",
            "pure_pursuit",
            "--episodes",
            "2",
            "--log",
            str(tmp_path / "logs"),
            "--max-steps",
            "400",
            "--seed",
            "3",
        ]
    )
    out = capsys.readouterr()
    assert rc == 0, out.err
    assert "| episode | status |" in out.out and "capture rate:" in out.out
    assert "control period 0.109 s" in out.err
    logs = sorted((tmp_path / "logs").iterdir())
    assert [p.name for p in logs] == ["episode_000.npz", "episode_001.npz"]
    log = load_episode_log(logs[0])
    assert log["pursuer_poses"].ndim == 3 and log["pursuer_poses"].shape[1:] == (3, 3)
    assert log["evader_pose"].shape == (len(log["pursuer_poses"]), 3)
    assert list(log["deploy_pursuer_names"]) == ["pursuer0", "pursuer1", "pursuer2"]
    # the episode replay (the simulator's own drawing code) draws a deploy log
    from sb3_maddpg.application.recording import save_trajectory_png

    png = save_trajectory_png([log], tmp_path / "replay.png", n_snapshots=2)
    assert png.stat().st_size > 10_000


def test_model_zip_json_output_and_single_log_file(model_zip, tmp_path, capsys):
    rc = main(
        [
            str(model_zip),
            "--fleet",
            str(EXAMPLE),
            "--simulated",
            "--max-steps",
            "15",
            "--json",
            "--log",
            str(tmp_path / "one.npz"),
        ]
    )
    out = capsys.readouterr()
    assert rc == 0, out.err
    report = json.loads(out.out)
    assert report["exit_status"] == 0 and len(report["episodes"]) == 1
    assert report["episodes"][0]["status"] == "timeout" and report["episodes"][0]["steps"] == 15
    log = load_episode_log(tmp_path / "one.npz")
    assert str(log["deploy_observation_kind"]) == "paper"  # inferred from the model
    assert np.all(np.abs(log["deploy_actions"]) <= 1.0)


def test_safety_stop_gives_exit_status_1(tmp_path, capsys):
    data = yaml.safe_load(EXAMPLE.read_text())
    data["simulation"]["battery_volts"] = 3.55  # below safety.min_battery_volts
    fleet = tmp_path / "fleet.yaml"
    fleet.write_text(yaml.safe_dump(data))
    rc = main(["--fleet", str(fleet), "--simulated", "--policy", "encircle", "--json"])
    report = json.loads(capsys.readouterr().out)
    assert rc == 1 and report["exit_status"] == 1
    assert report["episodes"][0]["status"] == "aborted"
    assert report["episodes"][0]["safety_events"] == ["battery_low@pursuer0"]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--simulated"], "exactly one of MODEL or --policy"),
        (["model.zip", "--policy", "encircle"], "exactly one of MODEL or --policy"),
        (["missing.zip"], "does not exist"),
        (["--policy", "encircle", "--episodes", "0"], "--episodes must be >= 1"),
    ],
)
def test_usage_errors_give_exit_status_2(argv, message, capsys):
    assert main([*argv, "--fleet", str(EXAMPLE)]) == 2
    assert message in capsys.readouterr().err


def test_bad_fleet_file_names_the_key(tmp_path, capsys):
    fleet = tmp_path / "fleet.yaml"
    fleet.write_text(yaml.safe_dump({"robots": [], "cameras": {}}))
    assert main(["--policy", "encircle", "--fleet", str(fleet), "--simulated"]) == 2
    err = capsys.readouterr().err
    assert "unknown key 'cameras'" in err and "'camera'" in err


def test_real_fleet_without_calibration_is_a_config_error(capsys):
    assert main(["--policy", "encircle", "--fleet", str(EXAMPLE)]) == 2
    assert "camera.calibration" in capsys.readouterr().err


def test_subparser_for_the_main_cli():
    parser = argparse.ArgumentParser(prog="sb3-maddpg")
    sub = parser.add_subparsers(dest="command")
    deploy = add_deploy_subparser(sub)
    assert isinstance(deploy, argparse.ArgumentParser)
    args = parser.parse_args(["deploy", "m.zip", "--fleet", "f.yaml", "--simulated", "--episodes", "3"])
    assert args.command == "deploy" and args.func is run_deploy
    assert (args.model, args.fleet, args.simulated, args.episodes, args.policy) == ("m.zip", "f.yaml", True, 3, None)
    with pytest.raises(SystemExit):
        parser.parse_args(["deploy", "--fleet", "f.yaml", "--policy", "nope"])


def test_python_dash_m_and_sigterm_stops_the_robots(tmp_path):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    cmd = [
        sys.executable,
        "-m",
        "sb3_maddpg.deploy",
        "--fleet",
        str(EXAMPLE),
        "--simulated",
        "--realtime",
        "--policy",
        "encircle",
        "--log",
        str(tmp_path / "ep.npz"),
    ]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=tmp_path)
    try:
        line = proc.stderr.readline()  # printed once the fleet is connected and the handlers installed
        assert "control period" in line, line
        time.sleep(1.0)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == 143, err
    assert "terminated; stop sent to every robot" in err and "every robot confirmed its stop" in err
    log = load_episode_log(tmp_path / "ep.npz")
    assert list(log["deploy_event_kind"])[-1] == "sigterm"
    assert len(log["deploy_time"]) >= 3  # it really ran at ~9 Hz for about a second
