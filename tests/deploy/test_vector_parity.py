"""Parity: the same command loop on SimulatedFleet and on VectorFleet + a fake Vector gives the same motion.

Both backends are driven through the FleetBackend protocol only. The fake robot integrates the tread
commands it receives with its own integrator; the simulated fleet with ``sb3_maddpg.deploy.drive``.
"""

from __future__ import annotations

import importlib.util
import time
from collections.abc import Callable

import numpy as np
import pytest

pytest.importorskip("anki_vector")

from fake_vector_robot import FakeVector  # noqa: E402 (after the importorskip)

from pursuit_evasion.geometry import wrap_angle  # noqa: E402
from sb3_maddpg.deploy.clock import VirtualClock  # noqa: E402
from sb3_maddpg.deploy.interfaces import FleetBackend, FleetError  # noqa: E402
from sb3_maddpg.deploy.simulated import Fault, SimRobot, SimulatedFleet  # noqa: E402
from sb3_maddpg.deploy.vector import VectorFleet  # noqa: E402

pytestmark = []
if importlib.util.find_spec("pytest_timeout") is not None:
    pytestmark.append(pytest.mark.timeout(30))

#: (left, right) mm/s held for a duration in seconds: straight, spin, arc, reverse arc, arc.
SEQUENCE = [
    ((100.0, 100.0), 0.25),
    ((-23.0, 23.0), 0.25),
    ((150.0, 80.0), 0.25),
    ((-60.0, -120.0), 0.15),
    ((200.0, 120.0), 0.2),
]
FAST = dict(stop_timeout=0.3, close_timeout=2.0, battery_timeout=0.5, state_timeout=0.5)


def run_sequence(fleet: FleetBackend, name: str, durations: list[float], sleep: Callable[[float], None]) -> None:
    """The loop under test: send each command, hold it, then stop."""
    for ((left, right), _), duration in zip(SEQUENCE, durations, strict=True):
        fleet.send({name: (left, right)}, timeout=0.5)
        sleep(duration)
    fleet.stop_all()


def simulate(durations: list[float]) -> np.ndarray:
    clock = VirtualClock()
    sim = SimulatedFleet([SimRobot(name="p0", tag_id=0)], clock=clock)
    sim.connect(timeout=1.0)
    run_sequence(sim, "p0", durations, clock.sleep)
    pose = sim.true_poses()["p0"]
    sim.close()
    return pose


@pytest.fixture
def vector_setup(tmp_path, monkeypatch):
    monkeypatch.setenv("HOME", str(tmp_path))
    with FakeVector(tmp_path / "fake", name="Vector-P4R1", serial="00ba5e00") as fake:
        fake.write_sdk_config(tmp_path)
        with VectorFleet([{"name": "p0", "serial": fake.serial}], **FAST) as fleet:
            fleet.connect(timeout=3.0)
            yield fake, fleet


def fake_pose_m(fake: FakeVector) -> np.ndarray:
    x_mm, y_mm, theta = fake.pose()
    return np.array([x_mm / 1000.0, y_mm / 1000.0, float(wrap_angle(theta))])


def test_same_loop_same_poses(vector_setup):
    fake, fleet = vector_setup
    nominal = [duration for _, duration in SEQUENCE]
    run_sequence(fleet, "p0", nominal, time.sleep)
    real = fake_pose_m(fake)

    # The fake received exactly the commands, in order, then the stop.
    assert [c[1:] for c in fake.commands] == [treads for treads, _ in SEQUENCE] + [(0.0, 0.0)]

    # Replaying the hold times the fake robot actually saw removes the wall clock's jitter: the two
    # integrators (the fake's and sb3_maddpg.deploy.drive's) must then agree to rounding.
    times = [c[0] for c in fake.commands]
    seen = list(np.diff(times))
    replayed = simulate(seen)
    np.testing.assert_allclose(real[:2], replayed[:2], atol=1e-6)
    assert abs(float(wrap_angle(real[2] - replayed[2]))) < 1e-6

    # The hold times themselves are time.sleep's on this machine (off by 50 ms and more while training runs use
    # every core), so they are not compared with the nominal ones; the sequence must still really move the robot.
    assert len(seen) == len(nominal)
    assert np.hypot(*simulate(nominal)[:2]) > 0.05 and np.hypot(*real[:2]) > 0.05


@pytest.mark.parametrize(("fault", "inject"), [("control_lost", "take_control"), ("disconnect", "disconnect")])
def test_same_faults_same_errors(vector_setup, fault, inject):
    fake, fleet = vector_setup
    sim = SimulatedFleet([SimRobot(name="p0", tag_id=0)], clock=VirtualClock())
    sim.connect(timeout=1.0)
    sim.inject(Fault(kind=fault, robot="p0"))
    getattr(fake, inject)()
    deadline = time.monotonic() + 1.0
    while fleet.health()["p0"].ok and time.monotonic() < deadline:
        time.sleep(0.02)
    for backend in (sim, fleet):
        assert not backend.health()["p0"].ok
        with pytest.raises(FleetError) as info:
            backend.send({"p0": (50.0, 50.0)}, timeout=0.3)
        assert info.value.robot == "p0"
        backend.stop_all()
        backend.close()
        backend.close()
