"""Operator safety of ``sb3-maddpg deploy`` on robots (here fakes): the start prompt, the stop keys, the
stop sent to every robot on every exit, and the robots it could not reach."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import numpy as np
import pytest
from fake_camera import require_a_steady_wall_clock

from sb3_maddpg.deploy import fleet_config
from sb3_maddpg.deploy.cli import main
from sb3_maddpg.deploy.clock import MonotonicClock
from sb3_maddpg.deploy.runner import random_placement
from sb3_maddpg.deploy.simulated import Fault
from sb3_maddpg.deploy.stop_keys import STOP_HELP, StopKeys

EXAMPLE = Path(__file__).resolve().parents[2] / "deploy" / "fleet.example.yaml"


@pytest.fixture
def fake_robots(monkeypatch):
    """The real-robot path of the CLI with the camera and the Vectors replaced by one simulated fleet on the
    wall clock; ``box["fleet"]`` is that fleet, ``box["faults"]`` are injected into it."""
    require_a_steady_wall_clock()  # the runs below are on the wall clock
    box: dict = {"faults": []}

    def build(config):
        if "fleet" not in box:
            fleet = fleet_config.build_simulated_fleet(config, clock=MonotonicClock())
            fleet.reset(random_placement(config, np.random.default_rng(0)))
            for fault in box["faults"]:
                fleet.inject(fault)
            box["fleet"] = fleet
        return box["fleet"]

    monkeypatch.setattr(fleet_config, "build_pose_source", build)
    monkeypatch.setattr(fleet_config, "build_backend", build)
    return box


def moving(fleet) -> list:
    return [r for r in fleet.command_log if not r.stop and (r.left or r.right)]


def test_help_says_how_to_stop(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    assert "Ctrl-C, Space or Esc stops every robot" in out and "docs/hardware.md" in out


def test_no_robot_moves_before_the_operator_presses_enter(fake_robots, monkeypatch, capsys):
    prompts = []

    def enter(prompt):
        prompts.append((prompt, len(moving(fake_robots["fleet"]))))
        return ""

    monkeypatch.setattr("builtins.input", enter)
    assert main(["--policy", "encircle", "--fleet", str(EXAMPLE), "--max-steps", "3", "--episodes", "2"]) == 0
    err = capsys.readouterr().err
    assert [p for p, _ in prompts] == [
        f"episode 0: press Enter to start ({STOP_HELP}) ",
        f"episode 1: place the robots, then press Enter to start ({STOP_HELP}) ",
    ]
    assert prompts[0][1] == 0  # connected, nothing driven yet
    assert err.index(STOP_HELP) < err.index("episode 0 running")  # printed before, and during
    assert f"episode 1 running; {STOP_HELP}" in err
    assert "every robot confirmed its stop" in err
    assert moving(fake_robots["fleet"])  # it did drive after Enter


def test_yes_skips_the_prompt(fake_robots, monkeypatch):
    monkeypatch.setattr("builtins.input", lambda prompt: pytest.fail(f"prompted: {prompt}"))
    assert main(["--policy", "encircle", "--fleet", str(EXAMPLE), "--max-steps", "2", "--yes"]) == 0


def test_a_robot_that_cannot_be_reached_is_still_sent_the_stop_and_named(fake_robots, capsys):
    fake_robots["faults"].append(Fault("disconnect", "pursuer1", start=0.3))
    assert main(["--policy", "encircle", "--fleet", str(EXAMPLE), "--max-steps", "20", "--yes"]) == 1
    err = capsys.readouterr().err
    assert "robot pursuer1 did NOT confirm its stop (robot disconnected)" in err
    assert "pursuer0 did NOT" not in err
    fleet = fake_robots["fleet"]
    last_stop = [r for r in fleet.command_log if r.stop][-4:]
    assert {r.robot for r in last_stop} == {"pursuer0", "pursuer1", "pursuer2", "evader"}  # sent to all
    assert [r.robot for r in last_stop if not r.delivered] == ["pursuer1"]
    time.sleep(2 * fleet.params.command_latency)  # the stop reaches the wheels after the command latency
    speeds = fleet.tread_speeds()
    for name in ("pursuer0", "pursuer2", "evader"):
        np.testing.assert_allclose(speeds[name], [0.0, 0.0])


def test_space_and_esc_call_the_stop_other_keys_do_not():
    master, slave = os.openpty()
    stops = []
    try:
        with os.fdopen(slave, "rb", buffering=0, closefd=False) as terminal:
            with StopKeys(terminal, lambda: stops.append(time.monotonic())) as keys:
                assert keys.active
                os.write(master, b"x")
                time.sleep(0.2)
                assert stops == []
                os.write(master, b" ")
                deadline = time.monotonic() + 2.0
                while len(stops) < 1 and time.monotonic() < deadline:
                    time.sleep(0.01)
                os.write(master, b"\x1b")
                while len(stops) < 2 and time.monotonic() < deadline:
                    time.sleep(0.01)
            assert len(stops) == 2
            assert not keys.active
    finally:
        os.close(master)
        os.close(slave)


def test_a_stop_key_interrupts_the_main_thread_like_ctrl_c():
    # Python's own SIGINT handler, as in an interactive run: a test runner started as a background job of a
    # non-interactive shell inherits SIGINT ignored, and then Python installs none and interrupt_main does nothing
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    master, slave = os.openpty()
    try:
        with (
            os.fdopen(slave, "rb", buffering=0, closefd=False) as terminal,
            StopKeys(terminal),
            pytest.raises(KeyboardInterrupt),
        ):
            os.write(master, b" ")
            deadline = time.monotonic() + 2.0
            while time.monotonic() < deadline:
                time.sleep(0.01)
    finally:
        os.close(master)
        os.close(slave)
        signal.signal(signal.SIGINT, previous)


def test_without_a_terminal_only_ctrl_c_stops(tmp_path):
    with open(tmp_path / "not-a-tty", "wb+") as stream, StopKeys(stream) as keys:
        assert not keys.active
